#include "stages/integrate/integrate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Dense>

#include "core/error.h"
#include "core/exact_predicates.h"
#include "core/log.h"
#include "core/sparse_solver.h"
#include "core/variable_reducer.h"
#include "stages/integrate/constrained_solve.h"

namespace rsp::stages {
namespace {

using core::Error;
using core::ErrorCode;
using core::HalfedgeMesh;

// Exact integer entries of R(q pi/2).
void quarter_rotation(int q, double r[2][2]) {
  const int m = ((q % 4) + 4) % 4;
  const double c = m == 0 ? 1 : (m == 2 ? -1 : 0);
  const double s = m == 1 ? 1 : (m == 3 ? -1 : 0);
  r[0][0] = c;
  r[0][1] = -s;
  r[1][0] = s;
  r[1][1] = c;
}

void check_size(size_t got, int expected, const char* what) {
  if (static_cast<int>(got) != expected) {
    std::ostringstream os;
    os << "integrate_parameterization: " << what << " has " << got << " entries, expected " << expected;
    throw Error(ErrorCode::bad_input_data, os.str());
  }
}

}  // namespace

std::vector<Eigen::Vector2d> target_edge_vectors(const HalfedgeMesh& topo, const core::Geometry& geom,
                                                 const FrameField& field, const std::vector<double>& u,
                                                 const std::vector<double>& v, const std::vector<double>& theta) {
  const int nh = topo.num_halfedges();
  std::vector<Eigen::Vector2d> mu(nh);
  for (int h = 0; h < nh; ++h) {
    const int f = HalfedgeMesh::face(h), n = HalfedgeMesh::next(h);
    const int i = topo.from(h), j = topo.to(h);
    const double vi = field.corner_sign[h] * v[i], vj = field.corner_sign[n] * v[j];
    const double a = std::exp(0.5 * (u[i] + u[j] + vi + vj));
    const double b = std::exp(0.5 * (u[i] + u[j] - vi - vj));
    const double eta = field.face_angle[f] + theta[f] - geom.halfedge_angle[h];
    // RSP_MATH 6.1: second component -b sin(eta) (the paper prints +).
    mu[h] = geom.halfedge_length[h] * Eigen::Vector2d(a * std::cos(eta), -b * std::sin(eta));
  }
  return mu;
}

Parameterization integrate_parameterization(const HalfedgeMesh& topo, const core::Geometry& geom,
                                            const FrameField& field, const std::vector<char>& edge_constrained,
                                            const CutGraph& cut, const std::vector<double>& u,
                                            const std::vector<double>& v, const std::vector<double>& theta,
                                            const IntegrateOptions& options) {
  const int nf = topo.num_faces(), ne = topo.num_edges(), nv = topo.num_vertices(), nh = topo.num_halfedges();
  check_size(u.size(), nv, "u");
  check_size(v.size(), nv, "v");
  check_size(theta.size(), nf, "theta");
  check_size(field.face_angle.size(), nf, "field.face_angle");
  check_size(field.corner_sign.size(), nh, "field.corner_sign");
  check_size(cut.corner_copy.size(), nh, "cut.corner_copy");
  if (!edge_constrained.empty()) check_size(edge_constrained.size(), ne, "edge_constrained");
  const int nc = cut.num_copies();

  Parameterization out;
  out.corner_copy = cut.corner_copy;
  out.target_edge_vector = target_edge_vectors(topo, geom, field, u, v, theta);
  const auto& mu = out.target_edge_vector;
  out.halfedge_rotation.assign(nh, 0);
  for (int h = 0; h < nh; ++h) out.halfedge_rotation[h] = (4 - cut.halfedge_jump[h]) % 4;

  // Alignment axes of constrained edges (RSP_MATH 6.3): X1^theta parallel to the edge -> along u.
  out.halfedge_axis.assign(nh, -1);
  std::vector<int> aligned_edges;
  if (options.align_constrained && !edge_constrained.empty()) {
    for (int e = 0; e < ne; ++e) {
      if (!edge_constrained[e]) continue;
      const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e), f = HalfedgeMesh::face(h0);
      const double eta = field.face_angle[f] + theta[f] - geom.halfedge_angle[h0];
      const int axis = std::abs(std::cos(eta)) >= std::abs(std::sin(eta)) ? 0 : 1;
      out.halfedge_axis[h0] = static_cast<signed char>(axis);
      if (h1 >= 0) out.halfedge_axis[h1] = static_cast<signed char>(cut.halfedge_jump[h0] % 2 ? 1 - axis : axis);
      aligned_edges.push_back(e);
    }
  }
  // Triangles whose alignment constraints force zero area (two constrained edges on one axis).
  {
    std::vector<int> bad_faces;
    std::ostringstream detail;
    for (int f = 0; f < nf; ++f) {
      int count[2] = {0, 0}, first_edge[2][2] = {{-1, -1}, {-1, -1}};
      for (int c = 0; c < 3; ++c) {
        const int h = 3 * f + c, a = out.halfedge_axis[h];
        if (a < 0) continue;
        if (count[a] < 2) first_edge[a][count[a]] = topo.edge(h);
        ++count[a];
      }
      for (int a = 0; a < 2; ++a)
        if (count[a] >= 2) {
          if (bad_faces.size() < 8)
            detail << " face " << f << " (edges " << first_edge[a][0] << ", " << first_edge[a][1] << " both along "
                   << (a == 0 ? "u" : "v") << ");";
          bad_faces.push_back(f);
          break;
        }
    }
    if (!bad_faces.empty()) {
      std::ostringstream os;
      os << "integrate: alignment constraints force " << bad_faces.size()
         << " triangle(s) to zero area: a triangle has two constrained edges aligned with the same axis "
            "(the features stage should have split it):"
         << detail.str();
      if (options.reject_forced_degenerate) throw Error(ErrorCode::bad_input_data, os.str());
      core::log_warn(os.str());
    }
  }

