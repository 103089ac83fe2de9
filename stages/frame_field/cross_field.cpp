#include "stages/frame_field/cross_field.h"

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/sparse_solver.h"
#include "stages/frame_field/connection_laplacian.h"
#include "stages/frame_field/wedge_turns.h"

namespace rsp::stages {
namespace {

double wrap_quarter(double a) {  // to [-pi/4, pi/4)
  const double q = M_PI / 2;
  double r = std::fmod(a + q / 2, q);
  if (r < 0) r += q;
  return r - q / 2;
}

}  // namespace

std::vector<double> face_alignment_angles(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                          const std::vector<char>& edge_constrained,
                                          int* num_conflicting_faces, double wedge_turn_angle_deg,
                                          CrossFieldReport* wedge_report) {
  std::vector<double> target(topo.num_faces(), std::numeric_limits<double>::quiet_NaN());
  int conflicting = 0;
  if (!edge_constrained.empty()) {
    for (int f = 0; f < topo.num_faces(); ++f) {
      int count = 0;
      for (int c = 0; c < 3; ++c) {
        const int h = 3 * f + c;
        if (!edge_constrained[topo.edge(h)]) continue;
        if (count++ == 0) target[f] = geom.halfedge_angle[h];
      }
      conflicting += count > 1;
    }
  }
  if (num_conflicting_faces) *num_conflicting_faces = conflicting;
  const WedgeTurnReport w = add_wedge_turn_targets(topo, geom, edge_constrained, wedge_turn_angle_deg, target);
  if (wedge_report) {
    wedge_report->num_wedge_faces = w.num_prescribed_faces;
    wedge_report->num_narrow_sectors = w.num_narrow_sectors;
    wedge_report->num_turned_sectors = w.num_turned_sectors;
    wedge_report->first_untreated_wedge_vertex = w.first_untreated_vertex;
  }
  return target;
}

double max_alignment_error(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                           const std::vector<char>& edge_constrained, const std::vector<double>& xi) {
  double worst = 0.0;
  for (int h = 0; h < topo.num_halfedges(); ++h)
    if (!edge_constrained.empty() && edge_constrained[topo.edge(h)])
      worst = std::max(worst, std::abs(wrap_quarter(xi[h / 3] - geom.halfedge_angle[h])));
  return worst;
}

double cross_field_energy(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                          const std::vector<double>& xi) {
  double energy = 0.0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    if (h1 < 0) continue;
    const Complex z0 = std::polar(1.0, 4.0 * xi[h0 / 3]), z1 = std::polar(1.0, 4.0 * xi[h1 / 3]);
    energy += connection_edge_weight(topo, geom, e) * std::norm(z1 - std::polar(1.0, 4.0 * geom.edge_transport[e]) * z0);
  }
  return energy;
}

std::vector<double> smooth_cross_field(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                       const std::vector<char>& edge_constrained, const std::vector<double>& xi,
                                       int steps, double smoothing_time, double wedge_turn_angle_deg) {
  const int nf = topo.num_faces();
  const std::vector<double> target =
      face_alignment_angles(topo, geom, edge_constrained, nullptr, wedge_turn_angle_deg);
  std::vector<int> unknown(nf, -1);
  std::vector<Complex> known(nf, Complex(0.0, 0.0));
  int n = 0;
  for (int f = 0; f < nf; ++f) {
    if (std::isnan(target[f]))
      unknown[f] = n++;
    else
      known[f] = std::polar(1.0, 4.0 * target[f]);
  }
  std::vector<double> out = xi;
  if (n == 0 || steps <= 0) return out;
  const ConnectionSystem sys = assemble_connection_laplacian(topo, geom, unknown, n, known);
  const double t = smoothing_time * geom.total_area;
  core::SparseMatrix heat = t * sys.a;
  for (int k = 0; k < 2 * n; ++k) heat.coeffRef(k, k) += sys.mass[k];
  core::SparseSolver solver(core::SolverKind::spd);
  solver.compute(heat);
  Eigen::VectorXd y(2 * n);
  for (int f = 0; f < nf; ++f)
    if (unknown[f] >= 0) block_put(y, unknown[f], std::polar(1.0, 4.0 * xi[f]));
  for (int step = 0; step < steps; ++step) {
    y = solver.solve(Eigen::VectorXd(sys.mass.cwiseProduct(y) + t * sys.rhs));
    for (int f = 0; f < nf; ++f) {
      if (unknown[f] < 0) continue;
      const Complex z = block_get(y, unknown[f]);
      block_put(y, unknown[f], std::abs(z) > 0 ? z / std::abs(z) : Complex(1, 0));
    }
  }
  for (int f = 0; f < nf; ++f) out[f] = unknown[f] >= 0 ? std::arg(block_get(y, unknown[f])) / 4.0 : target[f];
  return out;
}

