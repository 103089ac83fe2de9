// Inverted quads on a feature-tagged grid line continued past the end of an input feature curve
// (MAMBO S26 at 4000 quads, session 6: the one quad left at scaled Jacobian -0.013). Stage
// features trims the sharp curve 799-57 at a cusp, so the grid line leaving the cone at mesh vertex
// 59 along the remaining stub keeps its feature tag one grid unit further, to a quad vertex in the
// middle of a face (1.28 from the nearest sharp edge). That vertex was treated as "fixed" (a curve
// vertex off every curve), so no repair could move it, and the two quads between it and the
// cusp, folded over the unmarked crease, stayed inverted. It is a surface vertex
// (surface_constraint.h) now: the one-vertex repair opens both quads.
// Fixture: tests/extract/data/s26_cusp_patch_*.obj (MAMBO, Apache-2.0): the quads within 4 rings
// of that vertex as extracted (before any repair) and the map's triangles around them with their
// feature edges.
#include <gtest/gtest.h>

#include <map>

#include "extract/relax_collapsed.h"
#include "extract/surface_constraint.h"
#include "extract/untangle_quads.h"
#include "tests/extract/patch_fixture.h"

namespace rsp::testing {
namespace {

TEST(UntangleCuspLine, S26VertexOnAContinuedFeatureLineIsASurfaceVertex) {
  const QuadPatch p = read_quad_patch("s26_cusp_patch");
  ASSERT_EQ(p.surface.num_faces(), 340);
  ASSERT_EQ(p.quads.num_quads(), 82);
  ASSERT_EQ(p.cones.size(), 2u);
  const PatchQuality q0 = patch_quality(p.quads);
  ASSERT_EQ(q0.inverted, 2);
  ASSERT_LT(q0.min_sj, -0.26);

  // The quad vertex both inverted quads share: two feature-tagged quad edges, but 1.28 away from
  // every sharp edge of the map.
  constexpr int kLine = 16;
  std::map<int, int> feature_degree;
  for (const auto& e : p.quads.feature_edges) ++feature_degree[e[0]], ++feature_degree[e[1]];
  ASSERT_EQ(feature_degree[kLine], 2);
  const Eigen::Vector3d x0 = p.quads.vertices.row(kLine).transpose();
  EXPECT_NEAR(patch_sharp_distance(p, x0), 1.28, 0.01);
  const extract::SurfaceConstraint sc(p.quads, p.surface, p.feature, p.cones);
  EXPECT_EQ(sc.kind(kLine), extract::SurfaceConstraint::free);

  extract::QuadMesh qm = p.quads;
  const auto u = extract::untangle_inverted_quads(qm, p.surface, p.feature, p.cones);
  const PatchQuality q = patch_quality(qm);
  EXPECT_EQ(u.inverted_before, 2);
  EXPECT_EQ(u.inverted_after, 0);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_NEAR(u.min_scaled_jacobian_after, q.min_sj, 1e-12);
  EXPECT_GT(q.min_sj, 0.19);
  EXPECT_LT(q.max_angle, 170.0);
  EXPECT_GT((qm.vertices.row(kLine).transpose() - x0).norm(), 0.1);
  // Nothing is left for the relaxation of collapsed quads.
  extract::QuadMesh relaxed = qm;
  EXPECT_EQ(extract::relax_collapsed_quads(relaxed, p.surface, p.feature, {}).seed_quads, 0);
  // Every vertex on the surface, the cones where they were, feature vertices on a sharp edge stay on one.
  for (int v = 0; v < qm.num_vertices(); ++v) {
    const Eigen::Vector3d x = qm.vertices.row(v).transpose(), s = p.quads.vertices.row(v).transpose();
    EXPECT_LT(patch_surface_distance(p, x), 1e-9) << "vertex " << v;
    if (p.quads.vertex_source[v] >= 0) {
      EXPECT_EQ((x - s).norm(), 0.0) << "cone " << v;
    }
    if (feature_degree[v] == 2 && patch_sharp_distance(p, s) < 1e-9) {
      EXPECT_LT(patch_sharp_distance(p, x), 1e-9) << "feature vertex " << v;
    }
  }
}

}  // namespace
}  // namespace rsp::testing
