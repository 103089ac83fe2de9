// Sliver quads the map produces between two cones next to a feature curve (MAMBO S5 at 4000 quads,
// session 6: corner angles 175.7 / 7.3 / 19.7 / 157.3 deg, scaled Jacobian 0.075): two -1/4 cones
// about 0.5 from a feature curve and 8 apart along it span one cell whose other two corners sit on
// the curve. It is valid, so neither the one-vertex repair (inverted quads only) nor the relaxation
// at its old threshold (0.05) touched it; the relaxation seeds quads below sin 10 deg now
// (relax_collapsed.h, pass 2) and slides the curve vertices along the curve and the cones on their
// flat face.
// Fixture: tests/extract/data/s5_sliver_patch_*.obj (MAMBO, Apache-2.0): the quads within 3 rings
// of the sliver as extracted and the map's triangles around them with their feature edges.
#include <gtest/gtest.h>

#include <map>

#include "extract/relax_collapsed.h"
#include "extract/surface_constraint.h"
#include "extract/untangle_quads.h"
#include "tests/extract/patch_fixture.h"

namespace rsp::testing {
namespace {

TEST(RelaxSliver, S5SliverBetweenConesNextToAFeatureCurveOpens) {
  const QuadPatch p = read_quad_patch("s5_sliver_patch");
  ASSERT_EQ(p.surface.num_faces(), 895);
  ASSERT_EQ(p.quads.num_quads(), 44);
  ASSERT_EQ(p.cones.size(), 4u);
  const PatchQuality q0 = patch_quality(p.quads);
  ASSERT_EQ(q0.inverted, 0);
  ASSERT_NEAR(q0.min_sj, 0.0753, 1e-3);
  ASSERT_NEAR(q0.max_angle, 175.7, 0.1);

  // The old threshold does not see it; nothing is inverted for the one-vertex repair either.
  extract::QuadMesh old = p.quads;
  extract::RelaxOptions old_options;
  old_options.threshold = 0.05;
  EXPECT_EQ(extract::relax_collapsed_quads(old, p.surface, p.feature, p.cones_on_sharp_edges, old_options).seed_quads, 0);
  EXPECT_EQ(extract::untangle_inverted_quads(old, p.surface, p.feature, p.cones).vertices_moved, 0);
  EXPECT_EQ((old.vertices - p.quads.vertices).norm(), 0.0);

  // As extract calls it: cones off the feature curves may move (relax_collapsed.h).
  extract::QuadMesh qm = p.quads;
  const auto r = extract::relax_collapsed_quads(qm, p.surface, p.feature, p.cones_on_sharp_edges);
  const PatchQuality q = patch_quality(qm);
  EXPECT_EQ(r.seed_quads, 1);
  EXPECT_GE(r.rings, 1);
  EXPECT_EQ(q.inverted, 0);
  EXPECT_NEAR(r.min_scaled_jacobian_after, q.min_sj, 1e-12);
  EXPECT_GT(q.min_sj, 0.85);
  EXPECT_LT(q.max_angle, 125.0);
  EXPECT_LT(q.deviation_sum, 0.8 * q0.deviation_sum);
  // On the surface; quad vertices with two feature edges that were on a sharp edge stay on one.
  std::map<int, int> feature_degree;
  for (const auto& e : p.quads.feature_edges) ++feature_degree[e[0]], ++feature_degree[e[1]];
  for (int v = 0; v < qm.num_vertices(); ++v) {
    const Eigen::Vector3d x = qm.vertices.row(v).transpose(), s = p.quads.vertices.row(v).transpose();
    EXPECT_LT(patch_surface_distance(p, x), 1e-9) << "vertex " << v << " was at " << patch_surface_distance(p, s) << " moved " << (x - s).norm();
    if (feature_degree[v] == 2 && patch_sharp_distance(p, s) < 1e-9) {
      EXPECT_LT(patch_sharp_distance(p, x), 1e-9) << "feature vertex " << v;
    }
  }
}

}  // namespace
}  // namespace rsp::testing
