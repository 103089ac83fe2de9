// Tracing grid edges triangle by triangle across integer transitions (design/QUANTIZE_EXTRACT.md
// 2.8, 6.5 step 4). The path p -> q = p + unit step is perturbed symbolically by eps * side * n
// (n = left normal), so a mesh vertex exactly on the path counts as lying on the side opposite to
// the perturbation and the exit edge is always unique. Endpoints are grid points and are resolved
// through the ownership rule. Inside negatively oriented triangles (folds, allowed only when they
// contain no grid points) the path leaves through the other crossed edge, which reverses the
// direction of travel as QEx's from/to swap does.
#include <sstream>

#include "extract/exact_predicates.h"
#include "extract/extraction_state.h"

namespace rsp::extract::detail {
namespace {

using core::HalfedgeMesh;

struct Arrival {
  int gv = -1, le = -1;
  std::string message;
};

// q lies in the closed positive face f (chart of f); r = direction back to the start (chart of f).
Arrival resolve(const ExtractionState& s, int f, const IVec2& q, int r) {
  Arrival out;
  const Eigen::Vector2d qd = q.to_double();
  int zero[3], nz = 0;
  for (int i = 0; i < 3; ++i)
    if (orient2d(s.uv(3 * f + i), s.uv(3 * f + (i + 1) % 3), qd) == 0) zero[nz++] = i;
  if (nz == 0) {
    for (int g : s.face_gv[f])
      if (s.gv[g].uv == q) {
        out.gv = g;
        out.le = r;  // on_face local edges are indexed by direction
        return out;
      }
    out.message = "no grid vertex at " + std::to_string(q.u) + "," + std::to_string(q.v) + " inside face " +
                  std::to_string(f);
    return out;
  }
  if (nz == 1) {
    const int h = 3 * f + zero[0], e = s.topo.edge(h);
    IVec2 qc = q;
    int rc = r;
    if (s.topo.edge_h0(e) != h) {  // express in chart(face(h0))
      const GridTransition inv = inverse(s.igm->edge_transition[e]);
      qc = apply(inv, q);
      rc = mod4(r + inv.rotation);
    }
    for (const EdgeAlias& al : s.edge_gv[e]) {
      if (al.uv != qc) continue;
      if (al.gv >= 0) {
        out.gv = al.gv;
        const int rg = mod4(rc + al.rot);
        for (int k = 0; k < static_cast<int>(s.gv[al.gv].edges.size()); ++k)
          if (s.gv[al.gv].edges[k].canon_dir == rg) out.le = k;
        if (out.le < 0) out.message = "edge grid vertex " + std::to_string(al.gv) + " has no reverse direction";
        return out;
      }
      // The point is a mesh vertex on the line of a degenerate triangle through edge e.
      out.gv = s.vertex_gv[al.vertex];
      if (out.gv < 0) {
        out.message = "no grid vertex on mesh vertex " + std::to_string(al.vertex);
        return out;
      }
      out.le = match_vertex_direction(s, out.gv, al.corner, mod4(rc + al.rot));
      if (out.le < 0) out.message = "vertex grid vertex " + std::to_string(out.gv) + " has no reverse direction";
      return out;
    }
    out.message = "no grid vertex on edge " + std::to_string(e);
    return out;
  }
  // Two zero edges: q is the corner shared by edges zero[0], zero[1].
  const int c = (zero[0] == 0 && zero[1] == 2) ? 0 : zero[1];
  const int hc = 3 * f + c;
  const int v = s.topo.from(hc);
  const int g = s.vertex_gv[v];
  if (g < 0) {
    out.message = "no grid vertex on mesh vertex " + std::to_string(v);
    return out;
  }
  out.gv = g;
  out.le = match_vertex_direction(s, g, hc, r);
  if (out.le < 0) out.message = "vertex grid vertex " + std::to_string(g) + " has no reverse direction";
  return out;
}

void trace_one(const ExtractionState& s, LocalEdge& le, int max_steps, long long& steps, bool& through_fold) {
  int f = le.chart, entry = -1, d = le.dir;
  IVec2 p = le.from, q = le.from + unit_step(le.dir);
  const int side = le.side;
  for (int step = 0; step < max_steps; ++step) {
    ++steps;
    const int ori = s.map.face_orientation[f];
    // Degenerate (collinear) triangles are crossed like any other: the exit is the other edge whose
    // end points lie on opposite sides of the perturbed path; they never hold the end point (it is
    // resolved in the positive triangle before the line).
    if (ori < 0) through_fold = true;
    const Eigen::Vector2d pd = p.to_double(), qd = q.to_double();
    Eigen::Vector2d A[3] = {s.uv(3 * f), s.uv(3 * f + 1), s.uv(3 * f + 2)};
    if (ori > 0) {
      bool inside = true;
      for (int i = 0; i < 3 && inside; ++i) inside = orient2d(A[i], A[(i + 1) % 3], qd) >= 0;
      if (inside) {
        // Feature edges along the final stretch.
        for (int i = 0; i < 3; ++i)
          if (orient2d(pd, qd, A[i]) == 0 && orient2d(pd, qd, A[(i + 1) % 3]) == 0 &&
              s.is_feature_edge(s.topo.edge(3 * f + i)))
            le.feature = true;
        const Arrival a = resolve(s, f, q, mod4(d + 2));
        if (a.gv < 0 || a.le < 0) {
          le.signal = TraceSignal::mismatch;
          le.message = a.message;
          return;
        }
        le.signal = TraceSignal::ok;
        le.target = a.gv;
        le.target_edge = a.le;
        return;
      }
    }
    int sg[3];
    for (int i = 0; i < 3; ++i) {
      const int o = orient2d(pd, qd, A[i]);
      sg[i] = o != 0 ? o : -side;
    }
    for (int i = 0; i < 3; ++i)  // the path runs along edge i: feature flag
      if (orient2d(pd, qd, A[i]) == 0 && orient2d(pd, qd, A[(i + 1) % 3]) == 0 &&
          s.is_feature_edge(s.topo.edge(3 * f + i)))
        le.feature = true;
    int exit = -1;
    for (int i = 0; i < 3; ++i) {
      if (i == entry) continue;
      const int a = sg[i], b = sg[(i + 1) % 3];
      if (entry < 0 ? (a < 0 && b > 0) : (a != b)) {
        exit = i;
        break;
      }
    }
    if (exit < 0) {
      le.signal = TraceSignal::mismatch;
      le.message = "path has no exit from uv triangle " + std::to_string(f);
      return;
    }
    const int h = 3 * f + exit, t = s.topo.twin(h);
    if (t < 0) {
      le.signal = TraceSignal::boundary;
      le.message = "path leaves the mesh through boundary edge " + std::to_string(s.topo.edge(h));
      return;
    }
    const GridTransition tf = s.across(h);
    p = apply(tf, p);
    q = apply(tf, q);
    d = mod4(d + tf.rotation);
    f = HalfedgeMesh::face(t);
    entry = HalfedgeMesh::corner(t);
  }
  le.signal = TraceSignal::step_limit;
  le.message = "more than max_trace_steps triangles";
}

}  // namespace

void trace_all(ExtractionState& s, int max_steps, std::vector<std::string>& errors) {
  long long steps = 0;
  int fold_traces = 0, failures = 0;
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g)
    for (int k = 0; k < static_cast<int>(s.gv[g].edges.size()); ++k) {
      bool fold = false;
      trace_one(s, s.gv[g].edges[k], max_steps, steps, fold);
      fold_traces += fold;
      const LocalEdge& le = s.gv[g].edges[k];
      if (le.signal != TraceSignal::ok && failures++ < 20)
        errors.push_back("trace from grid vertex " + std::to_string(g) + " direction " + std::to_string(k) +
                         " failed: " + le.message);
    }
  if (failures > 20) errors.push_back(std::to_string(failures - 20) + " more trace failures");
  s.report->num_trace_steps = steps;
  s.report->num_traces_through_folds = fold_traces;
  // Symmetry of connections and no self-loops (8.1 extraction invariants).
  int asym = 0;
  for (int g = 0; g < static_cast<int>(s.gv.size()); ++g)
    for (int k = 0; k < static_cast<int>(s.gv[g].edges.size()); ++k) {
      const LocalEdge& le = s.gv[g].edges[k];
      if (le.signal != TraceSignal::ok) continue;
      const LocalEdge& back = s.gv[le.target].edges[le.target_edge];
      const bool symmetric = back.signal == TraceSignal::ok && back.target == g && back.target_edge == k;
      if (!symmetric && asym++ < 20)
        errors.push_back("connection grid vertex " + std::to_string(g) + "." + std::to_string(k) + " -> " +
                         std::to_string(le.target) + "." + std::to_string(le.target_edge) + " has no reverse");
      if (le.target == g) errors.push_back("grid vertex " + std::to_string(g) + " is connected to itself");
    }
  if (asym > 20) errors.push_back(std::to_string(asym - 20) + " more asymmetric connections");
}

}  // namespace rsp::extract::detail
