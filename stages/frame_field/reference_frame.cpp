#include "stages/frame_field/reference_frame.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace rsp::stages {
namespace {

constexpr double kQuarter = M_PI / 2.0;

// Integer k with x - k in (-1/2, 1/2] (ties go to the smaller k, so the remainder is +1/2).
int round_half_down(double x) { return static_cast<int>(std::ceil(x - 0.5)); }

// Snaps an index to the nearest multiple of 1/4 when it is within tol of one.
double snap_quarter(double index, double tol) {
  const double q = std::round(4.0 * index) / 4.0;
  return std::abs(index - q) <= tol ? q : index;
}

// Outgoing direction of corner c's halfedge in 3D (from the face basis; round-off aside it does not
// depend on the corner order inside the face).
core::Vec3 outgoing_direction(const core::Geometry& geom, int c) {
  return geom.vector_in_face(c / 3, geom.halfedge_angle[c]);
}

// The candidate ring position (index into ring) with the largest corner angle, then the longest outgoing
// halfedge, then the lexicographically smallest outgoing direction (components within 1e-9 count as
// equal): geometry only, so a renumbered copy of the mesh picks the same corner.
int canonical_corner(const core::Geometry& geom, const int* ring, const std::vector<int>& candidates) {
  auto lex_less = [](const core::Vec3& a, const core::Vec3& b) {
    for (int k = 0; k < 3; ++k)
      if (std::abs(a[k] - b[k]) > 1e-9) return a[k] < b[k];
    return false;
  };
  int best = -1;
  for (int j : candidates) {
    if (best < 0) {
      best = j;
      continue;
    }
    const int c = ring[j], b = ring[best];
    const double ac = geom.corner_angle[c], ab = geom.corner_angle[b];
    const double lc = geom.halfedge_length[c], lb = geom.halfedge_length[b];
    // Ties within round-off (1e-9 rad, 1e-9 relative) go to the next key, so a symmetric ring is decided
    // by the direction, not by the last bit of an angle.
    const double ta = 1e-9, tl = 1e-9 * std::max(lc, lb);
    if (ac > ab + ta || (std::abs(ac - ab) <= ta && (lc > lb + tl || (std::abs(lc - lb) <= tl &&
                                                                       lex_less(outgoing_direction(geom, c), outgoing_direction(geom, b))))))
      best = j;
  }
  return best < 0 ? 0 : best;
}

}  // namespace

