// Triangle shapes after the constraint refinement (stages/features/feature_refine.h, issue 8). The
// authors' barycentre split of a triangle with two constrained edges at a narrow apex leaves a cap
// between the barycentre and the apex (MAMBO M4's lens tips: 154 / 21 / 4.7 deg; S22 face 15198:
// 164.8 / 7.4 / 7.8 deg), whose free vertices held the worst rows of the rsp solve. Tested: splitting
// the free edge instead (features.refine_barycentre_min_apex_deg, off by default) and the flips that
// raise the minimum angle next to new vertices (feature_refine_flips.h, on by default), each with the
// refinement's guarantees.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "core/halfedge.h"
#include "core/mesh.h"
#include "stages/features/feature_refine.h"
#include "stages/features/feature_refine_flips.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

using Pair = std::pair<int, int>;

core::Mesh make_mesh(const std::vector<core::Vec3>& pos, const std::vector<std::array<int, 3>>& tris) {
  core::Mesh m;
  m.vertices.resize(static_cast<int>(pos.size()), 3);
  for (int v = 0; v < static_cast<int>(pos.size()); ++v) m.vertices.row(v) = pos[v].transpose();
  m.triangles.resize(static_cast<int>(tris.size()), 3);
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) m.triangles(f, c) = tris[f][c];
  return m;
}

double corner_deg(const core::Mesh& m, int a, int b, int c) {
  const core::Vec3 u = (m.vertices.row(b) - m.vertices.row(a)).transpose(), w = (m.vertices.row(c) - m.vertices.row(a)).transpose();
  return std::atan2(u.cross(w).norm(), u.dot(w)) * 180.0 / M_PI;
}

struct Shape {
  double max_angle = 0.0;    // over faces with a vertex >= first_new (degrees)
  double min_angle = 180.0;  // idem
};

Shape shape(const core::Mesh& m, int first_new) {
  Shape s;
  for (int f = 0; f < m.num_faces(); ++f) {
    const int t[3] = {m.triangles(f, 0), m.triangles(f, 1), m.triangles(f, 2)};
    if (std::max({t[0], t[1], t[2]}) < first_new) continue;
    for (int c = 0; c < 3; ++c) {
      const double a = corner_deg(m, t[c], t[(c + 1) % 3], t[(c + 2) % 3]);
      s.max_angle = std::max(s.max_angle, a);
      s.min_angle = std::min(s.min_angle, a);
    }
  }
  return s;
}

double max_angle_at(const core::Mesh& m, int v) {  // widest angle of the faces around v (degrees)
  double out = 0.0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const int t[3] = {m.triangles(f, 0), m.triangles(f, 1), m.triangles(f, 2)};
    if (t[0] != v && t[1] != v && t[2] != v) continue;
    for (int c = 0; c < 3; ++c) out = std::max(out, corner_deg(m, t[c], t[(c + 1) % 3], t[(c + 2) % 3]));
  }
  return out;
}

// The refinement's guarantees: no face with two constrained edges, no free edge joining two curve
// vertices, every sector narrower than 45 deg has >= 4 faces; plus same area and Euler characteristic.
void expect_guarantees(const core::Mesh& input, const core::Mesh& out, const std::vector<Pair>& constrained) {
  const core::HalfedgeMesh topo(out.triangles, out.num_vertices());
  auto is_c = [&](int a, int b) {
    return std::binary_search(constrained.begin(), constrained.end(), a < b ? Pair(a, b) : Pair(b, a));
  };
  std::vector<char> on_curve(out.num_vertices(), 0);
  for (const Pair& p : constrained) on_curve[p.first] = on_curve[p.second] = 1;
  for (int f = 0; f < topo.num_faces(); ++f) {
    int count = 0;
    for (int c = 0; c < 3; ++c) count += is_c(topo.from(3 * f + c), topo.to(3 * f + c));
    EXPECT_LE(count, 1) << "face " << f;
  }
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    EXPECT_FALSE(!is_c(a, b) && on_curve[a] && on_curve[b]) << "free edge " << a << "-" << b;
  }
  for (int v = 0; v < topo.num_vertices(); ++v) {
    if (!on_curve[v]) continue;
    const std::vector<int> ring = topo.vertex_corners(v);
    const int n = static_cast<int>(ring.size());
    int start = -1;
    for (int k = 0; k < n && start < 0; ++k)
      if (is_c(topo.from(ring[k]), topo.to(ring[k]))) start = k;
    if (start < 0 || topo.is_boundary_vertex(v)) continue;
    double angle = 0.0;
    int faces = 0;
    for (int k = 0; k < n; ++k) {
      const int h = ring[(start + k) % n];
      angle += corner_deg(out, v, topo.to(h), topo.opposite_vertex(h));
      ++faces;
      const int h_in = core::HalfedgeMesh::prev(h);  // incoming edge of this corner: the next ccw edge
      if (is_c(topo.from(h_in), topo.to(h_in))) {
        if (angle < 45.0) {
          EXPECT_GE(faces, 4) << "sector of " << angle << " deg at v" << v;
        }
        angle = 0.0, faces = 0;
      }
    }
  }
  double area_in = 0.0, area_out = 0.0;
  for (const core::Mesh* m : {&input, &out})
    for (int f = 0; f < m->num_faces(); ++f) {
      const core::Vec3 a = m->vertices.row(m->triangles(f, 0)).transpose(), b = m->vertices.row(m->triangles(f, 1)).transpose(),
                       c = m->vertices.row(m->triangles(f, 2)).transpose();
      (m == &input ? area_in : area_out) += 0.5 * (b - a).cross(c - a).norm();
    }
  EXPECT_NEAR(area_out, area_in, 1e-12 * area_in);
  const core::HalfedgeMesh in_topo(input.triangles, input.num_vertices());
  EXPECT_EQ(topo.euler_characteristic(), in_topo.euler_characteristic());
}