  // Constraint elimination (QUANTIZE_EXTRACT 4.4, form B). Variable 2c + q = coordinate q of copy c;
  // 2 nc + 2a + q = translation t_a of arc a, with x_right = R_a x_left + t_a at every vertex of arc a
  // (R_a = R(-jump pi/2); equivalent to the edge-vector form A along a connected arc). The t_a are
  // kept free (highest priority) and pivots are copies, so every expression has O(1) terms:
  //   1. first vertex, 2. inner vertices of each arc: pivot one of the vertex's copies (copies of
  //      inner arc vertices, priority 0, belong to that arc only; node copies have priority 1);
  //   3. alignment rows, 4. last vertex of each arc, 5. gauge: eliminated while the fill stays small
  //      (core::FillLimit), retried with a larger limit, otherwise deferred.
  // Why: around a regular branch node of the cut tree the translations close up, and the translation
  // of an inner arc is the sum over its whole subtree; eliminating every closure blindly chained
  // expressions through the tree (T had 680k nonzeros with 995 cones, 10-16 s). Deferred rows
  // D y = e are enforced by solve_constrained_spd (Schur complement or KKT, refined), so they hold to
  // round-off as well. (Pivoting t_a on the first vertex instead gave a denser M: 585k vs 481k.)
  const int na = static_cast<int>(cut.arcs.size());
  const int nvar = 2 * nc + 2 * na;
  core::ReducerOptions ropt;
  ropt.power_of_two_pivots = true;  // cone closures (I - R) z = t pivot on 2 exactly
  core::VariableReducer red(nvar, ropt);
  for (int c = 0; c < nc; ++c)
    if (cut.vertex_is_node[cut.copy_vertex[c]])
      for (int q = 0; q < 2; ++q) red.set_priority(2 * c + q, 1);
  for (int a = 0; a < na; ++a)
    for (int q = 0; q < 2; ++q) red.set_priority(2 * nc + 2 * a + q, 2);
  using Terms = std::vector<core::VariableReducer::Term>;
  struct DeferredRow {
    Terms terms;
    double rhs;
    int tag;
  };
  std::vector<DeferredRow> deferred;
  core::FillLimit limit = options.fill_limit;
  auto add_row = [&](const Terms& terms, double rhs, int tag, bool bounded) {
    const core::RowResult res = bounded ? red.try_add_equality(terms, rhs, tag, limit) : red.add_equality(terms, rhs, tag);
    if (res.status == core::RowStatus::redundant) ++out.num_redundant_rows;
    if (res.status == core::RowStatus::deferred) deferred.push_back({terms, rhs, tag});
  };
  // Copies (left, right) of arc vertex k = 0 .. #halfedges.
  auto arc_vertex_copies = [&](const CutArc& arc, size_t k, int& left, int& right) {
    if (k < arc.halfedges.size()) {
      const int hl = arc.halfedges[k];
      left = cut.corner_copy[hl];
      right = cut.corner_copy[HalfedgeMesh::next(topo.twin(hl))];
    } else {
      const int hl = arc.halfedges.back();
      left = cut.corner_copy[HalfedgeMesh::next(hl)];
      right = cut.corner_copy[topo.twin(hl)];
    }
  };
  // Seam rows x_right - R_a x_left - t_a = 0 at arc vertex k.
  auto add_seam = [&](int a, size_t k, bool bounded) {
    const CutArc& arc = cut.arcs[a];
    double r[2][2];
    quarter_rotation(-arc.jump, r);
    int left, right;
    arc_vertex_copies(arc, k, left, right);
    const int e = topo.edge(arc.halfedges[std::min(k, arc.halfedges.size() - 1)]);
    for (int row = 0; row < 2; ++row) {
      Terms terms = {{2 * right + row, 1.0}, {2 * nc + 2 * a + row, -1.0}};
      for (int q = 0; q < 2; ++q)
        if (r[row][q] != 0) terms.emplace_back(2 * left + q, -r[row][q]);
      add_row(terms, 0.0, e, bounded);
      ++out.num_seam_rows;
    }
  };
  for (int e = 0; e < ne; ++e)
    if (cut.edge_cut[e] && cut.edge_arc[e] < 0)
      throw Error(ErrorCode::internal, "integrate: cut edge " + std::to_string(e) + " belongs to no arc");
  std::vector<int> seam_edges;
  for (const CutArc& arc : cut.arcs)
    for (int h : arc.halfedges) seam_edges.push_back(topo.edge(h));
  for (int a = 0; a < na; ++a) add_seam(a, 0, false);
  for (int a = 0; a < na; ++a)
    for (size_t k = 1; k < cut.arcs[a].halfedges.size(); ++k) add_seam(a, k, false);
  for (int e : aligned_edges) {
    const int h0 = topo.edge_h0(e), q = 1 - out.halfedge_axis[h0];
    const int a = cut.corner_copy[h0], b = cut.corner_copy[HalfedgeMesh::next(h0)];
    add_row({{2 * b + q, 1.0}, {2 * a + q, -1.0}}, 0.0, e, true);
    ++out.num_alignment_rows;
  }
  for (int a = 0; a < na; ++a) add_seam(a, cut.arcs[a].halfedges.size(), true);
  const int gauge = cut.corner_copy[0];
  add_row({{2 * gauge, 1.0}}, 0.0, -1, true);
  add_row({{2 * gauge + 1, 1.0}}, 0.0, -1, true);
  // Second pass with the retry limit (the first pass defers greedily; few rows are left).
  {
    std::vector<DeferredRow> first;
    first.swap(deferred);
    limit = options.retry_fill_limit;
    for (const DeferredRow& row : first) add_row(row.terms, row.rhs, row.tag, true);
  }
  if (red.num_inconsistent() > 0) {
    std::ostringstream os;
    os << "integrate: " << red.num_inconsistent() << " inconsistent constraint rows (edges:";
    for (size_t k = 0; k < std::min<size_t>(10, red.inconsistent_tags().size()); ++k)
      os << ' ' << red.inconsistent_tags()[k];
    os << ")";
    throw Error(ErrorCode::stage_failed, os.str());
  }
  out.num_free_variables = red.num_free();

