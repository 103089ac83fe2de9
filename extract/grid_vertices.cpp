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

// Angle of axis direction k from vector a in [0, 2 pi): exact at 0 and pi (used to order directions
// ccw inside a sector; distinct axis directions are pi/2 apart).
double angle_from(const Eigen::Vector2d& a, int k) {
  const IVec2 d = unit_step(k);
  const double cr = a.x() * static_cast<double>(d.v) - a.y() * static_cast<double>(d.u);
  const double dt = a.x() * static_cast<double>(d.u) + a.y() * static_cast<double>(d.v);
  const double t = std::atan2(cr, dt);
  return t < 0 ? t + 2 * M_PI : t;
}

// p strictly inside the segment a-b (exact: collinearity by orient2d, betweenness by coordinates).
bool on_open_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  if (a == b || orient2d(a, b, p) != 0) return false;
  const int m = a.x() != b.x() ? 0 : 1;
  return std::min(a[m], b[m]) < p[m] && p[m] < std::max(a[m], b[m]);
}

// A local edge along the sector edge `h` (right edge of corner h, pointing out of the vertex) whose
// own sector is degenerate: hand it to the nearest positive corner clockwise (where it is the left
// edge; traced with the path perturbed to the right, into that face). Zero-angle sectors are skipped.
bool assign_clockwise(const ExtractionState& s, int h, int k, LocalEdge& le) {
  const HalfedgeMesh& topo = s.topo;
  for (int guard = 0; guard < 64; ++guard) {
    const int t = topo.twin(h);
    if (t < 0) return false;
    k = mod4(k + s.across(h).rotation);
    const int hp = HalfedgeMesh::next(t);  // corner at the vertex in face(t); its left edge is t reversed
    const int f = HalfedgeMesh::face(hp);
    if (s.map.face_orientation[f] > 0) {
      le.chart = f;
      le.corner = hp;
      le.from = to_ivec(s.uv(hp));
      le.dir = le.canon_dir = k;
      le.side = -1;
      return true;
    }
    if (s.map.face_orientation[f] < 0) return false;
    // Degenerate: continue only through zero-angle sectors (right edge along the same direction).
    const Eigen::Vector2d a = s.uv(HalfedgeMesh::next(hp)) - s.uv(hp);
    if (!(cross_sign(a, k) == 0 && dot_sign(a, k) > 0)) return false;
    h = hp;
  }
  return false;
}