// A lens tip like M4's v25: vertex 0 at the origin, feature rays at +-11.5 deg (a 23 deg sector with
// one triangle, which therefore has two constrained edges), continued to a second ring; the other rays
// at 60, 120, ..., 300 deg are free.
struct Tip {
  core::Mesh mesh;
  std::vector<Pair> constrained;
};

Tip lens_tip() {
  const std::vector<double> angles = {-11.5, 11.5, 60.0, 120.0, 180.0, 240.0, 300.0};
  const int n = static_cast<int>(angles.size());
  std::vector<core::Vec3> pos = {core::Vec3::Zero()};
  for (int r = 1; r <= 2; ++r)
    for (double a : angles) pos.push_back(r * core::Vec3(std::cos(a * M_PI / 180.0), std::sin(a * M_PI / 180.0), 0.0));
  std::vector<std::array<int, 3>> tris;
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n, a = 1 + k, b = 1 + k1, A = 1 + n + k, B = 1 + n + k1;
    tris.push_back({0, a, b});
    tris.push_back({a, A, B});
    tris.push_back({a, B, b});
  }
  Tip t;
  t.mesh = make_mesh(pos, tris);
  t.constrained = {{0, 1}, {0, 2}, {1, 1 + n}, {2, 2 + n}};
  std::sort(t.constrained.begin(), t.constrained.end());
  return t;
}

TEST(FeatureRefineShape, NarrowApexTriangleIsSplitOnItsFreeEdgeWithoutCaps) {
  const Tip tip = lens_tip();
  RefineOptions authors;  // barycentre at every apex, no flips
  authors.flip_slivers = false;
  RefineOptions apex = authors;  // features.refine_barycentre_min_apex_deg = 45: the free edge is split instead
  apex.barycentre_min_apex_deg = 45.0;
  RefineOptions both = apex;
  both.flip_slivers = true;
  const RefineResult r_authors = refine_for_constraints(tip.mesh, tip.constrained, authors);
  const RefineResult r_apex = refine_for_constraints(tip.mesh, tip.constrained, apex);
  const RefineResult r_both = refine_for_constraints(tip.mesh, tip.constrained, both);
  const RefineResult r_default = refine_for_constraints(tip.mesh, tip.constrained, RefineOptions{});
  const int nv = tip.mesh.num_vertices();
  const Shape s_authors = shape(r_authors.mesh, nv), s_apex = shape(r_apex.mesh, nv), s_both = shape(r_both.mesh, nv),
              s_default = shape(r_default.mesh, nv);
  std::printf("  lens tip angles at new vertices (min..max deg): authors' rule %.1f..%.1f (%d barycentre splits), apex rule "
              "%.1f..%.1f (%d), apex rule + flips %.1f..%.1f (%d flips), default (authors' rule, no flips) %.1f..%.1f (%d flips)\n",
              s_authors.min_angle, s_authors.max_angle, r_authors.barycentre_splits, s_apex.min_angle, s_apex.max_angle,
              r_apex.barycentre_splits, s_both.min_angle, s_both.max_angle, r_both.sliver_flips, s_default.min_angle,
              s_default.max_angle, r_default.sliver_flips);
  EXPECT_EQ(r_authors.barycentre_splits, 1);
  EXPECT_EQ(r_apex.barycentre_splits, 0);
  // At the tip (vertex 0): the barycentre leaves caps of 155.6 deg, the free-edge split none above 140.
  const double tip_authors = max_angle_at(r_authors.mesh, 0), tip_apex = max_angle_at(r_apex.mesh, 0);
  std::printf("  widest angle of a face at the tip: authors' rule %.1f deg, apex rule %.1f deg\n", tip_authors, tip_apex);
  EXPECT_GT(tip_authors, 150.0);
  EXPECT_LT(tip_apex, 140.0);
  // Elsewhere pass 2 splits two edges of the triangle (1, 9, 2) (a 160 deg cap at the midpoints near
  // vertex 9); with the apex rule the flips turn it into 148.6 deg.
  EXPECT_LT(s_both.max_angle, 150.0);
  EXPECT_LE(s_default.max_angle, s_authors.max_angle);
  // The tip's 23 deg sector needs 4 faces whichever rule, so its corners are about 23 / 4 deg.
  EXPECT_GT(s_apex.min_angle, 23.0 / 4.0 - 1.0);
  for (const RefineResult* r : {&r_authors, &r_apex, &r_both, &r_default}) expect_guarantees(tip.mesh, r->mesh, tip.constrained);
}

