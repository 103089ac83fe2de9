// Third auto remesh trigger of the features stage (FeaturesOptions::remesh_trigger_split_fraction, issue 8):
// parallel curves one triangle apart (MAMBO M8: 310 midpoint splits for 1110 constrained edges) are remeshed,
// and never below the input's density (remesh_split_min_face_ratio). A slab whose side walls are one
// triangle row tall is the model: every free edge of a wall joins the top and the bottom rim.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "tests/support/rsp_test_meshes.h"
#include "core/error.h"
#include "core/mesh.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

// Box [0, sx] x [0, sy] x [0, sz], each face a regular grid (n[i] cells along axis i), split along one
// diagonal per cell; outward orientation.
core::Mesh grid_box(const core::Vec3& size, const std::array<int, 3>& n) {
  rsp::test::VertexPool pool;  // vertices welded at 1e-9
  std::vector<core::Vec3>& pos = pool.x;
  auto vertex = [&](const core::Vec3& p) { return pool.id(p); };
  std::vector<std::array<int, 3>> tris;
  // Face: fixed axis k at side 0 / 1; the two other axes a, b with a x b along +k.
  for (int k = 0; k < 3; ++k)
    for (int side = 0; side < 2; ++side) {
      const int a = (k + 1) % 3, b = (k + 2) % 3;
      auto point = [&](int i, int j) {
        core::Vec3 p = core::Vec3::Zero();
        p[k] = side * size[k];
        p[a] = size[a] * i / n[a];
        p[b] = size[b] * j / n[b];
        return vertex(p);
      };
      for (int i = 0; i < n[a]; ++i)
        for (int j = 0; j < n[b]; ++j) {
          const int p00 = point(i, j), p10 = point(i + 1, j), p11 = point(i + 1, j + 1), p01 = point(i, j + 1);
          if (side == 1) {
            tris.push_back({p00, p10, p11});
            tris.push_back({p00, p11, p01});
          } else {
            tris.push_back({p00, p11, p10});
            tris.push_back({p00, p01, p11});
          }
        }
    }
  core::Mesh mesh;
  mesh.vertices.resize(int(pos.size()), 3);
  for (int v = 0; v < int(pos.size()); ++v) mesh.vertices.row(v) = pos[v].transpose();
  mesh.triangles.resize(int(tris.size()), 3);
  for (int t = 0; t < int(tris.size()); ++t)
    for (int c = 0; c < 3; ++c) mesh.triangles(t, c) = tris[t][c];
  return mesh;
}

// 4 x 4 x 0.75 slab, 16 x 16 cells on top and bottom, one row of 0.25 x 0.75 cells on the walls (smallest
// corner 18.4 deg: no slivers, no narrow converging strips).
core::Mesh one_row_slab() { return grid_box(core::Vec3(4.0, 4.0, 0.75), {16, 16, 1}); }