  // Energy: sum_h w_h |A_h x - g_h|^2. halfedge_cotan: g = mu, clamped edge weights. face_fit:
  // g_h = G_f e_h with G_f = argmin sum_{h in f} |G e_h - mu_h|^2 (e_h in the face basis), raw cotan
  // weights: sum_h w_h |J e_h - G e_h|^2 = A |J - G|^2 since sum_h 1/2 cot_h e_h e_h^T = A I.
  const bool face_fit = options.energy == IntegrateEnergy::face_fit;
  std::vector<Eigen::Vector2d> target = mu;
  if (face_fit) {
    for (int f = 0; f < nf; ++f) {
      const double l01 = geom.halfedge_length[3 * f], l20 = geom.halfedge_length[3 * f + 2];
      const double a0 = geom.corner_angle[3 * f];
      const Eigen::Vector2d p1(l01, 0.0), p2(l20 * std::cos(a0), l20 * std::sin(a0));
      const Eigen::Vector2d eb[3] = {p1, p2 - p1, -p2};
      Eigen::Matrix2d me = Eigen::Matrix2d::Zero(), ee = Eigen::Matrix2d::Zero();
      for (int k = 0; k < 3; ++k) {
        me += mu[3 * f + k] * eb[k].transpose();
        ee += eb[k] * eb[k].transpose();
      }
      const double det = ee.determinant();
      if (!(std::abs(det) > 1e-300)) continue;  // degenerate face: keep mu
      const Eigen::Matrix2d g = me * ee.inverse();
      for (int k = 0; k < 3; ++k) target[3 * f + k] = g * eb[k];
    }
  }
  std::vector<double> w(nh);
  int negative = 0;  // non-Delaunay edges (zero weights of right-angle grids are expected)
  for (int h = 0; h < nh; ++h) {
    w[h] = geom.halfedge_cot_weight[h];
    out.num_negative_weights += w[h] < 0;
    if (face_fit && !std::isfinite(w[h])) w[h] = 0.0;
  }
  for (int e = 0; e < ne && !face_fit; ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const double sum = w[h0] + (h1 >= 0 ? w[h1] : 0.0);
    if (sum >= options.min_edge_weight) continue;
    ++out.num_clamped_weights;
    if (sum < -1e-10) ++negative;
    if (h1 >= 0) {
      w[h0] = w[h1] = 0.5 * options.min_edge_weight;
    } else {
      w[h0] = options.min_edge_weight;
    }
  }
  if (negative > 0)
    core::log_warn("integrate: " + std::to_string(negative) + " negative cotan edge weights (non-Delaunay mesh) " +
                   "clamped to " + std::to_string(options.min_edge_weight));
  Eigen::SparseMatrix<double, Eigen::RowMajor> tmat;
  Eigen::VectorXd x0;
  {
    core::SparseMatrix tcol;
    red.build(tcol, x0);
    tmat = tcol;
  }
  const int nfree = static_cast<int>(tmat.cols());
  out.reduction_nonzeros = static_cast<long>(tmat.nonZeros());
  for (int i = 0; i < tmat.outerSize(); ++i)
    out.max_expression_terms =
        std::max(out.max_expression_terms, static_cast<int>(tmat.outerIndexPtr()[i + 1] - tmat.outerIndexPtr()[i]));