TEST(FeatureRefineShape, WideApexKeepsTheBarycentreSplit) {
  // make_cube(1)-like: each square face is two triangles with two sharp edges at a 90 deg apex. The
  // default keeps the authors' barycentre split there (apex >= 45 deg: the barycentre's triangles stay
  // below 117 deg after pass 2); with the threshold above 90 deg the diagonal is split instead, which
  // already leaves one constrained edge per face (right isosceles quarters of each square).
  const std::vector<core::Vec3> pos = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const std::vector<std::array<int, 3>> tris = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                                {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  const core::Mesh cube = make_mesh(pos, tris);
  FeaturesReport rep;
  const FeatureMesh fm_default = detect_features(cube, {}, &rep);
  EXPECT_EQ(rep.num_barycentre_splits, 12);
  EXPECT_EQ(rep.num_midpoint_splits, 6);
  EXPECT_LT(shape(fm_default.mesh, 8).max_angle, 117.0);
  FeaturesOptions no_barycentre;
  no_barycentre.refine_barycentre_min_apex_deg = 91.0;
  const FeatureMesh fm = detect_features(cube, no_barycentre, &rep);
  EXPECT_EQ(rep.num_barycentre_splits, 0);
  EXPECT_EQ(rep.num_midpoint_splits, 6);
  EXPECT_EQ(rep.num_output_faces, 24);
  std::vector<Pair> constrained;
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  for (int e = 0; e < topo.num_edges(); ++e)
    if (fm.edge_constrained[e]) {
      const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
      constrained.push_back(a < b ? Pair(a, b) : Pair(b, a));
    }
  std::sort(constrained.begin(), constrained.end());
  EXPECT_EQ(constrained.size(), 12u);
  expect_guarantees(cube, fm.mesh, constrained);
  EXPECT_NEAR(shape(fm.mesh, 8).max_angle, 90.0, 1e-9);
}

// A cap (1, 0.1) over the edge 0-1 from (0, 0) to (2, 0) (168.6 deg at the cap vertex 7), the vertex 2
// at (1, -1, o2_height) below, in a square ring; only vertex 7 counts as made by the refinement.
struct CapMesh {
  std::vector<core::Vec3> pos;
  std::vector<std::array<int, 3>> tris;
};

CapMesh cap_mesh(double o2_height = 0.0) {
  CapMesh c;
  c.pos = {{0, 0, 0}, {2, 0, 0}, {1, -1, o2_height}, {-1, -2, 0}, {3, -2, 0}, {3, 2, 0}, {-1, 2, 0}, {1, 0.1, 0}};
  c.tris = {{0, 1, 7}, {1, 0, 2}, {3, 4, 2}, {4, 1, 2}, {4, 5, 1}, {5, 7, 1}, {5, 6, 7}, {6, 0, 7}, {6, 3, 0}, {3, 2, 0}};
  return c;
}

bool has_edge(const std::vector<std::array<int, 3>>& tris, int a, int b) {
  for (const auto& t : tris)
    for (int c = 0; c < 3; ++c)
      if ((t[c] == a && t[(c + 1) % 3] == b) || (t[c] == b && t[(c + 1) % 3] == a)) return true;
  return false;
}

double min_angle_at(const core::Mesh& m, int v) {  // smallest angle of the faces around v (degrees)
  double out = 180.0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const int t[3] = {m.triangles(f, 0), m.triangles(f, 1), m.triangles(f, 2)};
    if (t[0] != v && t[1] != v && t[2] != v) continue;
    for (int c = 0; c < 3; ++c) out = std::min(out, corner_deg(m, t[c], t[(c + 1) % 3], t[(c + 2) % 3]));
  }
  return out;
}