std::vector<double> smoothest_cross_field(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                          const std::vector<char>& edge_constrained,
                                          const CrossFieldOptions& options, CrossFieldReport* report) {
  using core::Error;
  using core::ErrorCode;
  const int nf = topo.num_faces();
  if (!edge_constrained.empty() && static_cast<int>(edge_constrained.size()) != topo.num_edges())
    throw Error(ErrorCode::bad_input_data, "smoothest_cross_field: edge_constrained size mismatch");
  CrossFieldReport rep;
  std::vector<double> target = face_alignment_angles(topo, geom, edge_constrained, &rep.num_conflicting_faces,
                                                     options.wedge_turn_angle_deg, &rep);
  if (!options.prescribed.empty()) {
    if (static_cast<int>(options.prescribed.size()) != nf)
      throw Error(ErrorCode::bad_input_data, "smoothest_cross_field: prescribed size mismatch");
    for (int f = 0; f < nf; ++f)
      if (std::isnan(target[f]) && !std::isnan(options.prescribed[f])) target[f] = options.prescribed[f];
  }
  std::vector<int> unknown(nf, -1);
  std::vector<Complex> known(nf, Complex(0.0, 0.0));
  int n = 0;
  for (int f = 0; f < nf; ++f) {
    if (std::isnan(target[f])) {
      unknown[f] = n++;
    } else {
      known[f] = std::polar(1.0, 4.0 * target[f]);
      ++rep.num_fixed_faces;
    }
  }

  std::vector<Complex> z = known;
  core::SparseSolver solver(core::SolverKind::spd);
  rep.solver_backend = solver.backend_name();
  if (n > 0) {
    const ConnectionSystem sys = assemble_connection_laplacian(topo, geom, unknown, n, known);
    Eigen::VectorXd x;
    if (rep.num_fixed_faces > 0) {
      // A_ff is positive definite as soon as one face per component is fixed.
      solver.compute(sys.a);
      x = solver.solve(sys.rhs);
      rep.eigenvalue = x.dot(sys.a * x) / x.dot(sys.mass.cwiseProduct(x));
    } else {
      // Smallest eigenvector of A z = lambda M z by inverse iteration on A + eps M.
      const double eps = 1e-8 * sys.a.diagonal().mean() / sys.mass.mean();
      core::SparseMatrix shifted = sys.a;
      for (int k = 0; k < 2 * n; ++k) shifted.coeffRef(k, k) += eps * sys.mass[k];
      solver.compute(shifted);
      std::mt19937 rng(options.random_seed);
      std::normal_distribution<double> gauss(0.0, 1.0);
      x.resize(2 * n);
      for (int k = 0; k < 2 * n; ++k) x[k] = gauss(rng);
      double lambda = std::numeric_limits<double>::infinity();
      for (int it = 0; it < options.max_power_iterations; ++it) {
        x = solver.solve(Eigen::VectorXd(sys.mass.cwiseProduct(x)));
        x /= std::sqrt(x.dot(sys.mass.cwiseProduct(x)));
        const double next = x.dot(sys.a * x);
        rep.power_iterations = it + 1;
        const bool done = std::abs(next - lambda) <= options.power_tolerance * std::max(std::abs(next), 1e-300) ||
                          next <= 1e-300;
        lambda = next;
        if (done) break;
      }
      rep.eigenvalue = lambda;
    }
    for (int f = 0; f < nf; ++f)
      if (unknown[f] >= 0) z[f] = block_get(x, unknown[f]);

    // Heat-flow steps with per-face normalisation (paper 6.1.1): (M + t A) z' = M z - t A_fc z_c.
    if (options.smoothing_steps > 0) {
      const double t = options.smoothing_time * geom.total_area;
      core::SparseMatrix heat = t * sys.a;
      for (int k = 0; k < 2 * n; ++k) heat.coeffRef(k, k) += sys.mass[k];
      core::SparseSolver heat_solver(core::SolverKind::spd);
      heat_solver.compute(heat);
      Eigen::VectorXd y(2 * n);
      for (int step = 0; step < options.smoothing_steps; ++step) {
        for (int f = 0; f < nf; ++f)
          if (unknown[f] >= 0) block_put(y, unknown[f], std::abs(z[f]) > 0 ? z[f] / std::abs(z[f]) : Complex(1, 0));
        y = heat_solver.solve(Eigen::VectorXd(sys.mass.cwiseProduct(y) + t * sys.rhs));
        for (int f = 0; f < nf; ++f)
          if (unknown[f] >= 0) z[f] = block_get(y, unknown[f]);
      }
    }
  }

  std::vector<double> xi(nf);
  for (int f = 0; f < nf; ++f) xi[f] = unknown[f] >= 0 ? std::arg(z[f]) / 4.0 : target[f];
  rep.energy = cross_field_energy(topo, geom, xi);
  if (report) *report = rep;
  return xi;
}

}  // namespace rsp::stages
