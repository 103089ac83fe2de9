#include "core/union_find.h"
#include "stages/frame_field/trivial_connection.h"

#include <cmath>
#include <deque>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/sparse_solver.h"

namespace rsp::stages {
namespace {

using core::UnionFind;

using Triplet = Eigen::Triplet<double>;
constexpr double kQuarter = M_PI / 2.0;

double wrap_quarter(double a) {  // to (-pi/4, pi/4]
  return a - std::ceil(a / kQuarter - 0.5) * kQuarter;
}


// x = C^T (C C^T)^{-1} b: the minimal-norm solution of C x = b (C full row rank).
Eigen::VectorXd min_norm_solve(const core::SparseMatrix& c, const Eigen::VectorXd& b) {
  core::SparseMatrix cct = c * core::SparseMatrix(c.transpose());
  cct.makeCompressed();
  core::SparseSolver solver(core::SolverKind::spd);
  solver.compute(cct);
  return c.transpose() * solver.solve(b);
}

}  // namespace

std::vector<double> trivial_connection_field(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                             const std::vector<std::array<int, 2>>& cones, int seed_face,
                                             TrivialConnectionReport* report) {
  using core::Error;
  using core::ErrorCode;
  const int nf = topo.num_faces(), ne = topo.num_edges(), nv = topo.num_vertices();
  if (nf == 0) throw Error(ErrorCode::bad_input_data, "prescribed cones: mesh has no faces");
  if (topo.num_components() > 1)
    throw Error(ErrorCode::bad_input_data, "prescribed cones: mesh has several connected components");
  if (seed_face < 0 || seed_face >= nf)
    throw Error(ErrorCode::bad_input_data, "prescribed cones: seed_face out of range");
  const bool closed = topo.num_boundary_loops() == 0;

  // Validate the cone list.
  std::vector<int> quarter(nv, 0);
  std::vector<char> listed(nv, 0);
  long sum_k = 0;
  for (const auto& cone : cones) {
    const int v = cone[0];
    std::ostringstream os;
    if (v < 0 || v >= nv) {
      os << "frame_field.cones: vertex " << v << " out of range [0, " << nv << ")";
      throw Error(ErrorCode::bad_config, os.str());
    }
    if (listed[v]) {
      os << "frame_field.cones: vertex " << v << " listed twice";
      throw Error(ErrorCode::bad_config, os.str());
    }
    if (topo.is_isolated_vertex(v) || topo.is_boundary_vertex(v)) {
      os << "frame_field.cones: vertex " << v << " is " << (topo.is_isolated_vertex(v) ? "isolated" : "on the boundary")
         << "; cones must be interior vertices";
      throw Error(ErrorCode::bad_config, os.str());
    }
    listed[v] = 1;
    quarter[v] = cone[1];
    sum_k += cone[1];
  }
  const int chi = topo.euler_characteristic();
  if (closed && sum_k != 4L * chi) {
    std::ostringstream os;
    os << "frame_field.cones violate Poincare-Hopf: the indices sum to " << sum_k << "/4 = " << sum_k / 4.0
       << ", but this closed mesh has Euler characteristic " << chi << " (genus " << topo.genus()
       << "), so they must sum to " << chi << " (" << 4 * chi << " quarter turns)";
    throw Error(ErrorCode::bad_config, os.str());
  }

  // Dual BFS tree from the seed face.
  std::vector<int> parent_edge(nf, -1), parent_face(nf, -1), depth(nf, -1), order;
  std::vector<char> dual_tree(ne, 0);
  order.reserve(nf);
  depth[seed_face] = 0;
  order.push_back(seed_face);
  for (size_t q = 0; q < order.size(); ++q) {
    const int f = order[q];
    for (int c = 0; c < 3; ++c) {
      const int t = topo.twin(3 * f + c);
      if (t < 0) continue;
      const int g = t / 3;
      if (depth[g] >= 0) continue;
      depth[g] = depth[f] + 1;
      parent_face[g] = f;
      parent_edge[g] = topo.edge(t);
      dual_tree[topo.edge(t)] = 1;
      order.push_back(g);
    }
  }
  // +1 when crossing e from face a means a holds h0 (transport f0 -> f1).
  auto crossing_sign = [&](int e, int from_face) { return topo.edge_h0(e) / 3 == from_face ? 1.0 : -1.0; };

  // Primal spanning forest on the remaining edges (boundary vertices merged): leftover = generators.
  UnionFind uf(nv);
  int first_boundary = -1;
  for (int v = 0; v < nv; ++v)
    if (topo.is_boundary_vertex(v)) {
      if (first_boundary < 0) first_boundary = v;
      uf.unite(first_boundary, v);
    }
  std::vector<int> generator_edges;
  for (int e = 0; e < ne; ++e) {
    if (dual_tree[e] || topo.is_boundary_edge(e)) continue;
    const int h = topo.edge_h0(e);
    if (!uf.unite(topo.from(h), topo.to(h))) generator_edges.push_back(e);
  }
  const int expected = closed ? 2 - chi : 1 - chi;
  RSP_ASSERT(static_cast<int>(generator_edges.size()) == expected,
             "tree-cotree found " << generator_edges.size() << " generators, expected " << expected);

  // Constraint rows.
  std::vector<Triplet> vt;
  std::vector<double> vb;
  int last_interior = -1;
  for (int v = 0; v < nv; ++v)
    if (!topo.is_isolated_vertex(v) && !topo.is_boundary_vertex(v)) last_interior = v;
  for (int v = 0; v < nv; ++v) {
    if (topo.is_isolated_vertex(v) || topo.is_boundary_vertex(v)) continue;
    if (closed && v == last_interior) continue;  // implied by the others (Poincare-Hopf holds)
    const int row = static_cast<int>(vb.size());
    for (const int* pc = topo.vertex_corners_begin(v); pc != topo.vertex_corners_end(v); ++pc) {
      const int hin = core::HalfedgeMesh::prev(*pc);
      if (topo.twin(hin) >= 0) vt.emplace_back(row, topo.edge(hin), topo.edge_sign(hin));
    }
    vb.push_back(2.0 * M_PI * quarter[v] / 4.0 - geom.angle_defect[v]);
  }
  const int num_vertex_rows = static_cast<int>(vb.size());
  // Generator cycles: cross e from f0 to f1, then back to f0 through the dual tree.
  std::vector<std::vector<std::pair<int, double>>> gen_cycles;
  for (int e : generator_edges) {
    std::vector<std::pair<int, double>> cyc;
    const int f0 = topo.edge_h0(e) / 3, f1 = topo.edge_h1(e) / 3;
    cyc.emplace_back(e, 1.0);
    int a = f1, b = f0;
    std::vector<std::pair<int, double>> down;  // from the LCA down to f0, collected upwards
    while (a != b) {
      if (depth[a] >= depth[b]) {
        cyc.emplace_back(parent_edge[a], crossing_sign(parent_edge[a], a));  // a -> parent(a)
        a = parent_face[a];
      } else {
        down.emplace_back(parent_edge[b], crossing_sign(parent_edge[b], parent_face[b]));  // parent(b) -> b
        b = parent_face[b];
      }
    }
    cyc.insert(cyc.end(), down.rbegin(), down.rend());
    gen_cycles.push_back(std::move(cyc));
  }

  auto build = [&](int rows, const std::vector<Triplet>& t) {
    core::SparseMatrix c(rows, ne);
    c.setFromTriplets(t.begin(), t.end());
    c.makeCompressed();
    return c;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(ne);
  if (num_vertex_rows > 0)
    x = min_norm_solve(build(num_vertex_rows, vt), Eigen::Map<const Eigen::VectorXd>(vb.data(), num_vertex_rows));
  if (!gen_cycles.empty()) {
    std::vector<Triplet> t = vt;
    std::vector<double> b = vb;
    for (const auto& cyc : gen_cycles) {
      double holonomy = 0.0, current = 0.0;
      const int row = static_cast<int>(b.size());
      for (const auto& [e, s] : cyc) {
        holonomy += s * (geom.edge_transport[e] + x[e]);
        current += s * x[e];
        t.emplace_back(row, e, s);
      }
      b.push_back(current - wrap_quarter(holonomy));  // nearest multiple of pi/2
    }
    x = min_norm_solve(build(static_cast<int>(b.size()), t), Eigen::Map<const Eigen::VectorXd>(b.data(), b.size()));
  }

  // Transport along the dual tree: xi_g = xi_f +- (T_e + x_e).
  std::vector<double> xi(nf, 0.0);
  for (int f : order) {
    if (f == seed_face) continue;
    const int e = parent_edge[f];
    xi[f] = core::wrap_angle(xi[parent_face[f]] + crossing_sign(e, parent_face[f]) * (geom.edge_transport[e] + x[e]));
  }
  TrivialConnectionReport rep;
  rep.num_vertex_rows = num_vertex_rows;
  rep.num_generator_rows = static_cast<int>(gen_cycles.size());
  rep.adjustment_norm = x.norm();
  rep.max_adjustment = x.cwiseAbs().maxCoeff();
  for (int e = 0; e < ne; ++e) {
    if (dual_tree[e] || topo.is_boundary_edge(e)) continue;
    const int f0 = topo.edge_h0(e) / 3, f1 = topo.edge_h1(e) / 3;
    rep.max_mismatch =
        std::max(rep.max_mismatch, std::abs(wrap_quarter(xi[f1] - xi[f0] - geom.edge_transport[e] - x[e])));
  }
  RSP_ASSERT(rep.max_mismatch < 1e-6, "trivial connection is not consistent: mismatch " << rep.max_mismatch);
  if (report) *report = rep;
  return xi;
}

}  // namespace rsp::stages