// A grid point p (chart of face(edge_h0(e))) strictly inside edge e, next to a degenerate uv
// triangle: the collapsed triangle glues its edges along one line, so p lies on several mesh edges.
// Collect them through the degenerate triangles (exact tests); the edge with the smallest id owns
// the grid vertex and every member edge gets an alias for the lookup at trace ends. If p is a
// mesh vertex of the line, the vertex owns it: the aliases point there. Directions: the open
// half-planes of the positive faces next to member edges, plus both directions along the line,
// traced in one positive face with the path perturbed into it.
void add_degenerate_edge_point(ExtractionState& s, int e_start, const IVec2& p_start, std::vector<std::string>& errors) {
  const HalfedgeMesh& topo = s.topo;
  struct Member {
    int edge;
    IVec2 uv;           // chart of face(edge_h0(edge))
    GridTransition A;   // chart of face(edge_h0(e_start)) -> chart of face(edge_h0(edge))
  };
  std::vector<Member> members = {{e_start, p_start, GridTransition{}}};
  int vertex = -1, vertex_corner = -1, vertex_rot = 0;  // a mesh vertex at p (rot: start chart -> face(corner))
  for (size_t i = 0; i < members.size(); ++i) {
    const Member m = members[i];
    const int h0 = topo.edge_h0(m.edge), h1 = topo.edge_h1(m.edge);
    for (int h : {h0, h1}) {
      if (h < 0) continue;
      const int f = HalfedgeMesh::face(h);
      if (s.map.face_orientation[f] != 0) continue;
      const GridTransition tf = s.igm->edge_transition[m.edge];
      const GridTransition Af = h == h0 ? m.A : compose(tf, m.A);
      const IVec2 pf = h == h0 ? m.uv : apply(tf, m.uv);
      for (int c = 0; c < 3; ++c) {
        const int hh = 3 * f + c;
        if (s.uv(hh) == pf.to_double() && vertex < 0) {
          vertex = topo.from(hh);
          vertex_corner = hh;
          vertex_rot = Af.rotation;
        }
        const int e2 = topo.edge(hh);
        bool seen = false;
        for (const auto& x : members) seen = seen || x.edge == e2;
        if (seen || !on_open_segment(s.uv(hh), s.uv(HalfedgeMesh::next(hh)), pf.to_double())) continue;
        if (topo.edge_h0(e2) == hh) {
          members.push_back({e2, pf, Af});
        } else {
          const GridTransition inv = inverse(s.igm->edge_transition[e2]);
          members.push_back({e2, apply(inv, pf), compose(inv, Af)});
        }
      }
    }
  }
  int owner = 0;
  for (size_t i = 1; i < members.size(); ++i)
    if (members[i].edge < members[owner].edge) owner = static_cast<int>(i);
  if (members[owner].edge != e_start) return;  // handled when the owner edge is visited
  if (vertex >= 0) {
    for (const Member& m : members) {
      EdgeAlias alias;
      alias.vertex = vertex;
      alias.corner = vertex_corner;
      alias.uv = m.uv;
      alias.rot = mod4(vertex_rot - m.A.rotation);
      s.edge_gv[m.edge].push_back(alias);
    }
    return;
  }
  const Member& own = members[owner];
  GridVertex g;
  g.type = GridVertexType::on_edge;
  g.simplex = own.edge;
  g.uv = own.uv;
  {
    const int h0 = topo.edge_h0(own.edge);
    const Eigen::Vector2d p0 = s.uv(h0), dir = s.uv(HalfedgeMesh::next(h0)) - p0;
    const double t = (own.uv.to_double() - p0).dot(dir) / dir.squaredNorm();
    const auto& X = s.igm->mesh.vertices;
    g.position = (1 - t) * X.row(topo.from(h0)).transpose() + t * X.row(topo.to(h0)).transpose();
  }
  bool along_done = false;
  std::vector<LocalEdge> les;
  for (const Member& m : members) {
    g.boundary = g.boundary || topo.is_boundary_edge(m.edge);
    const int h0 = topo.edge_h0(m.edge), h1 = topo.edge_h1(m.edge);
    for (int h : {h0, h1}) {
      if (h < 0) continue;
      const int f = HalfedgeMesh::face(h);
      if (s.map.face_orientation[f] <= 0) continue;
      const GridTransition tf = s.igm->edge_transition[m.edge];
      const GridTransition Af = h == h0 ? m.A : compose(tf, m.A);
      const IVec2 pf = h == h0 ? m.uv : apply(tf, m.uv);
      const Eigen::Vector2d dh = s.uv(HalfedgeMesh::next(h)) - s.uv(h);  // face f on its left
      for (int k = 0; k < 4; ++k) {
        const int cr = cross_sign(dh, k);
        if (cr < 0 || (cr == 0 && along_done)) continue;
        LocalEdge le;
        le.chart = f;
        le.from = pf;
        le.dir = k;
        le.side = cr > 0 || dot_sign(dh, k) > 0 ? 1 : -1;
        le.canon_dir = mod4(k + own.A.rotation - Af.rotation);
        les.push_back(le);
      }
      along_done = true;
    }
  }
  const int expected = g.boundary ? 3 : 4;
  int mask = 0;
  for (const auto& le : les) mask |= 1 << le.canon_dir;
  if (static_cast<int>(les.size()) != expected || __builtin_popcount(mask) != expected) {
    errors.push_back("grid point " + pt(own.uv) + " on edge " + std::to_string(own.edge) + " next to degenerate uv triangles has " +
                     std::to_string(les.size()) + " outgoing directions, expected " + std::to_string(expected));
    return;
  }
  int start = 0;  // ccw order; on the boundary it starts right after the exterior gap
  if (g.boundary)
    for (int k = 0; k < 4; ++k)
      if (!(mask & (1 << k))) start = mod4(k + 1);
  std::sort(les.begin(), les.end(),
            [&](const LocalEdge& x, const LocalEdge& y) { return mod4(x.canon_dir - start) < mod4(y.canon_dir - start); });
  g.edges = std::move(les);
  const int id = static_cast<int>(s.gv.size());
  for (const Member& m : members) {
    EdgeAlias alias;
    alias.gv = id;
    alias.uv = m.uv;
    alias.rot = mod4(own.A.rotation - m.A.rotation);
    s.edge_gv[m.edge].push_back(alias);
  }
  s.gv.push_back(std::move(g));
}

}  // namespace

