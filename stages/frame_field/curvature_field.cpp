#include "stages/frame_field/curvature_field.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.h"
#include "core/sparse_solver.h"
#include "stages/frame_field/connection_laplacian.h"
#include "stages/frame_field/cross_field.h"

namespace rsp::stages {
namespace {

using Mat3 = Eigen::Matrix3d;

// Eigen-decomposition of the tangent 2x2 restriction of T in the basis (t1, t2) with normal n:
// returns the signed curvatures (|kmax| >= |kmin|) and the principal direction of kmax.
void principal_from_tensor(const Mat3& t, const core::Vec3& t1, const core::Vec3& t2, const core::Vec3& n,
                           double& kmax, double& kmin, core::Vec3& dmax, double& angle_t) {
  const double a = t1.dot(t * t1), b = t1.dot(t * t2), c = t2.dot(t * t2);
  const double mid = 0.5 * (a + c), rad = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double lp = mid + rad, lm = mid - rad;
  const double psi = 0.5 * std::atan2(2.0 * b, a - c);  // eigenvector of lp at angle psi
  // Eigenvector of k is orthogonal to the principal direction of k (CSM): direction of lp is psi + pi/2.
  double dir;
  if (std::abs(lp) >= std::abs(lm)) {
    kmax = lp, kmin = lm, dir = psi + M_PI / 2;
  } else {
    kmax = lm, kmin = lp, dir = psi;  // eigenvector of lm at psi + pi/2, its direction at psi + pi
  }
  angle_t = dir;
  dmax = std::cos(dir) * t1 + std::sin(dir) * t2;
  (void)n;
}

}  // namespace

PrincipalCurvatures principal_curvatures(const core::Mesh& mesh, const core::HalfedgeMesh& topo,
                                         const core::Geometry& geom, double aspect_epsilon) {
  const int nf = topo.num_faces(), nv = topo.num_vertices(), ne = topo.num_edges();
  auto X = [&](int v) { return core::Vec3(mesh.vertices.row(v).transpose()); };
  // Per-edge term beta_e l_e e_hat e_hat^T (signed dihedral: invariant under swapping the faces).
  std::vector<Mat3> edge_term(ne, Mat3::Zero());
  for (int e = 0; e < ne; ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    if (h1 < 0) continue;
    const core::Vec3 d = X(topo.to(h0)) - X(topo.from(h0));
    const double l = d.norm();
    if (l <= 0) continue;
    const core::Vec3 u = d / l;
    const core::Vec3& n0 = geom.face_normal[h0 / 3];
    const core::Vec3& n1 = geom.face_normal[h1 / 3];
    const double beta = std::atan2(n0.cross(n1).dot(u), n0.dot(n1));
    edge_term[e] = beta * l * (u * u.transpose());
  }
  PrincipalCurvatures pc;
  pc.face_cross_angle.resize(nf);
  pc.face_anisotropy.resize(nf);
  pc.face_kmax.resize(nf);
  pc.face_kmin.resize(nf);
  pc.face_max_direction.resize(nf);
  std::vector<Mat3> face_tensor(nf);
  const double scale = std::sqrt(geom.total_area);  // curvature at total area 1
  std::vector<int> stencil;
  for (int f = 0; f < nf; ++f) {
    // The face and its neighbours; their distinct edges (9 for an interior face).
    stencil.clear();
    for (int c = 0; c < 3; ++c) stencil.push_back(topo.edge(3 * f + c));
    for (int c = 0; c < 3; ++c) {
      const int t = topo.twin(3 * f + c);
      if (t < 0) continue;
      const int g = t / 3;
      for (int k = 0; k < 3; ++k)
        if (3 * g + k != t) stencil.push_back(topo.edge(3 * g + k));
    }
    // |B| = the area the stencil's edges stand for: a third of each face next to each edge
    // (counting the 4 triangles instead would overestimate k by 3/2: the outer 6 edges are shared).
    Mat3 t = Mat3::Zero();
    double area = 0.0;
    for (int e : stencil) {
      t += edge_term[e];
      const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
      area += (geom.face_area[h0 / 3] + (h1 >= 0 ? geom.face_area[h1 / 3] : 0.0)) / 3.0;
    }
    t /= std::max(area, 1e-300);
    face_tensor[f] = t;
    double kmax, kmin, angle;
    principal_from_tensor(t, geom.face_basis_x[f], geom.face_basis_y[f], geom.face_normal[f], kmax, kmin,
                          pc.face_max_direction[f], angle);
    pc.face_kmax[f] = kmax;
    pc.face_kmin[f] = kmin;
    pc.face_cross_angle[f] = angle;
    pc.face_anisotropy[f] =
        std::abs(kmax - kmin) * scale / ((std::abs(kmax) + std::abs(kmin)) * scale + aspect_epsilon);
  }
  pc.vertex_kmax.assign(nv, 0.0);
  pc.vertex_kmin.assign(nv, 0.0);
  pc.vertex_max_direction.assign(nv, core::Vec3::Zero());
  for (int v = 0; v < nv; ++v) {
    if (topo.is_isolated_vertex(v)) continue;
    Mat3 t = Mat3::Zero();
    core::Vec3 n = core::Vec3::Zero();
    double area = 0.0;
    for (const int* pc_ = topo.vertex_corners_begin(v); pc_ != topo.vertex_corners_end(v); ++pc_) {
      const int f = *pc_ / 3;
      t += geom.face_area[f] * face_tensor[f];
      n += geom.face_area[f] * geom.face_normal[f];
      area += geom.face_area[f];
    }
    if (area <= 0 || n.norm() <= 0) continue;
    t /= area;
    n.normalize();
    // Tangent basis: project the first corner's outgoing edge.
    const int h = *topo.vertex_corners_begin(v);
    core::Vec3 t1 = X(topo.to(h)) - X(v);
    t1 -= t1.dot(n) * n;
    if (t1.norm() <= 0) continue;
    t1.normalize();
    const core::Vec3 t2 = n.cross(t1);
    double angle;
    principal_from_tensor(t, t1, t2, n, pc.vertex_kmax[v], pc.vertex_kmin[v], pc.vertex_max_direction[v], angle);
  }
  return pc;
}

std::vector<double> curvature_cross_field(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                          const PrincipalCurvatures& pc, const std::vector<char>& edge_constrained,
                                          const CurvatureFieldOptions& options, CurvatureFieldReport* report) {
  using core::Error;
  using core::ErrorCode;
  const int nf = topo.num_faces(), nv = topo.num_vertices();
  if (!(options.diffusion_time >= 0.0) || !(options.gaussian_epsilon > 0.0) || !(options.aspect_epsilon > 0.0) ||
      !(options.max_aspect_ratio >= 1.0))
    throw Error(ErrorCode::bad_config,
                "curvature field: need diffusion_time >= 0, gaussian_epsilon > 0, aspect_epsilon > 0, "
                "max_aspect_ratio >= 1");
  CurvatureFieldReport rep;
  const std::vector<double> target = face_alignment_angles(topo, geom, edge_constrained);
  std::vector<int> unknown(nf, -1);
  std::vector<Complex> known(nf, Complex(0.0, 0.0)), z0(nf);
  int n = 0;
  for (int f = 0; f < nf; ++f) {
    z0[f] = pc.face_anisotropy[f] * std::polar(1.0, 4.0 * pc.face_cross_angle[f]);
    rep.mean_anisotropy += geom.face_area[f] * pc.face_anisotropy[f];
    if (std::isnan(target[f])) {
      unknown[f] = n++;
    } else {
      known[f] = std::polar(1.0, 4.0 * target[f]);
      ++rep.num_fixed_faces;
    }
  }
  rep.mean_anisotropy /= geom.total_area;

  // Gaussian curvature per face (mean of the vertex angle-defect densities), at total area 1.
  std::vector<double> vertex_k(nv, 0.0);
  for (int v = 0; v < nv; ++v)
    if (!topo.is_isolated_vertex(v) && !topo.is_boundary_vertex(v) && geom.vertex_area[v] > 0)
      vertex_k[v] = geom.angle_defect[v] / geom.vertex_area[v] * geom.total_area;

  std::vector<Complex> z = known;
  if (n > 0) {
    const ConnectionSystem sys = assemble_connection_laplacian(topo, geom, unknown, n, known);
    // (M_a + t A) z = M_a z0 - t A_fc z_c, M_a = diag(A_f (|K_f| + eps)): dz/dt = a Delta z (paper 6.4.2).
    const double t = options.diffusion_time * geom.total_area;
    Eigen::VectorXd ma(2 * n), b(2 * n);
    for (int f = 0; f < nf; ++f) {
      const int i = unknown[f];
      if (i < 0) continue;
      double k = 0.0;
      for (int c = 0; c < 3; ++c) k += vertex_k[topo.from(3 * f + c)] / 3.0;
      ma[2 * i] = ma[2 * i + 1] = geom.face_area[f] * (std::abs(k) + options.gaussian_epsilon);
      block_put(b, i, ma[2 * i] * z0[f]);
    }
    core::SparseMatrix lhs = t * sys.a;
    for (int k = 0; k < 2 * n; ++k) lhs.coeffRef(k, k) += ma[k];
    core::SparseSolver solver(core::SolverKind::spd);
    solver.compute(lhs);
    const Eigen::VectorXd x = solver.solve(Eigen::VectorXd(b + t * sys.rhs));
    for (int f = 0; f < nf; ++f)
      if (unknown[f] >= 0) z[f] = block_get(x, unknown[f]);
  }
  std::vector<double> xi(nf);
  for (int f = 0; f < nf; ++f)
    xi[f] = unknown[f] >= 0 ? (std::abs(z[f]) > 0 ? std::arg(z[f]) / 4.0 : pc.face_cross_angle[f]) : target[f];
  rep.energy = cross_field_energy(topo, geom, xi);
  if (report) *report = rep;
  return xi;
}

std::vector<double> curvature_aspect_targets(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                             const PrincipalCurvatures& pc, const FrameField& ff,
                                             const CurvatureFieldOptions& options) {
  const int nv = topo.num_vertices();
  const double scale = std::sqrt(geom.total_area), eps = options.aspect_epsilon;
  const double max_v0 = 0.5 * std::log(options.max_aspect_ratio);
  std::vector<double> v0(nv, 0.0);
  for (int v = 0; v < nv; ++v) {
    if (topo.is_isolated_vertex(v)) continue;
    const double r = (std::abs(pc.vertex_kmax[v]) * scale + eps) / (std::abs(pc.vertex_kmin[v]) * scale + eps);
    const double magnitude = std::min(0.5 * std::log(r), max_v0);  // r >= 1 by construction
    double vote = 0.0;
    for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c) {
      const int f = *c / 3;
      const double dir = geom.angle_in_face(f, pc.vertex_max_direction[v]);
      vote += ff.corner_sign[*c] * std::cos(2.0 * (ff.face_angle[f] - dir)) * geom.face_area[f];
    }
    v0[v] = vote >= 0 ? magnitude : -magnitude;
  }
  return v0;
}

}  // namespace rsp::stages