FrameField build_reference_frame(const core::HalfedgeMesh& topo, const core::Geometry& geom,
                                 const std::vector<double>& xi,
                                 const std::vector<char>& edge_constrained, int seed_face, bool canonical_cuts) {
  using core::Error;
  using core::ErrorCode;
  const int nf = topo.num_faces(), ne = topo.num_edges(), nv = topo.num_vertices();
  if (static_cast<int>(xi.size()) != nf) {
    std::ostringstream os;
    os << "build_reference_frame: face_cross_angle has " << xi.size() << " entries, mesh has " << nf
       << " faces";
    throw Error(ErrorCode::bad_input_data, os.str());
  }
  if (!edge_constrained.empty() && static_cast<int>(edge_constrained.size()) != ne) {
    std::ostringstream os;
    os << "build_reference_frame: edge_constrained has " << edge_constrained.size()
       << " entries, mesh has " << ne << " edges";
    throw Error(ErrorCode::bad_input_data, os.str());
  }
  if (nf == 0) throw Error(ErrorCode::bad_input_data, "build_reference_frame: mesh has no faces");
  if (seed_face < 0 || seed_face >= nf) {
    std::ostringstream os;
    os << "build_reference_frame: seed_face " << seed_face << " out of range [0, " << nf << ")";
    throw Error(ErrorCode::bad_input_data, os.str());
  }
  if (topo.num_components() > 1) {
    std::ostringstream os;
    os << "build_reference_frame: mesh has " << topo.num_components()
       << " connected components; the BFS labelling needs exactly one";
    throw Error(ErrorCode::bad_input_data, os.str());
  }
  const std::vector<double>& beta = geom.halfedge_angle;

  FrameField ff;
  ff.seed_face = seed_face;
  ff.face_angle.assign(nf, 0.0);
  ff.edge_in_tree.assign(ne, 0);

  // BFS labelling (RSP_MATH 3.4): transport phi_f across the hinge into g's basis
  // (angle to the shared edge line is kept, edge direction reverses: + pi) and pick the
  // representative of xi_g closest to it, so tree edges carry no jump.
  std::vector<char> seen(nf, 0);
  std::deque<int> queue;
  // Seed representative canonical in (-pi/4, pi/4], so the output does not depend on which of
  // the four directions the caller passed.
  {
    const double a = core::wrap_angle(xi[seed_face]);
    ff.face_angle[seed_face] = a - round_half_down(a / kQuarter) * kQuarter;
  }
  seen[seed_face] = 1;
  queue.push_back(seed_face);
  while (!queue.empty()) {
    const int f = queue.front();
    queue.pop_front();
    for (int c = 0; c < 3; ++c) {
      const int h = 3 * f + c, t = topo.twin(h);
      if (t < 0) continue;
      const int g = core::HalfedgeMesh::face(t);
      if (seen[g]) continue;
      const double trans = ff.face_angle[f] - beta[h] + M_PI + beta[t];
      const double d0 = core::wrap_angle(xi[g] - trans);
      const double d = d0 - round_half_down(d0 / kQuarter) * kQuarter;  // in (-pi/4, pi/4]
      ff.face_angle[g] = core::wrap_angle(trans + d);
      ff.edge_in_tree[topo.edge(h)] = 1;
      seen[g] = 1;
      queue.push_back(g);
    }
  }
  for (int f = 0; f < nf; ++f)
    RSP_ASSERT(seen[f], "face " << f << " not reached by the BFS labelling");

  // Jumps and matched connection (RSP_MATH 2): raw = wrap(p1 - p0 - pi), k = round(raw / (pi/2)).
  ff.edge_jump.assign(ne, 0);
  ff.edge_omega0.assign(ne, 0.0);
  for (int e = 0; e < ne; ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    if (h1 < 0) continue;
    const double p0 = ff.face_angle[core::HalfedgeMesh::face(h0)] - beta[h0];
    const double p1 = ff.face_angle[core::HalfedgeMesh::face(h1)] - beta[h1];
    const double raw = core::wrap_angle(p1 - p0 - M_PI);
    const int k = ff.edge_in_tree[e] ? 0 : round_half_down(raw / kQuarter);
    ff.edge_jump[e] = k;
    ff.edge_omega0[e] = raw - k * kQuarter;
    RSP_ASSERT(std::abs(ff.edge_omega0[e]) <= M_PI / 4 + 1e-9,
               "omega0 of edge " << e << " = " << ff.edge_omega0[e] << " outside (-pi/4, pi/4]");
  }

  // Corner signs (paper Eq. 20, RSP_MATH 3.4), cone indices and odd cones from the ccw ring walk.
  ff.corner_sign.assign(3 * nf, 1);
  ff.vertex_index.assign(nv, 0.0);
  ff.vertex_odd_cone.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    if (topo.is_isolated_vertex(v)) continue;
    int acc = 1;
    double rotation = 0.0;  // sum of +-omega0 over the crossed edges
    bool closed = true;
    // Where the walk starts is where the sign inconsistency of an odd cone (RSP_MATH 3.4) lies, so it is
    // chosen by geometry, never by the corner numbering (vertex-order independence, issue 8). Interior
    // vertex on a constraint: a corner just after a constrained edge, so the cut lies across an edge
    // without an integrability row and every row sees consistent corner values. Odd cones off the
    // constraints whose whole ring is fixed (rsp leaves them unpinned): any corner. Canonical
    // choice among the candidates: canonical_corner (largest angle, longest outgoing halfedge, then
    // the outgoing direction). Boundary vertices start at their boundary corner (topology).
    const int* ring = topo.vertex_corners_begin(v);
    const int deg = static_cast<int>(topo.vertex_corners_end(v) - ring);
    int start = 0;
    if (!topo.is_boundary_vertex(v)) {
      std::vector<int> after_constraint, all;
      for (int j = 0; j < deg; ++j) {
        all.push_back(j);
        const int before = ring[(j + deg - 1) % deg];  // corner whose incoming edge is crossed into ring[j]
        if (!edge_constrained.empty() && edge_constrained[topo.edge(core::HalfedgeMesh::prev(before))])
          after_constraint.push_back(j);
      }
      // The ring parity does not depend on the start; only an odd cone has a cut (elsewhere the start
      // only flips the sign convention of v_i, so the corner numbering is kept there).
      int parity = 1;
      for (int j = 0; j < deg; ++j)
        if (ff.edge_jump[topo.edge(core::HalfedgeMesh::prev(ring[j]))] % 2 != 0) parity = -parity;
      // A ring is fixed when each of its faces has a constrained edge (rsp fixes theta there and leaves
      // such an odd cone unpinned, so its cut enters the problem). A pinned odd cone (v = 0) keeps the
      // corner numbering, as the prototype does (RspSolver.AgreesWithPrototypeOnSpherifiedCube).
      bool ring_fixed = !edge_constrained.empty();
      for (int j = 0; j < deg && ring_fixed; ++j) {
        const int f = ring[j] / 3;
        ring_fixed = edge_constrained[topo.edge(3 * f)] || edge_constrained[topo.edge(3 * f + 1)] ||
                     edge_constrained[topo.edge(3 * f + 2)];
      }
      if (!after_constraint.empty())
        start = canonical_corner(geom, ring, after_constraint);
      else if (parity < 0 && ring_fixed && canonical_cuts)
        start = canonical_corner(geom, ring, all);
    }
    for (int jj = 0; jj < deg; ++jj) {
      const int c = ring[(start + jj) % deg];
      ff.corner_sign[c] = static_cast<signed char>(acc);
      const int hin = core::HalfedgeMesh::prev(c);  // incoming halfedge k -> v, crossed to the next face
      if (topo.twin(hin) < 0) {
        closed = false;
        continue;
      }
      const int e = topo.edge(hin);
      if (ff.edge_jump[e] % 2 != 0) acc = -acc;
      // + if h0 lies in the face before the crossing (RSP_MATH 3.4).
      rotation += topo.edge_sign(hin) * ff.edge_omega0[e];
    }
    const bool boundary = topo.is_boundary_vertex(v);
    ff.vertex_odd_cone[v] = (closed && !boundary && acc < 0) ? 1 : 0;
    const double index = (geom.angle_defect[v] + rotation) / (2.0 * M_PI);
    ff.vertex_index[v] = snap_quarter(index, 1e-6);
    if (!boundary)
      RSP_ASSERT(ff.vertex_index[v] == std::round(4.0 * ff.vertex_index[v]) / 4.0,
                 "interior vertex " << v << " has non-quarter index " << index);
    if (ff.vertex_index[v] != 0.0) (boundary ? ff.boundary_cones : ff.cones).push_back(v);
  }

  ff.face_fixed.assign(nf, 0);
  if (!edge_constrained.empty()) {
    for (int e = 0; e < ne; ++e) {
      if (!edge_constrained[e]) continue;
      const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
      ff.face_fixed[core::HalfedgeMesh::face(h0)] = 1;
      if (h1 >= 0) ff.face_fixed[core::HalfedgeMesh::face(h1)] = 1;
    }
  }
  return ff;
}

}  // namespace rsp::stages
