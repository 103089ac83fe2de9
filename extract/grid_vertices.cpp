// Grid vertices with single-simplex ownership and ccw local edges
// (design/QUANTIZE_EXTRACT.md 2.6, 2.7, 6.5 steps 2-3).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "extract/exact_predicates.h"
#include "extract/extraction_state.h"

namespace rsp::extract::detail {
namespace {

using core::HalfedgeMesh;

int sgn(double x) { return (x > 0) - (x < 0); }
// Exact signs for an axis direction d against a double vector a: cross(a, d) and dot(a, d).
int cross_sign(const Eigen::Vector2d& a, int k) {
  const IVec2 d = unit_step(k);
  return sgn(a.x() * static_cast<double>(d.v) - a.y() * static_cast<double>(d.u));  // one term is 0
}
int cross_sign(int k, const Eigen::Vector2d& b) { return -cross_sign(b, k); }
int dot_sign(const Eigen::Vector2d& a, int k) {
  const IVec2 d = unit_step(k);
  return sgn(a.x() * static_cast<double>(d.u) + a.y() * static_cast<double>(d.v));
}
// ccw order of two axis directions less than pi apart.
bool ccw_before(int k1, int k2) { return mod4(k2 - k1) == 1; }

bool is_integer(double x) { return std::floor(x) == x; }
IVec2 to_ivec(const Eigen::Vector2d& p) {
  return {static_cast<std::int64_t>(p.x()), static_cast<std::int64_t>(p.y())};
}

std::string pt(const IVec2& p) {
  return "(" + std::to_string(p.u) + ", " + std::to_string(p.v) + ")";
}

// Integer points strictly inside the segment p0 -> p1 (exact collinearity test).
std::vector<IVec2> integer_points_on_segment(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1) {
  std::vector<IVec2> out;
  const Eigen::Vector2d d = p1 - p0;
  const int major = std::abs(d.x()) >= std::abs(d.y()) ? 0 : 1;
  if (d[major] == 0.0) return out;
  const double lo = std::min(p0[major], p1[major]), hi = std::max(p0[major], p1[major]);
  for (double x = std::floor(lo) + 1.0; x < hi; x += 1.0) {
    if (!(x > lo)) continue;
    const double y = std::round(p0[1 - major] + (x - p0[major]) * d[1 - major] / d[major]);
    Eigen::Vector2d c;
    c[major] = x;
    c[1 - major] = y;
    if (orient2d(p0, p1, c) == 0) out.push_back(to_ivec(c));
  }
  return out;
}

// Integer points of the closed triangle (any orientation), for the fold check.
bool closed_triangle_has_integer_point(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                                       int orientation, IVec2* found) {
  const double x0 = std::ceil(std::min({a.x(), b.x(), c.x()})), x1 = std::floor(std::max({a.x(), b.x(), c.x()}));
  const double y0 = std::ceil(std::min({a.y(), b.y(), c.y()})), y1 = std::floor(std::max({a.y(), b.y(), c.y()}));
  for (double x = x0; x <= x1; x += 1.0)
    for (double y = y0; y <= y1; y += 1.0) {
      const Eigen::Vector2d p(x, y);
      const int o0 = orient2d(a, b, p), o1 = orient2d(b, c, p), o2 = orient2d(c, a, p);
      const bool in = orientation >= 0 ? (o0 >= 0 && o1 >= 0 && o2 >= 0) : (o0 <= 0 && o1 <= 0 && o2 <= 0);
      if (in) {
        *found = to_ivec(p);
        return true;
      }
    }
  return false;
}

}  // namespace

void generate_grid_vertices(ExtractionState& s, bool allow_folds, std::vector<std::string>& errors) {
  const HalfedgeMesh& topo = s.topo;
  const auto& X = s.igm->mesh.vertices;
  const int nf = topo.num_faces(), ne = topo.num_edges(), nv = topo.num_vertices();
  s.face_gv.assign(nf, {});
  s.edge_gv.assign(ne, {});
  s.vertex_gv.assign(nv, -1);
  auto positive = [&](int f) { return f >= 0 && s.map.face_orientation[f] > 0; };

  // Folds may not contain grid points (then QEx-style fold tracing is sound; section 7 level 3).
  if (allow_folds)
    for (int f = 0; f < nf; ++f) {
      if (positive(f)) continue;
      IVec2 p;
      if (closed_triangle_has_integer_point(s.uv(3 * f), s.uv(3 * f + 1), s.uv(3 * f + 2), s.map.face_orientation[f], &p))
        errors.push_back("fold: negatively oriented uv triangle " + std::to_string(f) + " contains grid point " +
                         pt(p) + "; fold-tolerant extraction only handles folds without grid points");
    }

  // OnFace (2.6): integer points strictly inside positive triangles.
  for (int f = 0; f < nf; ++f) {
    if (!positive(f)) continue;
    const Eigen::Vector2d &a = s.uv(3 * f), &b = s.uv(3 * f + 1), &c = s.uv(3 * f + 2);
    const double x0 = std::ceil(std::min({a.x(), b.x(), c.x()})), x1 = std::floor(std::max({a.x(), b.x(), c.x()}));
    const double y0 = std::ceil(std::min({a.y(), b.y(), c.y()})), y1 = std::floor(std::max({a.y(), b.y(), c.y()}));
    const double det = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    for (double x = x0; x <= x1; x += 1.0)
      for (double y = y0; y <= y1; y += 1.0) {
        const Eigen::Vector2d p(x, y);
        if (orient2d(a, b, p) <= 0 || orient2d(b, c, p) <= 0 || orient2d(c, a, p) <= 0) continue;
        GridVertex g;
        g.type = GridVertexType::on_face;
        g.simplex = f;
        g.uv = to_ivec(p);
        const double l1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / det;
        const double l2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / det;
        const auto& t = s.igm->mesh.triangles;
        g.position = (1 - l1 - l2) * X.row(t(f, 0)).transpose() + l1 * X.row(t(f, 1)).transpose() +
                     l2 * X.row(t(f, 2)).transpose();
        for (int k = 0; k < 4; ++k) {
          LocalEdge le;
          le.chart = f;
          le.from = g.uv;
          le.dir = le.canon_dir = k;
          g.edges.push_back(le);
        }
        s.face_gv[f].push_back(static_cast<int>(s.gv.size()));
        s.gv.push_back(std::move(g));
      }
  }

  // OnEdge (2.6, 2.7): integer points strictly inside edges, chart of face(h0).
  for (int e = 0; e < ne; ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const int f0 = HalfedgeMesh::face(h0), f1 = h1 >= 0 ? HalfedgeMesh::face(h1) : -1;
    const Eigen::Vector2d &p0 = s.uv(h0), &p1 = s.uv(HalfedgeMesh::next(h0));
    const std::vector<IVec2> pts = integer_points_on_segment(p0, p1);
    if (pts.empty()) continue;
    if (!positive(f0) || (f1 >= 0 && !positive(f1))) {
      errors.push_back("edge " + std::to_string(e) + " carries grid point " + pt(pts[0]) +
                       " but touches a non-positive uv triangle");
      continue;
    }
    const Eigen::Vector2d dir = p1 - p0;
    const GridTransition tf = f1 >= 0 ? s.igm->edge_transition[e] : GridTransition{};
    const Eigen::Vector3d x0 = X.row(topo.from(h0)).transpose(), x1 = X.row(topo.to(h0)).transpose();
    for (const IVec2& p : pts) {
      GridVertex g;
      g.type = GridVertexType::on_edge;
      g.simplex = e;
      g.uv = p;
      g.boundary = f1 < 0;
      const double t = (p.to_double() - p0).dot(dir) / dir.squaredNorm();
      g.position = (1 - t) * x0 + t * x1;
      // Angle classes from the edge direction: 0 = along, 1 = left half-plane (f0), 2 = opposite,
      // 3 = right half-plane (f1).
      std::vector<std::pair<int, int>> cls;  // (class, k)
      for (int k = 0; k < 4; ++k) {
        const int cr = cross_sign(dir, k), dt = dot_sign(dir, k);
        const int c = cr > 0 ? 1 : cr < 0 ? 3 : dt > 0 ? 0 : 2;
        if (c == 3 && f1 < 0) continue;
        cls.push_back({c, k});
      }
      std::sort(cls.begin(), cls.end(), [](const auto& x, const auto& y) {
        return x.first != y.first ? x.first < y.first : ccw_before(x.second, y.second);
      });
      for (const auto& [c, k] : cls) {
        LocalEdge le;
        le.canon_dir = k;
        if (c <= 1 || f1 < 0) {
          le.chart = f0;
          le.from = p;
          le.dir = k;
          le.side = (c == 2) ? -1 : 1;  // boundary edge walked with the interior on the right
        } else {
          le.chart = f1;
          le.from = apply(tf, p);
          le.dir = mod4(k + tf.rotation);
        }
        g.edges.push_back(le);
      }
      s.edge_gv[e].push_back(static_cast<int>(s.gv.size()));
      s.gv.push_back(std::move(g));
    }
  }

  // OnVertex (2.6, 2.7): mesh vertices at integer uv; sectors in ccw ring order.
  for (int v = 0; v < nv; ++v) {
    const std::vector<int> ring = topo.vertex_corners(v);
    if (ring.empty()) continue;
    const Eigen::Vector2d& p = s.uv(ring[0]);
    const bool boundary = topo.is_boundary_vertex(v);
    const int q = s.igm->vertex_index_quarters[v];
    if (!boundary && q == 0 && s.map.vertex_holonomy_rotation[v] != 0)
      errors.push_back("vertex " + std::to_string(v) + " has holonomy rotation " +
                       std::to_string(s.map.vertex_holonomy_rotation[v]) + " but cone index 0");
    if (!(is_integer(p.x()) && is_integer(p.y()))) {
      if (!boundary && q != 0) {
        std::ostringstream os;
        os.precision(17);
        os << "cone at vertex " << v << " (index " << q << "/4) is not on a grid point: uv (" << p.x() << ", "
           << p.y() << ")";
        errors.push_back(os.str());
      }
      continue;
    }
    bool ok = true;
    for (int h : ring) ok = ok && positive(HalfedgeMesh::face(h));
    if (!ok) {
      errors.push_back("grid point " + pt(to_ivec(p)) + " on vertex " + std::to_string(v) +
                       " touches a non-positive uv triangle");
      continue;
    }
    GridVertex g;
    g.type = GridVertexType::on_vertex;
    g.simplex = v;
    g.uv = to_ivec(p);
    g.boundary = boundary;
    g.position = X.row(v).transpose();
    for (int h : ring) {
      const Eigen::Vector2d a = s.uv(HalfedgeMesh::next(h)) - s.uv(h);
      const Eigen::Vector2d b = s.uv(HalfedgeMesh::prev(h)) - s.uv(h);
      const bool next_is_boundary = topo.twin(HalfedgeMesh::prev(h)) < 0;
      std::vector<std::pair<int, int>> cand;  // (k, side)
      for (int k = 0; k < 4; ++k) {
        const int ca = cross_sign(a, k), cb = cross_sign(k, b);
        if (ca > 0 && cb > 0) cand.push_back({k, 1});
        else if (ca == 0 && dot_sign(a, k) > 0) cand.push_back({k, 1});
        else if (cb == 0 && dot_sign(b, k) > 0 && next_is_boundary) cand.push_back({k, -1});
      }
      std::sort(cand.begin(), cand.end(), [](const auto& x, const auto& y) { return ccw_before(x.first, y.first); });
      RSP_ASSERT(cand.size() <= 2, "a positive sector holds at most two axis directions");
      for (const auto& [k, side] : cand) {
        LocalEdge le;
        le.chart = HalfedgeMesh::face(h);
        le.corner = h;
        le.from = to_ivec(s.uv(h));
        le.dir = le.canon_dir = k;
        le.side = side;
        g.edges.push_back(le);
      }
    }
    // Expected number of directions from the cone index, never from angle sums (6.5 step 2):
    // interior 4 - q; boundary (uv angle (2 - q) pi/2) 3 - q.
    g.expected_valence = boundary ? 3 - q : 4 - q;
    {
      if (static_cast<int>(g.edges.size()) != g.expected_valence)
        errors.push_back("grid vertex on mesh vertex " + std::to_string(v) + " has " +
                         std::to_string(g.edges.size()) + " outgoing directions but its cone index " +
                         std::to_string(q) + "/4 requires " + std::to_string(g.expected_valence) +
                       (boundary ? " (boundary vertex)" : ""));
    }
    s.vertex_gv[v] = static_cast<int>(s.gv.size());
    s.gv.push_back(std::move(g));
  }
}

}  // namespace rsp::extract::detail