TEST(FeatureRefineFlips, CapNextToANewVertexIsFlipped) {
  CapMesh c = cap_mesh();
  const double before = min_angle_at(make_mesh(c.pos, c.tris), 7);
  const int flips = flip_refined_slivers(c.tris, c.pos, {}, 7);
  const core::Mesh m = make_mesh(c.pos, c.tris);
  std::printf("  cap: %d flips, min angle at the new vertex %.2f -> %.2f deg, max %.1f deg\n", flips, before,
              min_angle_at(m, 7), shape(m, 7).max_angle);
  EXPECT_GE(flips, 1);
  EXPECT_FALSE(has_edge(c.tris, 0, 1));
  EXPECT_TRUE(has_edge(c.tris, 7, 2));
  EXPECT_NEAR(before, std::atan(0.1) * 180.0 / M_PI, 1e-9);
  EXPECT_GT(min_angle_at(m, 7), 3.0 * before);
  EXPECT_LT(shape(m, 7).max_angle, 150.0);
  expect_guarantees(make_mesh(cap_mesh().pos, cap_mesh().tris), m, {});
  // Only quads touching a vertex >= first_new_vertex are flipped.
  CapMesh old_only = cap_mesh();
  EXPECT_EQ(flip_refined_slivers(old_only.tris, old_only.pos, {}, 8), 0);
}

TEST(FeatureRefineFlips, FlipsKeepTheRefinementGuarantees) {
  // Whether the cap's edge 0-1 is flipped (to 7-2) under constraints: sorted (min, max) pairs.
  auto flipped = [&](const std::vector<Pair>& constrained, double height = 0.0, double max_dihedral = 1.0) {
    CapMesh c = cap_mesh(height);
    RefineFlipOptions o;
    o.max_dihedral_deg = max_dihedral;
    flip_refined_slivers(c.tris, c.pos, constrained, 7, o);
    return has_edge(c.tris, 7, 2);
  };
  EXPECT_TRUE(flipped({}));
  EXPECT_FALSE(flipped({{0, 1}}));          // a constrained edge is never flipped
  EXPECT_FALSE(flipped({{0, 2}, {0, 7}}));  // the new face (7, 0, 2) would have two constrained edges
  EXPECT_FALSE(flipped({{0, 7}, {1, 2}}));  // the new edge 7-2 would join two curve vertices
  EXPECT_TRUE(flipped({{0, 7}}));           // one constrained edge per new face is fine
  EXPECT_FALSE(flipped({}, 0.05));          // 2.9 deg from coplanar (limit 1 deg)
  EXPECT_TRUE(flipped({}, 0.05, 5.0));
  // below_angle_deg: only quads with an angle below it (the cap's smallest is 5.71 deg).
  for (const double below : {5.0, 6.0}) {
    CapMesh c = cap_mesh();
    RefineFlipOptions o;
    o.below_angle_deg = below;
    const int flips = flip_refined_slivers(c.tris, c.pos, {}, 7, o);
    EXPECT_EQ(flips > 0, below > 5.71) << below;
    EXPECT_EQ(has_edge(c.tris, 7, 2), below > 5.71) << below;
  }
}

TEST(FeatureRefineFlips, NarrowSectorKeepsFourFaces) {
  // Curve vertex 0 with constrained edges to 1 (0 deg) and 5 (30 deg); four faces between them, fanned
  // over vertices 2, 3, 4 at 7.5 deg steps (radius 1, vertex 3 at radius 3), so the faces (0, 2, 3) and
  // (0, 3, 4) have 3.7 deg corners at 3 and a flip of 0-3 would raise that to 7.4 deg, leaving three
  // faces in the sector. Vertex 6 closes the ring on the other side.
  std::vector<core::Vec3> pos;
  pos.push_back(core::Vec3::Zero());
  for (int k = 0; k <= 4; ++k) {
    const double a = 7.5 * k * M_PI / 180.0, r = k == 2 ? 3.0 : 1.0;
    pos.push_back(r * core::Vec3(std::cos(a), std::sin(a), 0.0));
  }
  pos.push_back(core::Vec3(-1, 0.2, 0));
  const std::vector<std::array<int, 3>> base = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 1}};
  const std::vector<Pair> constrained = {{0, 1}, {0, 5}};
  std::vector<std::array<int, 3>> tris = base;
  EXPECT_EQ(flip_refined_slivers(tris, pos, constrained, 3), 0);  // vertices >= 3 count as new
  // With a wedge angle of 20 deg the 30 deg sector is not narrow: three faces are enough, the flip is taken.
  RefineFlipOptions wide;
  wide.wedge_angle_deg = 20.0;
  tris = base;
  EXPECT_EQ(flip_refined_slivers(tris, pos, constrained, 3, wide), 1);
  EXPECT_TRUE(has_edge(tris, 2, 4));
  EXPECT_FALSE(has_edge(tris, 0, 3));
}

}  // namespace
}  // namespace rsp::stages