int match_vertex_direction(const ExtractionState& s, int g, int hc, int r) {
  const HalfedgeMesh& topo = s.topo;
  auto find = [&](int corner, int dir) {
    for (int k = 0; k < static_cast<int>(s.gv[g].edges.size()); ++k)
      if (s.gv[g].edges[k].corner == corner && s.gv[g].edges[k].dir == dir) return k;
    return -1;
  };
  int k = find(hc, r);
  if (k >= 0) return k;
  // Along the left edge: owned by the ccw neighbour(s); along the right edge: by the cw ones.
  for (int side = 0; side < 2; ++side) {
    int h = hc, d = r;
    for (int guard = 0; guard < 64; ++guard) {
      const Eigen::Vector2d e = side == 0 ? s.uv(HalfedgeMesh::prev(h)) - s.uv(h) : s.uv(HalfedgeMesh::next(h)) - s.uv(h);
      if (!(cross_sign(e, d) == 0 && dot_sign(e, d) > 0)) break;
      const int shared = side == 0 ? HalfedgeMesh::prev(h) : h;
      const int t = topo.twin(shared);
      if (t < 0) break;
      d = mod4(d + s.across(shared).rotation);
      h = side == 0 ? t : HalfedgeMesh::next(t);
      if ((k = find(h, d)) >= 0) return k;
    }
  }
  return -1;
}

