// Greedy MIQ-style rounding (QUANTIZE_EXTRACT.md 3.1, 6.3 "Q-baseline"): integer set = cone
// coordinates, feature/boundary iso-values and cut translations; after each rounded batch the
// seamless map is re-solved in the reduced variables (cotan least squares to the scaled map).
// One attempt at one scale (rounding_attempt.h); which attempts run and how the scale grows is the
// retry schedule (retry_schedule.cpp).
#include <algorithm>
#include <array>
#include <memory>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/sparse_solver.h"
#include "core/variable_reducer.h"
#include "quantize/angle_sums.h"
#include "quantize/cone_merge.h"
#include "quantize/cone_offsets.h"
#include "quantize/disk_charts.h"
#include "quantize/feature_sectors.h"
#include "core/exact_predicates.h"
#include "quantize/grid_math.h"
#include "quantize/igm_assemble.h"
#include "quantize/local_repair.h"
#include "quantize/quantize.h"
#include "quantize/reduced_solve.h"
#include "quantize/rounding_attempt.h"
#include "quantize/untangle.h"

namespace rsp::quantize {

using core::HalfedgeMesh;
using core::VariableReducer;
using Eigen::Vector2d;
using Term = VariableReducer::Term;
using namespace detail;

namespace {

struct IntegerFunctional {
  std::vector<Term> terms;
  int priority_class = 0;  // rounding order: 0 cones, 1 cut nodes, 2 feature iso-values, 3 cut translations
};

int var(int dv, int k) { return 2 * dv + k; }

}  // namespace

Problem detail::make_problem(const SeamlessMap& map) {
  Problem p;
  p.map = &map;
  p.topo = HalfedgeMesh(map.mesh.triangles, map.mesh.num_vertices());
  p.charts = build_disk_charts(map, p.topo);
  const core::Geometry geo = core::compute_geometry(map.mesh, p.topo);
  p.weight = geo.halfedge_cot_weight;
  for (double& w : p.weight)
    if (!std::isfinite(w)) w = 0.0;
    else w = std::clamp(w, -1e6, 1e6);
  const int ne = p.topo.num_edges();
  p.feature_axis.assign(ne, -1);
  const auto& uv = p.charts.corner_uv;
  for (int e = 0; e < ne; ++e) {
    if (!map.edge_feature[e] && !p.topo.is_boundary_edge(e)) continue;
    const int h0 = p.topo.edge_h0(e);
    const Vector2d d = uv[HalfedgeMesh::next(h0)] - uv[h0];
    const int k = std::abs(d.x()) <= std::abs(d.y()) ? 0 : 1;
    if (std::abs(d[k]) > 1e-6 * d.norm() + 1e-12 * std::max(1.0, p.charts.uv_extent)) {
      std::ostringstream os;
      os << "quantize: " << (map.edge_feature[e] ? "feature" : "boundary") << " edge " << e << " (vertices "
         << p.topo.from(h0) << ", " << p.topo.to(h0) << ") is not aligned with an iso-line of the seamless map"
         << " (uv direction " << d.x() << ", " << d.y() << ")";
      throw core::Error(core::ErrorCode::bad_input_data, os.str());
    }
    p.feature_axis[e] = k;
  }
  for (int v = 0; v < map.mesh.num_vertices(); ++v) p.num_cones += map.vertex_index_quarters[v] != 0;
  const int nf = p.topo.num_faces();
  double uv_area = 0.0, area3 = 0.0;
  p.shape3d.resize(nf);
  p.disk_faces.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Vector2d d1 = uv[3 * f + 1] - uv[3 * f], d2 = uv[3 * f + 2] - uv[3 * f];
    uv_area += 0.5 * std::abs(d1.x() * d2.y() - d1.y() * d2.x());
    const core::Vec3 q0 = map.mesh.vertices.row(map.mesh.triangles(f, 0));
    const core::Vec3 e1 = core::Vec3(map.mesh.vertices.row(map.mesh.triangles(f, 1))) - q0;
    const core::Vec3 e2 = core::Vec3(map.mesh.vertices.row(map.mesh.triangles(f, 2))) - q0;
    const double l1 = e1.norm();
    const double cr = e1.cross(e2).norm();
    area3 += 0.5 * cr;
    p.shape3d[f] = {Vector2d(0, 0), Vector2d(l1, 0),
                    l1 > 0 ? Vector2d(e1.dot(e2) / l1, cr / l1) : Vector2d(0, 0)};
    for (int c = 0; c < 3; ++c) p.disk_faces[f][c] = p.charts.corner_disk_vertex[3 * f + c];
  }
  const double k3 = area3 > 0 ? std::sqrt(uv_area / area3) : 1.0;
  for (auto& t : p.shape3d)
    for (auto& q : t) q *= k3;
  p.target_uv = p.charts.corner_uv;
  return p;
}

namespace {

// Seam (4.4 form A: rotational seamlessness across cuts) and alignment rows.
void add_map_constraints(const Problem& p, VariableReducer& red) {
  const auto& topo = p.topo;
  const auto& ch = p.charts;
  const auto& dv = ch.corner_disk_vertex;
  const int ne = topo.num_edges();
  for (int e = 0; e < ne; ++e) {
    if (!ch.edge_cut[e]) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const int a0 = dv[h0], b0 = dv[HalfedgeMesh::next(h0)], b1 = dv[h1], a1 = dv[HalfedgeMesh::next(h1)];
    const Eigen::Matrix2d rm = rotation_matrix_quarters(ch.edge_rotation[e]);
    for (int k = 0; k < 2; ++k) {
      std::vector<Term> row = {{var(b1, k), 1.0}, {var(a1, k), -1.0}};
      for (int j = 0; j < 2; ++j)
        if (rm(k, j) != 0.0) {
          row.push_back({var(b0, j), -rm(k, j)});
          row.push_back({var(a0, j), rm(k, j)});
        }
      red.add_equality(row, 0.0, e);
    }
  }
  for (int e = 0; e < ne; ++e) {
    const int k = p.feature_axis[e];
    if (k < 0) continue;
    const int h0 = topo.edge_h0(e);
    red.add_equality({{var(dv[HalfedgeMesh::next(h0)], k), 1.0}, {var(dv[h0], k), -1.0}}, 0.0, e);
  }
}

// Energy sum_h w_h |x_to - x_from - s d0_h|^2 + lambda |x - xref|^2 (gauge), d0 = target_uv edges.
void assemble_energy(const Problem& p, double scale, const std::vector<double>& face_factor, core::SparseMatrix& a,
                     Eigen::VectorXd& b) {
  const auto& dv = p.charts.corner_disk_vertex;
  const int ndv = p.charts.num_disk_vertices, n = 2 * ndv, nh = p.topo.num_halfedges();
  Eigen::VectorXd xref = Eigen::VectorXd::Zero(n), cnt = Eigen::VectorXd::Zero(ndv);
  for (int h = 0; h < nh; ++h) {
    xref.segment<2>(2 * dv[h]) += scale * p.target_uv[h];
    cnt[dv[h]] += 1.0;
  }
  for (int i = 0; i < ndv; ++i) xref.segment<2>(2 * i) /= std::max(1.0, cnt[i]);
  std::vector<Eigen::Triplet<double>> trip;
  b = Eigen::VectorXd::Zero(n);
  double wsum = 0.0;
  for (int h = 0; h < nh; ++h) {
    const double w = p.weight[h] * face_factor[HalfedgeMesh::face(h)];
    wsum += std::abs(w);
    const int i = dv[h], j = dv[HalfedgeMesh::next(h)];
    const Vector2d g = scale * (p.target_uv[HalfedgeMesh::next(h)] - p.target_uv[h]);
    for (int k = 0; k < 2; ++k) {
      trip.emplace_back(var(i, k), var(i, k), w);
      trip.emplace_back(var(j, k), var(j, k), w);
      trip.emplace_back(var(i, k), var(j, k), -w);
      trip.emplace_back(var(j, k), var(i, k), -w);
      b[var(j, k)] += w * g[k];
      b[var(i, k)] -= w * g[k];
    }
  }
  const double lambda = 1e-9 * std::max(1e-300, wsum / std::max(1, n));
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, lambda);
  b += lambda * xref;
  a.resize(n, n);
  a.setFromTriplets(trip.begin(), trip.end());
}