  // Deferred rows in the free variables: D y = e.
  std::vector<int> column(nvar, -1);
  {
    const std::vector<int> fv = red.free_variables();
    for (size_t k = 0; k < fv.size(); ++k) column[fv[k]] = static_cast<int>(k);
  }
  std::vector<Eigen::Triplet<double>> dtrip;
  std::vector<double> dvals;
  for (const DeferredRow& row : deferred) {
    double e = 0;
    const Terms reduced = red.reduce(row.terms, row.rhs, &e);
    if (reduced.empty()) {  // made redundant by rows eliminated after it was deferred
      if (std::abs(e) > 1e-12)
        throw Error(ErrorCode::stage_failed,
                    "integrate: inconsistent constraint row (edge " + std::to_string(row.tag) + ")");
      ++out.num_redundant_rows;
      continue;
    }
    const int rr = static_cast<int>(dvals.size());
    for (const auto& t : reduced) dtrip.emplace_back(rr, column[t.first], t.second);
    dvals.push_back(e);
  }
  const int nd = static_cast<int>(dvals.size());
  out.num_deferred_rows = nd;
  core::SparseMatrix dmat(nd, nfree);
  dmat.setFromTriplets(dtrip.begin(), dtrip.end());

  // Reduced energy M y = b assembled per halfedge: with x = T y + x0, edge q-component
  // d = (T_b - T_a) y + (x0_b - x0_a), contributing w r r^T to M and w r (mu - d0) to b; every
  // halfedge of face f is weighted by face_scale[f] * max(w, face_floor[f]) (1 and 0 except in flip
  // reweighting, below).
  auto solve_energy = [&](const std::vector<double>& face_scale, const std::vector<double>& face_floor,
                          int& refinement_steps) -> Eigen::VectorXd {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(nfree);
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(8 * nh);
    Terms r;
    for (int h = 0; h < nh; ++h) {
      const int ca = cut.corner_copy[h], cb = cut.corner_copy[HalfedgeMesh::next(h)];
      const int fh = HalfedgeMesh::face(h);
      const double wh = std::max(w[h], face_floor[fh]) * face_scale[fh];
      for (int q = 0; q < 2; ++q) {
        const int ia = 2 * ca + q, ib = 2 * cb + q;
        r.clear();
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(tmat, ib); it; ++it)
          r.emplace_back(static_cast<int>(it.col()), it.value());
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(tmat, ia); it; ++it) {
          auto f = std::find_if(r.begin(), r.end(), [&](const auto& t) { return t.first == it.col(); });
          if (f != r.end())
            f->second -= it.value();
          else
            r.emplace_back(static_cast<int>(it.col()), -it.value());
        }
        const double g = wh * (target[h][q] - (x0[ib] - x0[ia]));
        for (const auto& ti : r) {
          if (ti.second == 0) continue;
          b[ti.first] += g * ti.second;
          for (const auto& tj : r)
            if (tj.second != 0) trip.emplace_back(ti.first, tj.first, wh * ti.second * tj.second);
        }
      }
    }
    core::SparseMatrix m(nfree, nfree);
    m.setFromTriplets(trip.begin(), trip.end());
    m.makeCompressed();
    out.reduced_nonzeros = static_cast<long>(m.nonZeros());
    ConstrainedSolveStats stats;
    const Eigen::VectorXd y =
        solve_constrained_spd(m, b, dmat, Eigen::Map<const Eigen::VectorXd>(dvals.data(), nd), &stats,
                              options.schur_max_rows);
    refinement_steps = stats.refinement_steps;
    return tmat * y + x0;
  };
  // Exact uv orientation of each face for a solution x (copies first, 2 per copy).
  auto flipped_faces = [&](const Eigen::VectorXd& xs) {
    std::vector<int> flipped;
    for (int f = 0; f < nf; ++f) {
      Eigen::Vector2d q[3];
      for (int k = 0; k < 3; ++k) {
        const int c = cut.corner_copy[3 * f + k];
        q[k] = Eigen::Vector2d(xs[2 * c], xs[2 * c + 1]);
      }
      if (core::orient2d_sign(q[0], q[1], q[2]) < 0) flipped.push_back(f);
    }
    return flipped;
  };
  // Flip reweighting: the least-squares map can fold a few triangles where the mu's are far from
  // closing (at cones: the cone's extra angle lands on one triangle of its ring, fandisk vertex 5096).
  // Up-weighting the faces around each fold (all faces sharing a vertex with it, flip_reweight_rings
  // rings) makes the map follow the local targets there; the rest of the map moves little. The
  // edge weights of those faces are also raised to at least flip_reweight_min_weight (about the cotan
  // weight of an equilateral triangle): an obtuse sliver's long edge has a negative, clamped weight,
  // which leaves the sliver's shape uncontrolled by the energy (S9, S26). Rounds stop when no fold is
  // left; the solution with the fewest folds is kept.
  std::vector<double> face_scale(nf, 1.0), face_floor(nf, 0.0);
  Eigen::VectorXd x = solve_energy(face_scale, face_floor, out.num_refinement_steps);
  std::vector<int> flipped = flipped_faces(x);
  out.flips_before_reweighting = static_cast<int>(flipped.size());
  for (int round = 0; round < options.flip_reweight_rounds && !flipped.empty(); ++round) {
    std::vector<char> mark(nf, 0);
    std::vector<int> frontier = flipped;
    for (int f : frontier) mark[f] = 1;
    for (int ring = 0; ring < options.flip_reweight_rings; ++ring) {
      std::vector<int> next;
      for (int f : frontier)
        for (int k = 0; k < 3; ++k) {
          const int vtx = topo.from(3 * f + k);
          for (const int* c = topo.vertex_corners_begin(vtx); c != topo.vertex_corners_end(vtx); ++c) {
            const int g = *c / 3;
            if (!mark[g]) mark[g] = 1, next.push_back(g);
          }
        }
      frontier.swap(next);
    }
    for (int f = 0; f < nf; ++f)
      if (mark[f]) face_scale[f] *= options.flip_reweight_factor, face_floor[f] = options.flip_reweight_min_weight;
    int steps = 0;
    Eigen::VectorXd xr = solve_energy(face_scale, face_floor, steps);
    std::vector<int> fr = flipped_faces(xr);
    ++out.flip_reweight_rounds;
    if (fr.size() <= flipped.size()) {  // keep this solve (and its refinement count)
      x.swap(xr);
      flipped.swap(fr);
      out.num_refinement_steps = steps;
    }
  }
  if (out.flip_reweight_rounds > 0)
    core::log_info("integrate: " + std::to_string(out.flips_before_reweighting) + " folded triangle(s) in the "
                   "least-squares map, " + std::to_string(flipped.size()) + " after " +
                   std::to_string(out.flip_reweight_rounds) + " reweighting round(s)");

  out.copy_uv.resize(nc);
  for (int c = 0; c < nc; ++c) out.copy_uv[c] = Eigen::Vector2d(x[2 * c], x[2 * c + 1]);
  out.corner_uv.resize(nh);
  for (int h = 0; h < nh; ++h) out.corner_uv[h] = out.copy_uv[cut.corner_copy[h]];
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& p : out.copy_uv) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  out.uv_extent = nc > 0 ? (hi - lo).maxCoeff() : 0.0;
  const double ext = out.uv_extent > 0 ? out.uv_extent : 1.0;
  // Per-arc transitions (uv_right = R(r_a pi/2) uv_left + t_a) and their per-halfedge form.
  out.arc_rotation.resize(na);
  out.arc_translation.resize(na);
  out.halfedge_translation.assign(nh, Eigen::Vector2d::Zero());
  for (int a = 0; a < na; ++a) {
    const CutArc& arc = cut.arcs[a];
    out.arc_rotation[a] = (4 - arc.jump % 4) % 4;
    const Eigen::Vector2d t(x[2 * nc + 2 * a], x[2 * nc + 2 * a + 1]);
    out.arc_translation[a] = t;
    double r[2][2];
    quarter_rotation(out.arc_rotation[a], r);
    const Eigen::Matrix2d rot = (Eigen::Matrix2d() << r[0][0], r[0][1], r[1][0], r[1][1]).finished();
    for (int hl : arc.halfedges) {
      out.halfedge_translation[hl] = t;
      out.halfedge_translation[topo.twin(hl)] = -(rot.transpose() * t);
    }
    for (size_t k = 0; k <= arc.halfedges.size(); ++k) {
      int left, right;
      arc_vertex_copies(arc, k, left, right);
      const Eigen::Vector2d d = out.copy_uv[right] - rot * out.copy_uv[left] - t;
      out.translation_residual = std::max(out.translation_residual, d.cwiseAbs().maxCoeff() / ext);
    }
  }
  // Sectors between consecutive constrained edges at a vertex whose uv angle (sum of the corner
  // angles of the solved map) disagrees with the alignment axes of its two edges: axes equal (in one
  // chart) need an even number of quarter turns, different axes an odd one; zero quarter turns
  // squeeze the sector. E.g. a 19 deg wedge between two feature curves whose cross field turned with
  // the edges (fixed by frame_field's wedge turns). Reported (logged, listed), not rejected. The mu's
  // cannot be used for this test: their corner angles are the 3D ones up to the anisotropy (the
  // frame's turn lives in the transitions between faces, not inside a face).
  if (!aligned_edges.empty()) {
    std::ostringstream detail;
    for (int vtx = 0; vtx < nv; ++vtx) {
      const int* begin = topo.vertex_corners_begin(vtx);
      const int* end = topo.vertex_corners_end(vtx);
      const int n = static_cast<int>(end - begin);
      if (n == 0) continue;
      auto out_axis = [&](int c) { return out.halfedge_axis[c]; };
      auto in_axis = [&](int c) { return out.halfedge_axis[HalfedgeMesh::prev(c)]; };
      int start = -1, count = 0;
      for (int k = 0; k < n; ++k)
        if (out_axis(begin[k]) >= 0) {
          ++count;
          if (start < 0) start = k;
        }
      if (count < 2 && !(count == 1 && topo.is_boundary_vertex(vtx))) continue;
      if (start < 0) continue;
      double sum = 0;
      int first = begin[start], jumps = 0;
      bool fresh = true;
      for (int s = 0; s < n; ++s) {
        const int c = begin[(start + s) % n];
        if (fresh) first = c, jumps = 0;
        fresh = false;
        const Eigen::Vector2d a = out.corner_uv[HalfedgeMesh::next(c)] - out.corner_uv[c];
        const Eigen::Vector2d b = out.corner_uv[HalfedgeMesh::prev(c)] - out.corner_uv[c];
        sum += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
        if (in_axis(c) < 0) {
          jumps += cut.halfedge_jump[HalfedgeMesh::prev(c)];  // chart change into the next corner's face
          continue;
        }
        // The sector (first .. c) closes at the incoming constrained edge of corner c (the next
        // corner's outgoing edge, so the next sector starts there). Its uv angle is q quarter turns,
        // q = round(target / 90 deg); the two edges' axes (first carried into c's chart) must
        // differ iff q is odd, and q = 0 squeezes the sector.
        const int q = static_cast<int>(std::lround(sum / (0.5 * M_PI)));
        const int axis_first = (out_axis(first) + jumps) % 2, axis_last = in_axis(c);
        const bool zero = sum < 0.25 * M_PI, parity = (axis_first != axis_last) != (q % 2 != 0);
        if (zero || parity) {
          if (out.collapsed_sector_vertices.size() < 8)
            detail << " vertex " << vtx << " (edges " << topo.edge(first) << ", " << topo.edge(HalfedgeMesh::prev(c))
                   << ": uv angle " << sum * 180.0 / M_PI << " deg, axes " << (axis_first ? 'v' : 'u')
                   << (axis_last ? 'v' : 'u') << ");";
          out.collapsed_sector_vertices.push_back(vtx);
        }
        sum = 0;
        fresh = true;
      }
    }
    if (!out.collapsed_sector_vertices.empty())
      core::log_warn("integrate: " + std::to_string(out.collapsed_sector_vertices.size()) +
                     " sector(s) between constrained edges whose uv angle contradicts their alignment axes "
                     "(rounded to quarter turns) or is squeezed to zero width; flipped triangles there:" +
                     detail.str());
  }

  // Residuals, measured on the final uv.
  auto seam_copies = [&](int e, int& i0, int& j0, int& i1, int& j1) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    i0 = cut.corner_copy[h0];
    j0 = cut.corner_copy[HalfedgeMesh::next(h0)];
    j1 = cut.corner_copy[h1];
    i1 = cut.corner_copy[HalfedgeMesh::next(h1)];
  };
  for (int e : seam_edges) {
    int i0, j0, i1, j1;
    seam_copies(e, i0, j0, i1, j1);
    double r[2][2];
    quarter_rotation(-field.edge_jump[e], r);
    const Eigen::Vector2d d0 = out.copy_uv[j0] - out.copy_uv[i0], d1 = out.copy_uv[j1] - out.copy_uv[i1];
    const Eigen::Vector2d rd0(r[0][0] * d0.x() + r[0][1] * d0.y(), r[1][0] * d0.x() + r[1][1] * d0.y());
    out.seam_residual = std::max(out.seam_residual, (d1 - rd0).cwiseAbs().maxCoeff() / ext);
  }
  for (int e : aligned_edges) {
    for (int h : {topo.edge_h0(e), topo.edge_h1(e)}) {
      if (h < 0) continue;
      const int q = 1 - out.halfedge_axis[h];
      const double d = out.corner_uv[HalfedgeMesh::next(h)][q] - out.corner_uv[h][q];
      out.alignment_residual = std::max(out.alignment_residual, std::abs(d) / ext);
    }
  }
  double num = 0, den = 0;
  for (int h = 0; h < nh; ++h) {
    const Eigen::Vector2d d = out.corner_uv[HalfedgeMesh::next(h)] - out.corner_uv[h];
    const double wh = std::max(geom.halfedge_cot_weight[h], 0.0);  // same measure for every energy
    num += wh * (d - mu[h]).squaredNorm();
    den += wh * mu[h].squaredNorm();
  }
  out.edge_vector_error = den > 0 ? std::sqrt(num / den) : 0.0;
  return out;
}