void generate_grid_vertices(ExtractionState& s, bool allow_folds, std::vector<std::string>& errors) {
  const HalfedgeMesh& topo = s.topo;
  const auto& X = s.igm->mesh.vertices;
  const int nf = topo.num_faces(), ne = topo.num_edges(), nv = topo.num_vertices();
  s.face_gv.assign(nf, {});
  s.edge_gv.assign(ne, {});
  s.vertex_gv.assign(nv, -1);
  auto ori = [&](int f) { return f >= 0 ? s.map.face_orientation[f] : 1; };
  auto positive = [&](int f) { return f >= 0 && s.map.face_orientation[f] > 0; };

  // Folds may not contain grid points (then QEx-style fold tracing is sound; section 7 level 3).
  // Degenerate (zero-area) triangles may: their grid points belong to the edges and vertices of the
  // line they collapse to.
  if (allow_folds)
    for (int f = 0; f < nf; ++f) {
      if (ori(f) >= 0) continue;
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
    if (ori(f0) < 0 || ori(f1) < 0) {
      errors.push_back("edge " + std::to_string(e) + " carries grid point " + pt(pts[0]) +
                       " but touches a negatively oriented uv triangle");
      continue;
    }
    const Eigen::Vector3d x0 = X.row(topo.from(h0)).transpose(), x1 = X.row(topo.to(h0)).transpose();
    const Eigen::Vector2d dir = p1 - p0;
    if (ori(f0) == 0 || ori(f1) == 0) {
      for (const IVec2& p : pts) add_degenerate_edge_point(s, e, p, errors);
      continue;
    }
    const GridTransition tf = f1 >= 0 ? s.igm->edge_transition[e] : GridTransition{};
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
      EdgeAlias alias;
      alias.gv = static_cast<int>(s.gv.size());
      alias.uv = p;
      s.edge_gv[e].push_back(alias);
      s.gv.push_back(std::move(g));
    }
  }

  // OnVertex (2.6, 2.7): mesh vertices at integer uv; half-open sectors [right edge, left edge) in
  // ccw ring order. Degenerate sectors: zero-angle ones own nothing; a straight one (the vertex in
  // the middle of a collapsed triangle) owns its open half-plane, and the direction along its right
  // edge goes to the nearest positive corner clockwise.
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
    for (int h : ring) ok = ok && ori(HalfedgeMesh::face(h)) >= 0;
    if (!ok) {
      errors.push_back("grid point " + pt(to_ivec(p)) + " on vertex " + std::to_string(v) +
                       " touches a negatively oriented uv triangle");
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
      const int o = ori(HalfedgeMesh::face(h));
      std::vector<std::pair<int, int>> cand;  // (k, side)
      if (o > 0) {
        for (int k = 0; k < 4; ++k) {
          const int ca = cross_sign(a, k), cb = cross_sign(k, b);
          if (ca > 0 && cb > 0) cand.push_back({k, 1});
          else if (ca == 0 && dot_sign(a, k) > 0) cand.push_back({k, 1});
          else if (cb == 0 && dot_sign(b, k) > 0 && next_is_boundary) cand.push_back({k, -1});
        }
      } else {
        const bool straight = orient2d(Eigen::Vector2d::Zero(), a, b) == 0 && a.dot(b) < 0;
        if (a.isZero() || b.isZero()) {
          errors.push_back("uv triangle " + std::to_string(HalfedgeMesh::face(h)) + " at grid point " +
                           pt(to_ivec(p)) + " (vertex " + std::to_string(v) +
                           ") collapses an edge to a point; only collinear degenerate triangles are supported");
          ok = false;
        } else if (straight) {
          for (int k = 0; k < 4; ++k) {
            const int ca = cross_sign(a, k);
            if (ca > 0) cand.push_back({k, 1});  // open half-plane: the trace crosses the collapsed triangle
            else if (ca == 0 && dot_sign(a, k) > 0) cand.push_back({k, 2});   // right edge: clockwise owner
            else if (ca == 0 && next_is_boundary) cand.push_back({k, -2});    // left edge on the boundary
          }
        }  // zero-angle sector: owns nothing
      }
      std::sort(cand.begin(), cand.end(),
                [&](const auto& x, const auto& y) { return angle_from(a, x.first) < angle_from(a, y.first); });
      for (const auto& [k, side] : cand) {
        LocalEdge le;
        le.chart = HalfedgeMesh::face(h);
        le.corner = h;
        le.from = to_ivec(s.uv(h));
        le.dir = le.canon_dir = k;
        le.side = side > 0 ? 1 : -1;
        if (side == 2 && !assign_clockwise(s, h, k, le)) {
          errors.push_back("grid point " + pt(to_ivec(p)) + " on vertex " + std::to_string(v) +
                           ": no positive uv triangle holds the direction along edge " +
                           std::to_string(topo.edge(h)) + " of degenerate triangle " +
                           std::to_string(HalfedgeMesh::face(h)));
          ok = false;
          continue;
        }
        if (side == -2) {
          errors.push_back("grid point " + pt(to_ivec(p)) + " on vertex " + std::to_string(v) +
                           ": a degenerate uv triangle lies along the boundary");
          ok = false;
          continue;
        }
        g.edges.push_back(le);
      }
    }
    if (!ok) continue;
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