// Minimizer y of the energy in the reduced variables x = t y + x0: solve_reduced / ReducedSolver
// (reduced_solve.h).

// Untangler mesh at `scale`: reference = target triangles, 3D shape where they are not positive.
// shape_reference: the 3D shapes everywhere (the RSP uv triangles are strongly anisotropic near folds;
// on fandisk this untangles 16 -> 6 instead of 16 -> 15).
UntangleMesh untangle_mesh_at(const Problem& p, double scale, bool shape_reference = false, bool angle_guard = true) {
  const int nf = p.topo.num_faces();
  std::vector<std::array<Vector2d, 3>> ref(nf), fb(nf);
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      ref[f][c] = scale * p.target_uv[3 * f + c];
      fb[f][c] = scale * p.shape3d[f][c];
    }
  UntangleMesh m = make_untangle_mesh(p.disk_faces, p.charts.num_disk_vertices, shape_reference ? fb : ref, &fb);
  if (!angle_guard) return m;
  m.corner_vertex.resize(3 * nf);  // angle-sum guard: no pass may move a 2 pi winding between vertices
  for (int h = 0; h < 3 * nf; ++h) m.corner_vertex[h] = p.topo.from(h);
  m.vertex_expected_sum.resize(p.topo.num_vertices());
  for (int v = 0; v < p.topo.num_vertices(); ++v)
    m.vertex_expected_sum[v] = expected_angle_sum(p.topo, p.map->vertex_index_quarters, v);
  return m;
}

// Pre-rounding untangler (QUANTIZE_EXTRACT.md 7 level 1): seamless + aligned map at scale 1.
UntangleReport untangle_input(Problem& p, bool angle_guard) {
  VariableReducer red(2 * p.charts.num_disk_vertices);
  add_map_constraints(p, red);
  core::SparseMatrix t, a;
  Eigen::VectorXd x0, b;
  red.build(t, x0);
  assemble_energy(p, 1.0, std::vector<double>(p.topo.num_faces(), 1.0), a, b);
  Eigen::VectorXd y = solve_reduced(a, b, t, x0);
  const UntangleMesh um = untangle_mesh_at(p, 1.0, true, angle_guard);
  const UntangleReport rep = untangle(um, t, x0, y);
  const Eigen::VectorXd x = t * y + x0;
  for (int h = 0; h < p.topo.num_halfedges(); ++h) p.target_uv[h] = x.segment<2>(2 * p.charts.corner_disk_vertex[h]);
  return rep;
}

}  // namespace