void write_parameterization_obj(const std::string& path, const core::Mesh& mesh, const HalfedgeMesh& topo,
                                const Parameterization& param, const std::vector<char>& edge_constrained) {
  FILE* fp = std::fopen(path.c_str(), "w");
  if (!fp) throw Error(ErrorCode::io, "write_parameterization_obj: cannot open '" + path + "' for writing");
  std::fprintf(fp, "# rsp-remesh parameterization: vt per corner (3f + c), constrained edges as l lines\n");
  for (int v = 0; v < mesh.num_vertices(); ++v)
    std::fprintf(fp, "v %.17g %.17g %.17g\n", mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
  for (const auto& p : param.corner_uv) std::fprintf(fp, "vt %.17g %.17g\n", p.x(), p.y());
  for (int f = 0; f < topo.num_faces(); ++f)
    std::fprintf(fp, "f %d/%d %d/%d %d/%d\n", mesh.triangles(f, 0) + 1, 3 * f + 1, mesh.triangles(f, 1) + 1,
                 3 * f + 2, mesh.triangles(f, 2) + 1, 3 * f + 3);
  for (int e = 0; e < static_cast<int>(edge_constrained.size()); ++e)
    if (edge_constrained[e]) {
      const int h = topo.edge_h0(e);
      std::fprintf(fp, "l %d %d\n", topo.from(h) + 1, topo.to(h) + 1);
    }
  const bool ok = std::ferror(fp) == 0;
  if (std::fclose(fp) != 0 || !ok) throw Error(ErrorCode::io, "write_parameterization_obj: error writing '" + path + "'");
}

}  // namespace rsp::stages