TEST(FeaturesSplitTrigger, OneRowSlabIsRemeshedAtTheInputDensity) {
  const core::Mesh slab = one_row_slab();
  ASSERT_EQ(slab.num_faces(), 2 * 2 * 16 * 16 + 4 * 2 * 16);  // 1152
  FeaturesOptions off;
  off.remesh = FeaturesRemesh::off;
  FeaturesReport ro;
  detect_features(slab, off, &ro);
  // Every wall edge but the rims joins the two rims: 4 walls x (15 vertical + 16 diagonal) edges.
  EXPECT_GE(ro.num_midpoint_splits, 4 * 31);
  EXPECT_EQ(ro.num_sharp_edges_kept, 8 * 16 + 4);
  EXPECT_FALSE(ro.remeshed);

  FeaturesOptions o;  // remesh = auto, the defaults
  o.remesh_faces = 500;  // below the input's 1152: the density floor must win
  FeaturesReport r;
  const FeatureMesh fm = detect_features(slab, o, &r);
  ASSERT_TRUE(r.remeshed);
  EXPECT_EQ(r.remesh_trigger, "midpoint_splits");
  EXPECT_EQ(r.trigger_midpoint_splits, ro.num_midpoint_splits);  // the refinement's count on the input
  EXPECT_EQ(r.trigger_constrained_edges, 8 * 16 + 4);
  // One wall diagonal per wall ends at a slab corner (the strips reach the corners).
  EXPECT_GE(r.trigger_corner_strip_edges, 4);
  EXPECT_GE(r.trigger_corner_strip_edges, o.remesh_trigger_split_corners);
  EXPECT_GT(r.num_remesh_faces, 0.9 * slab.num_faces());  // not coarsened to remesh_faces = 500
  // The remesher puts vertices between the rims: far fewer free edges join two curve vertices.
  EXPECT_LT(r.num_midpoint_splits, ro.num_midpoint_splits / 4);
  EXPECT_EQ(fm.num_curves, 12);
  EXPECT_EQ(int(fm.feature_corners.size()), 8);

  // Without the floor the target is remesh_faces.
  FeaturesOptions coarse = o;
  coarse.remesh_split_min_face_ratio = 0.0;
  FeaturesReport rc;
  detect_features(slab, coarse, &rc);
  ASSERT_TRUE(rc.remeshed);
  EXPECT_LT(rc.num_remesh_faces, 0.7 * slab.num_faces());
  // A ratio of 2 doubles the target.
  FeaturesOptions dense = o;
  dense.remesh_split_min_face_ratio = 2.0;
  FeaturesReport rd;
  detect_features(slab, dense, &rd);
  ASSERT_TRUE(rd.remeshed);
  EXPECT_GT(rd.num_remesh_faces, 1.6 * r.num_remesh_faces);
}

TEST(FeaturesSplitTrigger, ThickBoxAndDisabledTriggerAreLeftAlone) {
  // Walls of 12 rows: no free edge joins the two rims; the same mesh as remesh = off.
  const core::Mesh box = grid_box(core::Vec3(4.0, 4.0, 3.0), {16, 16, 12});
  FeaturesOptions automatic, off;
  off.remesh = FeaturesRemesh::off;
  FeaturesReport ra, ro;
  const FeatureMesh a = detect_features(box, automatic, &ra), b = detect_features(box, off, &ro);
  EXPECT_FALSE(ra.remeshed);
  EXPECT_LE(ra.trigger_midpoint_splits, automatic.remesh_trigger_split_fraction * ra.trigger_constrained_edges);
  EXPECT_TRUE(a.mesh.triangles == b.mesh.triangles);
  EXPECT_TRUE(a.mesh.vertices == b.mesh.vertices);
  // The slab with the trigger off (0): not remeshed, the refinement splits every wall edge as before.
  FeaturesOptions disabled;
  disabled.remesh_trigger_split_fraction = 0.0;
  FeaturesReport rd;
  detect_features(one_row_slab(), disabled, &rd);
  EXPECT_FALSE(rd.remeshed);
  EXPECT_GE(rd.num_midpoint_splits, 4 * 31);
  // Strips that do not reach enough feature corners (MAMBO M9's parallel fillet strips): not remeshed.
  FeaturesOptions few_corners;
  few_corners.remesh_trigger_split_corners = 1000;
  FeaturesReport rf;
  const FeatureMesh f = detect_features(one_row_slab(), few_corners, &rf);
  EXPECT_FALSE(rf.remeshed);
  EXPECT_GT(rf.trigger_midpoint_splits, few_corners.remesh_trigger_split_fraction * rf.trigger_constrained_edges);
  EXPECT_LT(rf.trigger_corner_strip_edges, 1000);
  EXPECT_EQ(f.mesh.num_faces(), rd.num_output_faces);
}

TEST(FeaturesSplitTrigger, NegativeOptionIsAConfigError) {
  const core::Mesh slab = one_row_slab();
  const char* names[] = {"remesh_trigger_split_fraction", "remesh_split_min_face_ratio", "remesh_trigger_split_corners"};
  for (int which = 0; which < 3; ++which) {
    FeaturesOptions o;
    if (which == 0) o.remesh_trigger_split_fraction = -0.5;
    if (which == 1) o.remesh_split_min_face_ratio = -0.5;
    if (which == 2) o.remesh_trigger_split_corners = -1;
    try {
      detect_features(slab, o);
      FAIL() << "no error for option " << which;
    } catch (const core::Error& e) {
      EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
      EXPECT_NE(std::string(e.what()).find(names[which]), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace rsp::stages