int detail::count_face_clusters(const HalfedgeMesh& topo, const std::vector<int>& faces) {
  // union-find over the faces; two faces are joined when they share a mesh vertex
  std::vector<int> parent(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<int> owner(topo.num_vertices(), -1);
  int clusters = static_cast<int>(faces.size());
  for (size_t i = 0; i < faces.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const int v = topo.from(3 * faces[i] + c);
      if (owner[v] < 0) {
        owner[v] = static_cast<int>(i);
        continue;
      }
      const int a = find(owner[v]), b = find(static_cast<int>(i));
      if (a != b) parent[a] = b, --clusters;
    }
  return clusters;
}

// second_choice: integer functionals rounded to their second-nearest integer (cone separation retry).
// first: integer functionals rounded before every class (parity conflict retry: backtracking over
// the batches that fixed their holonomy to a half integer).
AttemptResult detail::attempt(const Problem& p, double scale, const QuantizeOptions& opt,
                              const std::set<int>& second_choice, const std::set<int>& first,
                              double close_cone_probe_distance) {
  AttemptResult res;
  const auto& topo = p.topo;
  const auto& ch = p.charts;
  const auto& dv = ch.corner_disk_vertex;
  const int ndv = ch.num_disk_vertices, n = 2 * ndv, ne = topo.num_edges(), nh = topo.num_halfedges();
  VariableReducer red(n);
  add_map_constraints(p, red);

  // Integer set.
  std::vector<IntegerFunctional> ints;
  std::vector<std::array<int, 2>> cone_ints(topo.num_vertices(), {-1, -1});
  for (int v = 0; v < topo.num_vertices(); ++v) {
    if (p.map->vertex_index_quarters[v] == 0 || topo.is_isolated_vertex(v)) continue;
    const int c = *topo.vertex_corners_begin(v);
    for (int k = 0; k < 2; ++k) {
      cone_ints[v][k] = static_cast<int>(ints.size());
      ints.push_back({{{var(dv[c], k), 1.0}}, 0});
    }
  }
  // Cut-graph nodes (branch points, cut ends on the boundary) on integer points, so that every arc
  // translation follows from integer end points and no half-integer conflicts arise (3.2, 4.3).
  std::vector<int> cut_degree(topo.num_vertices(), 0);
  for (int e = 0; e < ne; ++e)
    if (ch.edge_cut[e]) ++cut_degree[topo.from(topo.edge_h0(e))], ++cut_degree[topo.to(topo.edge_h0(e))];
  for (int v = 0; v < topo.num_vertices() && opt.round_cut_nodes; ++v) {
    if (p.map->vertex_index_quarters[v] != 0) continue;
    if (!(cut_degree[v] >= 3 || (cut_degree[v] >= 1 && topo.is_boundary_vertex(v)))) continue;
    // first copy only: the other copies follow through the (integer) arc translations; rounding
    // them independently could force a leaf cone onto a half-integer fixed point
    const int c = *topo.vertex_corners_begin(v);
    for (int k = 0; k < 2; ++k) ints.push_back({{{var(dv[c], k), 1.0}}, 1});
  }
  for (int e = 0; e < ne; ++e)
    if (p.feature_axis[e] >= 0) ints.push_back({{{var(dv[topo.edge_h0(e)], p.feature_axis[e]), 1.0}}, 2});
  for (int e = 0; e < ne; ++e) {
    if (!ch.edge_cut[e]) continue;
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const int a0 = dv[h0], a1 = dv[HalfedgeMesh::next(h1)];
    const Eigen::Matrix2d rm = rotation_matrix_quarters(ch.edge_rotation[e]);
    for (int k = 0; k < 2; ++k) {
      IntegerFunctional f{{{var(a1, k), 1.0}}, 3};
      for (int j = 0; j < 2; ++j)
        if (rm(k, j) != 0.0) f.terms.push_back({var(a0, j), -rm(k, j)});
      ints.push_back(f);
    }
  }
  res.num_integer = static_cast<int>(ints.size());
  // Edges between two cones, as the disk vertices of their endpoints in one face (separation check).
  std::vector<std::pair<int, int>> cone_edges;
  for (int h = 0; h < nh; ++h) {
    const int a = topo.from(h), b = topo.to(h);
    if ((a > b && topo.twin(h) >= 0) || cone_ints[a][0] < 0 || cone_ints[b][0] < 0) continue;
    cone_edges.push_back({dv[h], dv[HalfedgeMesh::next(h)]});
  }
  // Cone pairs a few faces apart in one chart (BFS across non-cut edges): two cones on one grid point
  // collapse every triangle between them (spot at 1k: two +1/4 cones 3 faces apart onto (12,-13)).
  if (opt.separate_adjacent_cones && opt.cone_separation_rings > 1) {
    std::set<std::pair<int, int>> seen;
    for (const auto& pr : cone_edges) seen.insert({std::min(pr.first, pr.second), std::max(pr.first, pr.second)});
    std::vector<int> stamp(topo.num_faces(), -1), front, nx;
    for (int h = 0; h < nh; ++h) {
      if (cone_ints[topo.from(h)][0] < 0) continue;
      const int f0 = HalfedgeMesh::face(h);
      std::vector<int> reached = {f0};
      stamp[f0] = h;
      front = {f0};
      for (int ring = 0; ring < opt.cone_separation_rings; ++ring) {
        nx.clear();
        for (const int g : front)
          for (int c = 0; c < 3; ++c) {
            const int tw = topo.twin(3 * g + c);
            if (tw < 0 || ch.edge_cut[topo.edge(tw)] || stamp[HalfedgeMesh::face(tw)] == h) continue;
            stamp[HalfedgeMesh::face(tw)] = h;
            nx.push_back(HalfedgeMesh::face(tw));
            reached.push_back(HalfedgeMesh::face(tw));
          }
        front.swap(nx);
      }
      for (const int g : reached)
        for (int c = 0; c < 3; ++c) {
          const int h2 = 3 * g + c;
          if (topo.from(h2) == topo.from(h) || cone_ints[topo.from(h2)][0] < 0 || dv[h2] == dv[h]) continue;
          if (seen.insert({std::min(dv[h], dv[h2]), std::max(dv[h], dv[h2])}).second) cone_edges.push_back({dv[h], dv[h2]});
        }
    }
  }
  std::vector<double> rounding_residue(ints.size(), 0.0);

  core::SparseMatrix a;
  Eigen::VectorXd b;
  std::vector<double> face_factor(topo.num_faces(), 1.0);
  assemble_energy(p, scale, face_factor, a, b);

  Eigen::VectorXd x, y, x0;
  core::SparseMatrix t;
  ReducedSolver solver(opt.reuse_solver_ordering);  // the attempt's solves share one pivot order
  auto solve = [&]() {
    red.build(t, x0);
    y = solver.solve(a, b, t, x0, red.free_variables());
    x = t * y + x0;
    ++res.solves;
  };
  auto value = [&](const IntegerFunctional& f) {
    double s = 0.0;
    for (const auto& [i, c] : f.terms) s += c * x[i];
    return s;
  };
  auto reduced_in = [&](const VariableReducer& rd, const IntegerFunctional& f, double* constant) {
    std::vector<Term> acc;
    *constant = 0.0;
    for (const auto& [i, c] : f.terms) {
      double ci = 0.0;
      const std::vector<Term> ex = rd.expression(i, &ci);
      acc = core::axpy_terms(acc, c, ex, 1e-13);
      *constant += c * ci;
    }
    return acc;
  };
  auto reduced = [&](const IntegerFunctional& f, double* constant) { return reduced_in(red, f, constant); };
  // Parity guard: rounding f to k must not force another open integer onto a non-integer value
  // (e.g. a cone onto a half-integer holonomy fixed point, 2.5). Tries k, then the other neighbours.
  auto creates_conflict = [&](const IntegerFunctional& f, double k, const std::vector<int>& open_ids) {
    VariableReducer trial = red;
    if (trial.add_equality(f.terms, k, -1).status == core::RowStatus::inconsistent) return true;
    for (const int j : open_ids) {
      double c = 0.0;
      if (reduced_in(trial, ints[j], &c).empty() && std::abs(c - std::round(c)) > opt.integer_tolerance) return true;
    }
    return false;
  };

  solve();
  // Cones of close pairs in the continuous solution (close_cone_probe_distance; the cone offset
  // retry's pairs, cone_offsets.h): the schedule asks whether a failure is near one of them.
  std::vector<char> close_pair_cone;
  if (close_cone_probe_distance > 0.0) {
    close_pair_cone.assign(topo.num_vertices(), 0);
    std::vector<int> disk_to_mesh(ndv, -1);
    for (int h = 0; h < nh; ++h) disk_to_mesh[dv[h]] = topo.from(h);
    for (const auto& [da, db] :
         close_cone_pairs(topo, ch.edge_cut, dv, p.map->vertex_index_quarters, x, close_cone_probe_distance))
      close_pair_cone[disk_to_mesh[da]] = close_pair_cone[disk_to_mesh[db]] = 1;
  }
  // Cone-feature offsets (issue 5, M6 / S9 / M9 4k: a -1/4 cone 0.2-0.6 units off a feature line it
  // shares a face with is rounded onto the line, sometimes through a translation, and the face
  // degenerates): pin the cone's coordinate across the line to the line's value +-1 (the side of the
  // continuous map) in that face's chart, before any rounding. Integer differences keep the map an IGM.
  std::vector<std::pair<std::vector<Term>, double>> pins;
  if (opt.pin_cone_feature_offsets) {
    std::vector<char> vfeature(topo.num_vertices(), 0);
    for (int e = 0; e < ne; ++e)
      if (p.feature_axis[e] >= 0) vfeature[topo.from(topo.edge_h0(e))] = vfeature[topo.to(topo.edge_h0(e))] = 1;
    std::set<std::pair<int, int>> seen;
    for (int f = 0; f < topo.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) {
        const int hc = 3 * f + c, v = topo.from(hc);
        if (cone_ints[v][0] < 0 || vfeature[v]) continue;
        const int h = 3 * f + (c + 1) % 3;  // the edge opposite the cone
        if (p.feature_axis[topo.edge(h)] < 0) continue;
        const Vector2d d = x.segment<2>(2 * dv[HalfedgeMesh::next(h)]) - x.segment<2>(2 * dv[h]);
        const int k = std::abs(d.x()) <= std::abs(d.y()) ? 0 : 1;
        const double diff = x[var(dv[hc], k)] - x[var(dv[h], k)];
        if (!(std::abs(diff) < opt.pin_cone_feature_max_distance) || std::abs(diff) < 1e-9) continue;
        if (!seen.insert({var(dv[hc], k), var(dv[h], k)}).second) continue;
        std::vector<Term> terms = {{var(dv[hc], k), 1.0}, {var(dv[h], k), -1.0}};
        const double val = diff > 0 ? 1.0 : -1.0;
        const VariableReducer keep = red;
        if (red.add_equality(terms, val, -1).status == core::RowStatus::inconsistent) {
          red = keep;
          continue;
        }
        pins.push_back({terms, val});
      }
    if (pins.empty()) {  // the same rounding as without the pins (the caller's retry is pointless)
      res.outcome = "no cone-feature pins";
      return res;
    }
    core::log_info("quantize: scale " + std::to_string(scale) + ": " + std::to_string(pins.size()) +
                   " cone(s) pinned one unit off the feature line of their face");
    solve();
  }
  // Close cone pairs (issue 5, 1k targets; cone_offsets.h): their offsets are rounded before every
  // cone coordinate, and the pair may not land on one grid point (separation check).
  std::set<int> offset_ints;
  if (opt.cone_offset_max_distance > 0.0) {
    std::set<std::pair<int, int>> seen;
    for (const auto& pr : cone_edges) seen.insert({std::min(pr.first, pr.second), std::max(pr.first, pr.second)});
    const auto& q = p.map->vertex_index_quarters;
    for (const auto& [da, db] : close_cone_pairs(topo, ch.edge_cut, dv, q, x, opt.cone_offset_max_distance, true))
      for (int k = 0; k < 2; ++k) {
        offset_ints.insert(static_cast<int>(ints.size()));
        ints.push_back({{{var(db, k), 1.0}, {var(da, k), -1.0}}, 0});
      }
    for (const auto& pr : close_cone_pairs(topo, ch.edge_cut, dv, q, x, opt.cone_offset_max_distance))
      if (seen.insert(pr).second) cone_edges.push_back(pr);
    rounding_residue.resize(ints.size(), 0.0);
    res.num_cone_offset_pairs = static_cast<int>(offset_ints.size() / 2);
  }
  // Order of integer-constrained coordinates (strip separation, the validity the integer edge vectors
  // of 3.5 give by construction): two cone / feature corners a few faces apart in one chart whose
  // coordinate k differs in the continuous map must keep the sign of the difference and stay at
  // least one unit apart once both are fixed (else the strip between two parallel feature lines, or
  // between a cone and a line, collapses or flips whatever the free points do).
  struct OrderPair {
    int va, vb;
    double sign;
  };
  std::vector<OrderPair> order_pairs;
  std::vector<int> order_open;
  if (opt.keep_feature_order) {
    // Axis bits per disk vertex: bit k if it lies on a feature/boundary edge with constant coordinate
    // k in its chart (a disk vertex has one chart). Cones alone do not count: two cones may share a
    // coordinate; only their coincidence is excluded (separate_adjacent_cones).
    std::vector<char> axis_bits(ndv, 0);
    for (int e = 0; e < ne; ++e) {
      if (p.feature_axis[e] < 0) continue;
      for (const int h : {topo.edge_h0(e), topo.edge_h1(e)}) {
        if (h < 0) continue;
        const Vector2d d = x.segment<2>(2 * dv[HalfedgeMesh::next(h)]) - x.segment<2>(2 * dv[h]);
        const int k = std::abs(d.x()) <= std::abs(d.y()) ? 0 : 1;
        axis_bits[dv[h]] |= 1 << k;
        axis_bits[dv[HalfedgeMesh::next(h)]] |= 1 << k;
      }
    }
    std::vector<char> feature_bits = axis_bits;  // cones count against feature lines (a cone may not
    for (int h = 0; h < nh; ++h)                 // cross a nearby line), not against other cones
      if (cone_ints[topo.from(h)][0] >= 0) axis_bits[dv[h]] = 3;
    std::vector<char> constrained(topo.num_vertices(), 0);
    for (int h = 0; h < nh; ++h) constrained[topo.from(h)] |= axis_bits[dv[h]] != 0;
    // Pairs of constrained corners within opt.feature_order_rings faces of each other in one chart
    // (BFS across non-cut edges), closer than 2.5 units along the axis: thin strips only.
    std::set<std::pair<int, int>> seen;
    std::vector<int> stamp(topo.num_faces(), -1), front, next;
    for (int f = 0; f < topo.num_faces(); ++f) {
      std::vector<int> mine;
      for (int c = 0; c < 3; ++c)
        if (constrained[topo.from(3 * f + c)]) mine.push_back(3 * f + c);
      if (mine.empty()) continue;
      std::vector<int> reached = {f};
      stamp[f] = f;
      front = {f};
      for (int ring = 0; ring < opt.feature_order_rings; ++ring) {
        next.clear();
        for (const int g : front)
          for (int c = 0; c < 3; ++c) {
            const int tw = topo.twin(3 * g + c);
            if (tw < 0 || ch.edge_cut[topo.edge(tw)]) continue;
            const int gg = HalfedgeMesh::face(tw);
            if (stamp[gg] == f) continue;
            stamp[gg] = f;
            next.push_back(gg);
            reached.push_back(gg);
          }
        front.swap(next);
      }
      for (const int g : reached)
        for (int c2 = 0; c2 < 3; ++c2) {
          const int h2 = 3 * g + c2;
          if (!constrained[topo.from(h2)]) continue;
          for (const int h1 : mine)
            for (int k = 0; k < 2; ++k) {
              const int va = var(dv[h1], k), vb = var(dv[h2], k);
              if (va == vb || !(axis_bits[dv[h1]] & axis_bits[dv[h2]] & (1 << k))) continue;
              if (!((feature_bits[dv[h1]] | feature_bits[dv[h2]]) & (1 << k))) continue;  // cone-cone
              const double d = x[vb] - x[va];
              if (std::abs(d) < 1e-6 || std::abs(d) > 2.5) continue;
              if (!seen.insert({std::min(va, vb), std::max(va, vb)}).second) continue;
              order_open.push_back(static_cast<int>(order_pairs.size()));
              order_pairs.push_back({va, vb, d > 0 ? 1.0 : -1.0});
            }
        }
    }
  }
  std::string reject_why;  // why the last tried value was rejected (the far-rounding log, issue 5)
  // True if a pair is fixed out of order; prune: drop the pairs fixed in order.
  auto order_violated = [&](bool prune) {
    size_t o = 0;
    bool bad = false;
    for (size_t i = 0; i < order_open.size(); ++i) {
      const OrderPair& op = order_pairs[order_open[i]];
      double ca = 0.0, cb = 0.0;
      const bool fixed = red.expression(op.va, &ca).empty() && red.expression(op.vb, &cb).empty();
      if (fixed && (cb - ca) * op.sign < 0.5) {
        if (!bad && !prune) {
          std::ostringstream os;
          os << "order of disk vertices " << op.va / 2 << " / " << op.vb / 2 << " (axis " << op.va % 2 << ": " << ca
             << " / " << cb << ")";
          reject_why = os.str();
        }
        bad = true;
      }
      if (!(fixed && prune)) order_open[o++] = order_open[i];
      if (bad && !prune) return true;
    }
    if (prune) order_open.resize(o);
    return bad;
  };
  // Every eliminated integer row in commit order (the local repair replays them with new values).
  std::vector<std::pair<int, double>> rows_committed;
  std::vector<int> remaining(ints.size());
  for (size_t i = 0; i < ints.size(); ++i) remaining[i] = static_cast<int>(i);
  while (true) {
    if (out_of_time(p)) {
      res.outcome = std::clock() > p.deadline ? kTimeBudget : kScaleTimeBudget;
      return res;
    }
    std::vector<int> open;
    for (const int i : remaining) {
      double c = 0.0;
      if (reduced(ints[i], &c).empty()) {
        if (std::abs(c - std::round(c)) > opt.integer_tolerance) {
          res.parity_first.insert(i);
          std::ostringstream os;
          const char* kinds[4] = {"cone coordinate", "cut-node coordinate", "feature iso-value", "cut translation"};
          os << "integer conflict: a " << kinds[ints[i].priority_class]
             << " is forced to " << c << " by the integers already fixed";
          res.outcome = os.str();
          return res;
        }
        continue;
      }
      open.push_back(i);
    }
    if (open.empty()) break;
    auto rank = [&](int i) { return first.count(i) ? -2 : offset_ints.count(i) ? -1 : ints[i].priority_class; };
    int cls = 4;
    for (const int i : open) cls = std::min(cls, rank(i));
    std::vector<std::pair<double, int>> cand;
    for (const int i : open)
      if (rank(i) == cls) {
        const double v = value(ints[i]);
        cand.push_back({std::abs(v - std::round(v)), i});
      }
    std::sort(cand.begin(), cand.end());
    double cum = 0.0;
    const size_t min_batch = static_cast<size_t>(std::ceil(opt.min_batch_fraction * cand.size()));
    // Parity repair (6.3): snapshot once per batch, undo + replay only when a value conflicts.
    const bool repair = cls <= opt.parity_repair_max_class || (cls == 3 && opt.parity_repair_translations &&
                                                                opt.parity_repair_max_class >= 0);
    std::unique_ptr<VariableReducer> snapshot;
    std::vector<std::pair<int, double>> committed;
    std::vector<int> watch;
    if (repair) {
      snapshot = std::make_unique<VariableReducer>(red);
      for (const int j : open)
        if (ints[j].priority_class <= (opt.parity_watch_translations ? 3 : std::max(2, cls))) watch.push_back(j);
    }
    std::vector<char> now_determined;
    std::set<int> forced_ids;  // integers the tried values forced off the integers (parity retry)
    bool order_active = true;  // off for a value none of whose neighbours keeps the order (then it
                               // is rounded as without the rule; the attempt may still fail later)
    auto forced_off_integer = [&]() {
      if (order_active && order_violated(false)) return true;
      if (cls <= 0 && opt.separate_adjacent_cones)
        for (const auto& [da, db] : cone_edges) {  // two adjacent cones fixed onto one grid point
          bool same = true;
          for (int k = 0; k < 2 && same; ++k) {
            if (opt.cone_separation_tied) {
              // the difference is determined and zero, also when a coordinate is still open (stanford-bunny
              // 4k: two adjacent cones on one boundary loop share their iso-value, so after rounding x
              // equal every value of y puts them onto one grid point, and y was left open in every batch)
              double d = 0.0;
              same = red.reduce({{var(da, k), 1.0}, {var(db, k), -1.0}}, 0.0, &d).empty() &&
                     std::abs(d) <= opt.integer_tolerance;
            } else {
              double ca = 0.0, cb = 0.0;
              same = red.expression(var(da, k), &ca).empty() && red.expression(var(db, k), &cb).empty() && ca == cb;
            }
          }
          if (same) {
            reject_why = "cone separation (disk vertices " + std::to_string(da) + " / " + std::to_string(db) + ")";
            return true;
          }
        }
      now_determined.assign(watch.size(), 0);
      for (size_t w = 0; w < watch.size(); ++w) {
        double c = 0.0;
        if (!reduced(ints[watch[w]], &c).empty()) continue;
        if (std::abs(c - std::round(c)) > opt.integer_tolerance) {
          const char* kinds[4] = {"cone coordinate", "cut-node coordinate", "feature iso-value", "cut translation"};
          std::ostringstream os;
          os << "parity: " << kinds[ints[watch[w]].priority_class] << " " << watch[w] << " forced to " << c;
          reject_why = os.str();
          forced_ids.insert(watch[w]);
          return true;
        }
        now_determined[w] = 1;
      }
      return false;
    };
    auto prune_watch = [&]() {  // determined (integer) values stay determined for the rest of the batch
      size_t o = 0;
      for (size_t w = 0; w < watch.size(); ++w)
        if (!now_determined[w]) watch[o++] = watch[w];
      watch.resize(o);
    };
    auto restore = [&]() {
      red = *snapshot;
      for (const auto& [ci, ct] : committed) red.add_equality(ints[ci].terms, ct, -1);
    };
    for (size_t k = 0; k < cand.size(); ++k) {
      if (k >= std::max<size_t>(1, min_batch) && cum + cand[k].first > opt.multiple_rounding_threshold) break;
      cum += cand[k].first;
      const IntegerFunctional& f = ints[cand[k].second];
      const double v = value(f);
      double target = std::round(v);
      rounding_residue[cand[k].second] = std::abs(v - target);
      if (second_choice.count(cand[k].second)) target = v >= target ? target + 1 : target - 1;
      if (f.priority_class <= opt.parity_guard_max_class) {
        const double other = v >= target ? target + 1 : target - 1;
        const double tries[4] = {target, other, 2 * target - other, 2 * other - target};
        for (const double t : tries)
          if (!creates_conflict(f, t, open)) {
            target = t;
            break;
          }
        if (target != std::round(v)) ++res.parity_fixes;
      }
      if (repair) {
        double fv = 0.0;
        if (reduced(f, &fv).empty()) continue;  // determined by this batch's earlier values (checked)
        const double other = v >= target ? target + 1 : target - 1;
        const double tries[4] = {target, other, 2 * target - other, 2 * other - target};
        bool ok = false;
        std::string rejected;  // the tried values and why each was rejected (logged for far roundings)
        for (int pass = 0; pass < 2 && !ok; ++pass) {
          order_active = pass == 0 && !order_open.empty();
          if (pass == 1 && !(opt.keep_feature_order && !order_open.empty())) break;
          for (const double t : tries) {
            const core::RowResult rr = red.add_equality(f.terms, t, -1);
            reject_why = "inconsistent row";
            if (rr.status != core::RowStatus::inconsistent && !forced_off_integer()) {
              committed.push_back({cand[k].second, t});
              if ((std::abs(t - v) > 0.5 + 1e-9 || pass == 1) && res.far_roundings++ < 24) {
                std::ostringstream os;
                os << "quantize: scale " << scale << ": integer " << cand[k].second << " (class " << f.priority_class
                   << ") rounded " << std::abs(t - v) << " away (" << v << " -> " << t << ", pass " << pass
                   << "; rejected: " << rejected << ")";
                core::log_info(os.str());
              }
              prune_watch();
              order_violated(true);
              if (t != std::round(v)) ++res.parity_fixes;
              ok = true;
              break;
            }
            rejected += (rejected.empty() ? "" : "; ") + std::to_string(static_cast<long long>(t)) + " (pass " +
                        std::to_string(pass) + "): " + reject_why;
            restore();
          }
        }
        order_active = true;
        if (!ok && !forced_ids.empty()) {
          res.parity_first.insert(cand[k].second);
          res.parity_first.insert(forced_ids.begin(), forced_ids.end());
        }
        forced_ids.clear();
        if (!ok) {
          std::ostringstream os;
          os << "quantize: scale " << scale << ": integer " << cand[k].second << " (class " << f.priority_class
             << ", value " << v << ") left open; rejected: " << rejected;
          core::log_info(os.str());
        }  // left open when no neighbour fits: a later batch (or the conflict report) handles it
        continue;
      }
      const core::RowResult rr = red.add_equality(f.terms, target, -1);
      if (rr.status == core::RowStatus::inconsistent) {
        res.outcome = "integer conflict while rounding a batch";
        return res;
      }
      if (rr.status == core::RowStatus::eliminated) rows_committed.push_back({cand[k].second, target});
    }
    rows_committed.insert(rows_committed.end(), committed.begin(), committed.end());
    if (repair && committed.empty()) {
      res.outcome = "integer conflict: no neighbouring integer of the open values avoids a parity conflict";
      return res;
    }
    remaining = open;
    solve();
  }

  // Repair with the integers fixed: the untangler (7 level 2), then MIQ stiffening (3.1: re-solve
  // with non-positive faces and their neighbours stiffer) followed by the untangler again.
  // Faces to repair: negative, coincident corners, and collinear ones unless they are accepted.
  auto non_positive = [&]() {
    std::vector<int> bad;
    for (int f = 0; f < topo.num_faces(); ++f) {
      const Vector2d p0 = x.segment<2>(2 * dv[3 * f]), p1 = x.segment<2>(2 * dv[3 * f + 1]),
                     p2 = x.segment<2>(2 * dv[3 * f + 2]);
      const int sg = core::orient2d_sign(p0, p1, p2);
      if (sg > 0) continue;
      if (sg == 0 && opt.accept_collinear_faces && p0 != p1 && p1 != p2 && p2 != p0 &&
          p.map->vertex_index_quarters[topo.from(3 * f)] == 0 && p.map->vertex_index_quarters[topo.from(3 * f + 1)] == 0 &&
          p.map->vertex_index_quarters[topo.from(3 * f + 2)] == 0)
        continue;  // accepted collinear face (no cone corner; igm_validity.cpp)
      bad.push_back(f);
    }
    return bad;
  };
  std::vector<int> bad = non_positive();
  // Local repair (issue 5): move the integer rows around the non-positive faces jointly by +-1 / +-2
  // at this scale (local_repair.h) before the untangler / stiffening / a scale step.
  if (!bad.empty() && opt.local_repair) {
    res.non_positive_before_local_repair = static_cast<int>(bad.size());
    LocalRepairProblem lp;
    lp.num_variables = n;
    lp.add_map_constraints = [&p, &pins](VariableReducer& r) {
      add_map_constraints(p, r);
      for (const auto& [terms, val] : pins) r.add_equality(terms, val, -1);
    };
    for (const auto& [id, val] : rows_committed) {
      lp.rows.push_back(ints[id].terms);
      lp.values.push_back(val);
    }
    for (const auto& f : ints) lp.integers.push_back(f.terms);
    lp.a = &a;
    lp.b = &b;
    const int nf = topo.num_faces();
    lp.face_disk_vertex.resize(nf);
    lp.face_mesh_vertex.resize(nf);
    lp.face_collinear_ok.resize(nf);
    for (int f = 0; f < nf; ++f) {
      bool no_cone = true;
      for (int c = 0; c < 3; ++c) {
        lp.face_disk_vertex[f][c] = dv[3 * f + c];
        lp.face_mesh_vertex[f][c] = topo.from(3 * f + c);
        no_cone &= p.map->vertex_index_quarters[topo.from(3 * f + c)] == 0;
      }
      lp.face_collinear_ok[f] = opt.accept_collinear_faces && no_cone;
    }
    LocalRepairOptions lo;
    lo.rings = opt.local_repair_rings;
    lo.max_rounds = opt.local_repair_max_moves;
    lo.max_candidates = opt.local_repair_max_candidates;
    lo.integer_tolerance = opt.integer_tolerance;
    const LocalRepairResult lr = local_repair(lp, lo);
    std::string log = lr.summary();
    if (lr.changed) {
      VariableReducer base(n);
      add_map_constraints(p, base);
      for (const auto& [terms, val] : pins) base.add_equality(terms, val, -1);
      const VariableReducer before = red;
      const Eigen::VectorXd x_before = x, y_before = y, x0_before = x0;
      const core::SparseMatrix t_before = t;
      red = base;
      bool consistent = true;
      for (size_t r = 0; r < rows_committed.size() && consistent; ++r)
        consistent = red.add_equality(ints[rows_committed[r].first].terms, lr.values[r], -1).status !=
                     core::RowStatus::inconsistent;
      bool integral = consistent;
      if (consistent) {
        solve();
        for (size_t i = 0; i < ints.size() && integral; ++i) {
          double c = 0.0;
          integral = reduced(ints[i], &c).empty() && std::abs(c - std::round(c)) <= opt.integer_tolerance;
        }
      }
      const std::vector<int> bad2 = integral ? non_positive() : std::vector<int>{};
      if (integral && bad2.size() < bad.size()) {
        bad = bad2;
        res.local_repair_moves = lr.moves;
        for (size_t r = 0; r < rows_committed.size(); ++r) rows_committed[r].second = lr.values[r];
        log += "; kept (" + std::to_string(bad.size()) + " non-positive after the re-solve)";
      } else {
        red = before;
        x = x_before, y = y_before, x0 = x0_before, t = t_before;
        log += integral ? "; not kept (no fewer non-positive faces after the re-solve)" : "; not kept (not integral)";
      }
    }
    res.untangle_log += (res.untangle_log.empty() ? "" : " | ") + log;
  }
  res.non_positive_before_stiffening = static_cast<int>(bad.size());
  std::unique_ptr<UntangleMesh> um;
  // Vertices whose uv angle sum differs from the cone index ((4 - q) pi/2 interior, (2 - q) pi/2 on
  // the boundary): the untangler only guarantees positive triangles and can move 2 pi between a cone
  // and a neighbour (seen on mambo S1); such a result is discarded.
  // uv angle sums of the current iterate x per vertex (angle_sums.h), and their deviation from the
  // cone index's (4 - q) pi/2 interior, (2 - q) pi/2 on the boundary.
  auto uv_angle_sums = [&]() {
    std::vector<Vector2d> corner_uv(3 * topo.num_faces());
    for (int k = 0; k < 3 * topo.num_faces(); ++k) corner_uv[k] = x.segment<2>(2 * dv[k]);
    return vertex_angle_sums(topo, corner_uv);
  };
  auto angle_sum_deviation = [&](const std::vector<double>& sum, int v) {
    return sum[v] - expected_angle_sum(topo, p.map->vertex_index_quarters, v);
  };
  auto bad_angle_sums = [&]() {
    const std::vector<double> sum = uv_angle_sums();
    int nbad = 0;
    for (int v = 0; v < topo.num_vertices(); ++v)
      nbad += !topo.is_isolated_vertex(v) && std::abs(angle_sum_deviation(sum, v)) > 0.25 * M_PI;
    return nbad;
  };
  auto run_untangler = [&]() {
    if (!um) um = std::make_unique<UntangleMesh>(untangle_mesh_at(p, scale, false, opt.untangle_angle_guard));
    const Eigen::VectorXd y_before = y;
    const int angles_before = opt.untangle_angle_check ? bad_angle_sums() : 0;
    // Fail fast (issue 5): with the integers fixed only the small rings pay off; in the census runs of
    // sessions 3-4 every successful repair finished in ring 2, never in ring 8 or the global pass.
    UntangleOptions uo;
    uo.rings.clear();
    for (const int k : {2, 4, 8})
      if (k <= opt.repair_untangle_max_ring) uo.rings.push_back(k);
    uo.global_pass = opt.repair_untangle_global;
    const UntangleReport ur = untangle(*um, t, x0, y, uo);
    x = t * y + x0;
    if (opt.untangle_angle_check && bad_angle_sums() > angles_before) {
      y = y_before;
      x = t * y + x0;
      res.untangle_log += (res.untangle_log.empty() ? "" : " | ") + std::string("untangled map discarded (uv angle sums)");
    }
    bad = non_positive();
    res.stuck_faces = ur.stuck_faces;
    res.untangle_log += (res.untangle_log.empty() ? "" : " | ") + ur.summary();
  };
  if (!bad.empty() && opt.untangle) {
    run_untangler();
    res.non_positive_after_untangle = static_cast<int>(bad.size());
  }
  for (int it = 0; it < opt.stiffening_iterations && !bad.empty() && res.stuck_faces < static_cast<int>(bad.size());
       ++it) {
    for (const int f : bad) {
      face_factor[f] *= opt.stiffening_factor;
      for (int c = 0; c < 3; ++c) {
        const int tw = topo.twin(3 * f + c);
        if (tw >= 0) face_factor[HalfedgeMesh::face(tw)] *= std::sqrt(opt.stiffening_factor);
      }
    }
    assemble_energy(p, scale, face_factor, a, b);
    solve();
    ++res.stiffening_iterations;
    bad = non_positive();
  }
  if (!bad.empty() && opt.untangle && res.stiffening_iterations > 0) run_untangler();

  std::vector<Vector2d> uv(nh);
  for (int h = 0; h < nh; ++h) uv[h] = x.segment<2>(2 * dv[h]);
  try {
    res.igm = assemble_integer_grid_map(p.map->mesh, topo, uv, ch.edge_rotation, p.map->edge_feature,
                                        p.map->vertex_index_quarters, opt.integer_tolerance);
  } catch (const core::Error& err) {
    res.outcome = std::string("rounded solution is not integral: ") + err.what();
    return res;
  }
  res.validity = check_integer_grid_map(res.igm, 1e-6, opt.accept_collinear_faces);
  if (!res.validity.valid && opt.merge_coincident_cones && res.validity.num_negative_faces == 0 &&
      res.validity.num_non_positive_faces > 0) {
    IntegerGridMap merged = res.igm;
    const ConeMergeReport mr = merge_coincident_cones(merged);
    if (mr.num_merged == 0 && mr.num_skipped > 0)
      res.untangle_log += (res.untangle_log.empty() ? "" : " | ") + std::to_string(mr.num_skipped) +
                          " coincident cone pair(s) not mergeable";
    if (mr.num_merged > 0) {
      const IgmValidity mv = check_integer_grid_map(merged, 1e-6, opt.accept_collinear_faces);
      res.untangle_log += (res.untangle_log.empty() ? "" : " | ") + std::to_string(mr.num_merged) +
                          " coincident cone pair(s) merged" + (mv.valid ? "" : " (still invalid, not kept)");
      if (mv.valid) {
        res.igm = std::move(merged);
        res.validity = mv;
        res.num_merged_cones = mr.num_merged;
      }
    }
  }
  // Collapsed cone pairs: an edge between two cones rounded onto the same grid point makes its two
  // triangles degenerate whatever the other points do (IGM singularity separation, 3.2). Report the
  // coordinate of one cone whose rounding was the least certain, for a retry with its other neighbour.
  if (!res.validity.valid)
    for (int h = 0; h < nh; ++h) {
      const int a = topo.from(h), b = topo.to(h);
      if (a > b && topo.twin(h) >= 0) continue;
      if (cone_ints[a][0] < 0 || cone_ints[b][0] < 0) continue;
      if (x.segment<2>(2 * dv[h]) != x.segment<2>(2 * dv[HalfedgeMesh::next(h)])) continue;
      const int w = std::max(a, b);
      core::log_info("quantize: cones " + std::to_string(a) + " (" + std::to_string(p.map->vertex_index_quarters[a]) +
                     "/4) and " + std::to_string(b) + " (" + std::to_string(p.map->vertex_index_quarters[b]) +
                     "/4) rounded onto one grid point");
      const int k = rounding_residue[cone_ints[w][0]] >= rounding_residue[cone_ints[w][1]] ? 0 : 1;
      res.collapsed_cone_ints.push_back(cone_ints[w][k]);
    }
  // Locked cone faces: a non-positive face with a cone corner whose corners the integers all fix
  // (a cone rounded onto a nearby feature line, S26 / M6 4k). Its cone joins the separation retry:
  // the coordinate with the larger rounding residue first, the other one once that was tried.
  if (!res.validity.valid && opt.retry_locked_cone_faces) {
    std::set<int> pushed(res.collapsed_cone_ints.begin(), res.collapsed_cone_ints.end());
    for (const int f : non_positive()) {
      // locked: every coordinate fixed, or one coordinate fixed to one value at all three corners
      // (the cone on the feature line's iso-line; the free coordinate cannot open the face)
      std::array<int, 2> fixed_axis = {0, 0};
      std::array<std::set<double>, 2> values;
      int cone = -1;
      for (int c = 0; c < 3; ++c) {
        const int h = 3 * f + c;
        for (int k = 0; k < 2; ++k) {
          double cst = 0.0;
          if (red.expression(var(dv[h], k), &cst).empty()) ++fixed_axis[k], values[k].insert(cst);
        }
        if (cone_ints[topo.from(h)][0] >= 0) cone = topo.from(h);
      }
      const bool locked = (fixed_axis[0] == 3 && fixed_axis[1] == 3) || (fixed_axis[0] == 3 && values[0].size() == 1) ||
                          (fixed_axis[1] == 3 && values[1].size() == 1);
      if (!locked || cone < 0) continue;
      const int k0 = rounding_residue[cone_ints[cone][0]] >= rounding_residue[cone_ints[cone][1]] ? 0 : 1;
      int pick = -1;
      for (const int k : {k0, 1 - k0})
        if (!second_choice.count(cone_ints[cone][k])) {
          pick = cone_ints[cone][k];
          break;
        }
      if (pick < 0 || !pushed.insert(pick).second) continue;
      core::log_info("quantize: face " + std::to_string(f) + " at cone " + std::to_string(cone) + " (" +
                     std::to_string(p.map->vertex_index_quarters[cone]) + "/4) is locked by the integers");
      res.collapsed_cone_ints.push_back(pick);
    }
  }
  // Cones next to the faces left non-positive (issue 5, M6 / S9 4k: after the locked-face retry moved a
  // cone off a feature line, two faces flip at other cones rounded 0.4-0.5 units): when only a few
  // faces are left, the uncertain coordinates (residue >= retry_near_cone_min_residue) of the cones on
  // the faces and their edge neighbours join the retry, the most uncertain first.
  if (!res.validity.valid && opt.retry_near_cone_max_faces > 0) {
    std::vector<int> still = non_positive();
    {  // faces at vertices whose uv angle sum is off the cone index (camelhead 4k: 0 flips, a 2 pi
       // winding moved from a -1/4 cone to its neighbour)
      const std::vector<double> sum = uv_angle_sums();
      for (int v = 0; v < topo.num_vertices(); ++v) {
        if (topo.is_isolated_vertex(v)) continue;
        if (std::abs(angle_sum_deviation(sum, v)) > 0.25 * M_PI)
          for (const int c : topo.vertex_corners(v)) still.push_back(HalfedgeMesh::face(c));
      }
    }
    if (!still.empty() && static_cast<int>(still.size()) <= 4 * opt.retry_near_cone_max_faces) {
      std::set<int> pushed(res.collapsed_cone_ints.begin(), res.collapsed_cone_ints.end());
      std::vector<std::pair<double, int>> near;
      std::set<int> faces(still.begin(), still.end());
      std::vector<int> front(faces.begin(), faces.end()), nx;
      for (int ring = 0; ring < opt.retry_near_cone_rings; ++ring) {  // edge-neighbour rings
        nx.clear();
        for (const int f : front)
          for (int c = 0; c < 3; ++c) {
            const int tw = topo.twin(3 * f + c);
            if (tw >= 0 && faces.insert(HalfedgeMesh::face(tw)).second) nx.push_back(HalfedgeMesh::face(tw));
          }
        front.swap(nx);
      }
      std::set<int> cones;
      for (const int g : faces)
        for (int c = 0; c < 3; ++c)
          if (cone_ints[topo.from(3 * g + c)][0] >= 0) cones.insert(topo.from(3 * g + c));
      for (const int v : cones)
        for (int k = 0; k < 2; ++k) {
          const int id = cone_ints[v][k];
          if (second_choice.count(id) || pushed.count(id) || rounding_residue[id] < opt.retry_near_cone_min_residue)
            continue;
          near.push_back({-rounding_residue[id], id});
        }
      std::sort(near.begin(), near.end());
      for (size_t i = 0; i < near.size() && i < 4; ++i) {
        pushed.insert(near[i].second);
        res.collapsed_cone_ints.push_back(near[i].second);
      }
      if (!near.empty())
        core::log_info("quantize: " + std::to_string(still.size()) + " face(s) left non-positive next to " +
                       std::to_string(std::min<size_t>(4, near.size())) + " uncertain cone coordinate(s)");
    }
  }
  // Why the attempt failed, for the report (issue 5): the cones near the faces left non-positive,
  // with how far the rounding moved them from the scaled continuous map.
  std::string cause;
  if (!res.validity.valid) {
    const std::vector<int> still = non_positive();
    res.non_positive_clusters = count_face_clusters(topo, still);
    if (!close_pair_cone.empty()) {  // faces left within 2 edge-neighbour rings of a close-pair cone
      std::set<int> near(still.begin(), still.end());
      std::vector<int> front(still.begin(), still.end()), nx;
      for (int ring = 0; ring < 2; ++ring, front.swap(nx)) {
        nx.clear();
        for (const int f : front)
          for (int c = 0; c < 3; ++c) {
            const int tw = topo.twin(3 * f + c);
            if (tw >= 0 && near.insert(HalfedgeMesh::face(tw)).second) nx.push_back(HalfedgeMesh::face(tw));
          }
      }
      res.near_close_cone_pair = false;
      for (const int g : near)
        for (int c = 0; c < 3; ++c) res.near_close_cone_pair = res.near_close_cone_pair || close_pair_cone[topo.from(3 * g + c)];
    }
    std::set<int> listed;
    int faces_without_cone = 0;
    for (size_t i = 0; i < still.size() && listed.size() < 6; ++i) {
      std::vector<int> front = {still[i]}, seenf = {still[i]};
      int found = -1, found_corner = -1;
      for (int ring = 0; ring <= 3 && found < 0; ++ring) {
        for (const int g : front)
          for (int c = 0; c < 3 && found < 0; ++c)
            if (cone_ints[topo.from(3 * g + c)][0] >= 0) found = topo.from(3 * g + c), found_corner = 3 * g + c;
        std::vector<int> nx;
        for (const int g : front)
          for (int c = 0; c < 3; ++c) {
            const int tw = topo.twin(3 * g + c);
            if (tw < 0 || std::find(seenf.begin(), seenf.end(), HalfedgeMesh::face(tw)) != seenf.end()) continue;
            seenf.push_back(HalfedgeMesh::face(tw));
            nx.push_back(HalfedgeMesh::face(tw));
          }
        front.swap(nx);
      }
      if (found < 0) {
        ++faces_without_cone;
        continue;
      }
      if (!listed.insert(found).second) continue;
      const double moved = (x.segment<2>(2 * dv[found_corner]) - scale * p.target_uv[found_corner]).norm();
      std::ostringstream os;
      os << (cause.empty() ? "" : ", ") << "v" << found << " (" << p.map->vertex_index_quarters[found] << "/4, moved "
         << std::round(100 * moved) / 100 << ")";
      cause += os.str();
    }
    if (!cause.empty()) cause = "; non-positive faces within 3 rings of cones " + cause;
    if (res.validity.num_bad_angle_sums > 0) {  // which vertices wind wrongly (camelhead 4k, spot 1k)
      const std::vector<double> sum = uv_angle_sums();
      std::ostringstream os;
      int listed_bad = 0;
      for (int v = 0; v < topo.num_vertices() && listed_bad < 6; ++v) {
        if (topo.is_isolated_vertex(v)) continue;
        const double deviation = angle_sum_deviation(sum, v);
        if (!(std::abs(deviation) > 0.25 * M_PI)) continue;
        const int hc = *topo.vertex_corners_begin(v);
        os << (listed_bad++ ? ", " : "; wrong uv angle sums at ") << "v" << v << " (q" << p.map->vertex_index_quarters[v]
           << ", " << std::round(deviation / (M_PI / 2)) << " quarter turns, at [" << x[var(dv[hc], 0)] << ", "
           << x[var(dv[hc], 1)] << "], was [" << scale * p.target_uv[hc].x() << ", " << scale * p.target_uv[hc].y() << "])";
      }
      cause += os.str();
    }
    if (faces_without_cone > 0) cause += "; " + std::to_string(faces_without_cone) + " non-positive faces away from cones";
    // The first few faces left, corner by corner: mesh vertex, cone index, feature edges at the
    // vertex, uv, and which coordinates the integers fix (F) or leave free (.) (issue 5 diagnosis).
    std::vector<int> vfeat(topo.num_vertices(), 0);
    for (int e = 0; e < ne; ++e)
      if (p.feature_axis[e] >= 0) ++vfeat[topo.from(topo.edge_h0(e))], ++vfeat[topo.to(topo.edge_h0(e))];
    for (size_t i = 0; i < still.size() && i < 4; ++i) {
      std::ostringstream os;
      os << "; face " << still[i] << ":";
      for (int c = 0; c < 3; ++c) {
        const int h = 3 * still[i] + c, v = topo.from(h);
        double c0 = 0.0, c1 = 0.0;
        const bool f0 = red.expression(var(dv[h], 0), &c0).empty(), f1 = red.expression(var(dv[h], 1), &c1).empty();
        os << " v" << v << (p.map->vertex_index_quarters[v] ? "(q" + std::to_string(p.map->vertex_index_quarters[v]) + ")" : "")
           << (vfeat[v] ? "(feat" + std::to_string(vfeat[v]) + ")" : "") << " [" << x[var(dv[h], 0)] << (f0 ? "F" : ".")
           << ", " << x[var(dv[h], 1)] << (f1 ? "F" : ".") << "; was " << scale * p.target_uv[h].x() << ", "
           << scale * p.target_uv[h].y() << "]";
      }
      cause += os.str();
    }
  }
  res.valid = res.validity.valid;
  if (res.valid) {
    res.outcome = "valid";
  } else {
    std::ostringstream os;
    os << res.validity.summary() << " invalid after rounding: " << res.validity.num_non_positive_faces << " non-positive faces ("
       << res.validity.num_negative_faces << " flipped)";
    if (res.validity.num_inexact_transitions + res.validity.num_non_integer_cones +
            res.validity.num_non_integer_features + res.validity.num_unaligned_features >
        0)
      os << "; " << res.validity.summary();
    res.outcome = os.str() + cause;
  }
  return res;
}


double uv_scale_for_target(const SeamlessMap& map, const QuantizeOptions& opt, double* target_quads) {
  double uv_area = 0.0, area3 = 0.0;
  const int nf = map.mesh.num_faces();
  if (static_cast<int>(map.corner_uv.size()) != 3 * nf)
    throw core::Error(core::ErrorCode::bad_input_data, "seamless map corner_uv must have 3 #F entries");
  for (int f = 0; f < nf; ++f) {
    const Vector2d d1 = map.corner_uv[3 * f + 1] - map.corner_uv[3 * f], d2 = map.corner_uv[3 * f + 2] - map.corner_uv[3 * f];
    uv_area += 0.5 * std::abs(d1.x() * d2.y() - d1.y() * d2.x());
    const core::Vec3 p0 = map.mesh.vertices.row(map.mesh.triangles(f, 0));
    const core::Vec3 p1 = map.mesh.vertices.row(map.mesh.triangles(f, 1));
    const core::Vec3 p2 = map.mesh.vertices.row(map.mesh.triangles(f, 2));
    area3 += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  if (!(uv_area > 0.0)) throw core::Error(core::ErrorCode::bad_input_data, "seamless map has zero uv area");
  double quads = 0.0;
  if (opt.uv_scale > 0.0) {
    if (target_quads) *target_quads = opt.uv_scale * opt.uv_scale * uv_area;
    return opt.uv_scale;
  }
  if (opt.target_faces > 0.0) {
    quads = opt.target_faces;
  } else if (opt.target_edge_length > 0.0) {
    quads = area3 / (opt.target_edge_length * opt.target_edge_length);  // quad area = edge length^2
  } else {
    throw core::Error(core::ErrorCode::bad_config,
                      "quantize: set one of uv_scale, target_faces or target_edge_length (all are 0)");
  }
  if (target_quads) *target_quads = quads;
  return std::sqrt(quads / uv_area);
}

UntangleReport untangle_seamless_map(SeamlessMap& map, bool angle_guard) {
  Problem prob = make_problem(map);
  const UntangleReport rep = untangle_input(prob, angle_guard);
  map.corner_uv = prob.target_uv;
  map.edge_rotation = prob.charts.edge_rotation;
  return rep;
}

// The input checks and the pre-rounding untangler of quantize_seamless_map (rounding_attempt.h).
Problem detail::prepare_quantize(const SeamlessMap& map, const QuantizeOptions& opt, std::clock_t c0, QuantizeReport& rep,
                                 int* max_steps_out) {
  Problem prob = make_problem(map);
  if (opt.max_seconds > 0.0)
    prob.deadline = c0 + static_cast<std::clock_t>(std::min(opt.max_seconds * CLOCKS_PER_SEC, 1e15));
  rep.num_cones = prob.num_cones;
  rep.num_cut_edges = prob.charts.num_cut_edges;
  rep.input_seam_residual = prob.charts.max_seam_residual;
  for (int f = 0; f < map.mesh.num_faces(); ++f)
    rep.flips_before += core::orient2d_sign(map.corner_uv[3 * f], map.corner_uv[3 * f + 1], map.corner_uv[3 * f + 2]) <= 0;
  {
    std::ostringstream os;
    os << "quantize: target " << rep.target_quads << " quads, uv scale " << rep.initial_scale << ", "
       << rep.num_cones << " cones, " << rep.num_cut_edges << " cut edges, " << rep.flips_before
       << " non-positive input triangles, seam residual " << rep.input_seam_residual;
    core::log_info(os.str());
  }
  {
    const AngleSumCensus ac = angle_sum_census(prob.topo, map.corner_uv, map.vertex_index_quarters);
    rep.bad_angle_sums_before = static_cast<int>(ac.bad_vertices.size());
    rep.bad_angle_sums_away_from_folds = ac.bad_away_from_folds;
    rep.bad_angle_sums_after_untangle = rep.bad_angle_sums_before;
    std::ostringstream os;
    os << "quantize: input uv angle sums: " << ac.bad_vertices.size() << " vertices off the cone index ("
       << ac.bad_away_from_folds << " away from folds)";
    for (size_t i = 0; i < ac.bad_vertices.size() && i < 12; ++i)
      os << (i ? ", " : ": ") << "v" << ac.bad_vertices[i] << " q=" << map.vertex_index_quarters[ac.bad_vertices[i]]
         << " " << (ac.deviation_turns[i] > 0 ? "+" : "") << ac.deviation_turns[i] << " turn";
    core::log_info(os.str());
  }
  {
    const FeatureSectorReport fs = analyze_feature_sectors(map);
    rep.infeasible_feature_vertices = static_cast<int>(fs.infeasible.size());
    std::ostringstream os;
    os << "quantize: feature sectors: " << fs.num_feature_vertices << " feature vertices, " << fs.num_collapsed_sectors
       << " collapsed sectors in the input, " << fs.infeasible.size() << " vertices where no fold-free aligned map exists";
    for (const auto& m : fs.messages) os << "; " << m;
    core::log_info(os.str());
  }
  rep.flips_after_untangle = rep.flips_before;
  if (opt.untangle) {
    // the glued disk-chart map can differ from the per-face input only by round-off; count there
    int flips_glued = 0;
    for (int f = 0; f < map.mesh.num_faces(); ++f)
      flips_glued += core::orient2d_sign(prob.target_uv[3 * f], prob.target_uv[3 * f + 1], prob.target_uv[3 * f + 2]) <= 0;
    if (flips_glued > 0) {
      const UntangleReport ur = untangle_input(prob, opt.untangle_angle_guard);
      rep.flips_after_untangle = ur.flips_after;
      rep.untangle_summary = ur.summary();
      rep.untangle_seconds = ur.seconds;
      core::log_info("quantize: input map " + ur.summary());
      const AngleSumCensus ac = angle_sum_census(prob.topo, prob.target_uv, map.vertex_index_quarters);
      rep.bad_angle_sums_after_untangle = static_cast<int>(ac.bad_vertices.size());
      std::ostringstream os;
      os << "quantize: uv angle sums after the untangler: " << ac.bad_vertices.size() << " vertices off the cone index";
      for (size_t i = 0; i < ac.bad_vertices.size() && i < 12; ++i)
        os << (i ? ", " : ": ") << "v" << ac.bad_vertices[i] << " q=" << map.vertex_index_quarters[ac.bad_vertices[i]]
           << " " << (ac.deviation_turns[i] > 0 ? "+" : "") << ac.deviation_turns[i] << " turn";
      core::log_info(os.str());
    } else {
      rep.flips_after_untangle = 0;
    }
  }
  int max_steps = opt.max_scale_steps;
  if (rep.flips_after_untangle > 0 && opt.max_scale_steps_with_input_folds >= 0 &&
      opt.max_scale_steps_with_input_folds < max_steps) {
    max_steps = opt.max_scale_steps_with_input_folds;
    core::log_info("quantize: the untangled input still has " + std::to_string(rep.flips_after_untangle) +
                   " folds; at most " + std::to_string(max_steps) + " scale steps");
  }
  *max_steps_out = max_steps;
  return prob;
}

}  // namespace rsp::quantize
