// Folds in the ring of a cone (issue 6): no chart exists around a cone, so a fold region that
// contains one is cut into sectors (extract/fold_repair.h). Synthetic case: the cube IGM, whose 8
// corners are valence-3 cones, with one ring vertex of a corner pushed across the cone in uv.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/halfedge.h"
#include "extract/extract_quads.h"
#include "tests/extract/extract_test_util.h"
#include "tests/support/igm_generators.h"

namespace rsp::testing {
namespace {

using extract::extract_quad_mesh;
using extract::ExtractOptions;

struct ConeFold {
  quantize::IntegerGridMap igm;
  int cone = -1;
  std::vector<int> pushed;
};

// Moves vertex w by push times its uv offset to vertex c (a ring neighbour), in w's first chart.
void push_towards(quantize::IntegerGridMap& igm, const core::HalfedgeMesh& topo, int w, int c, double push) {
  const int h0 = topo.vertex_corners(w)[0];
  const int f0 = core::HalfedgeMesh::face(h0);
  Eigen::Vector2d to_c = Eigen::Vector2d::Zero();
  for (int k = 0; k < 3; ++k)
    if (igm.mesh.triangles(f0, k) == c) to_c = igm.corner_uv[3 * f0 + k] - igm.corner_uv[h0];
  ASSERT_FALSE(to_c.isZero()) << "the cone is not in the first face of the pushed vertex";
  move_vertex_uv(igm, w, push * to_c.x(), push * to_c.y());
}

// Cube [-1,1]^3, 6 x 6 mesh cells per side, uv [0,3]^2 per side: grid points on the even mesh
// vertices. The ring vertex of corner (-1,-1,-1) on a side's diagonal is pushed by `push` (uv of
// its first ring corner) towards and past the cone; with `all_sides` on each of the 3 sides.
ConeFold make_cone_fold(double push, bool features, bool all_sides) {
  ConeFold c;
  c.igm = make_cube_igm(6, 3);
  if (!features) std::fill(c.igm.edge_feature.begin(), c.igm.edge_feature.end(), 0);
  const auto& X = c.igm.mesh.vertices;
  for (int v = 0; v < X.rows(); ++v)
    if ((X.row(v).array() < -1 + 1e-12).all()) c.cone = v;
  const core::HalfedgeMesh topo(c.igm.mesh.triangles, c.igm.mesh.num_vertices());
  for (int h : topo.vertex_corners(c.cone)) {
    const int w = topo.to(h);
    const Eigen::Vector3d p = X.row(w).transpose();
    const int on_side = (p.array().abs() > 1 - 1e-12).count();
    if (on_side == 1) c.pushed.push_back(w);  // inside a cube side, diagonal to the corner
  }
  if (!all_sides) c.pushed.resize(1);
  for (int w : c.pushed) push_towards(c.igm, topo, w, c.cone, push);
  return c;
}

// Runs the checks shared by the cases; returns the repair report.
extract::ExtractReport check_cone_fold(double push, bool features, bool all_sides) {
  const ConeFold ref = make_cone_fold(0.0, features, all_sides);
  const auto r0 = extract_quad_mesh(ref.igm);
  EXPECT_EQ(r0.mesh.num_quads(), 54);
  const ConeFold c = make_cone_fold(push, features, all_sides);
  EXPECT_GE(c.cone, 0);
  EXPECT_EQ(c.pushed.size(), all_sides ? 3u : 1u);
  ExtractOptions no_repair;
  no_repair.repair_folds = false;
  EXPECT_THROW(extract_quad_mesh(c.igm, no_repair), core::Error) << "the fold touches the cone's grid point";
  const auto r = extract_quad_mesh(c.igm);
  EXPECT_GE(r.report.num_fold_regions_repaired, 1);
  EXPECT_EQ(r.report.num_faces_negative, 0) << "the census is that of the repaired map";
  EXPECT_EQ(r.mesh.num_quads(), 54);
  const auto check = extract::check_quad_mesh(r.mesh);
  EXPECT_TRUE(check.is_valid_quad_mesh()) << check.summary();
  EXPECT_EQ(check.euler_characteristic, 2);
  EXPECT_EQ(valence_histogram(check, false), (std::map<int, int>{{3, 8}, {4, 48}}));
  EXPECT_EQ(r.report.cone_valence_mismatches, 0);
  // All grid points are mesh vertices of the input, so the quads are exactly the cube's.
  EXPECT_EQ(canonical_quads(r.mesh), canonical_quads(r0.mesh));
  // Feature edges of the map stay chains of quad edges: 12 cube edges x 3 quad edges.
  if (features) {
    EXPECT_EQ(r.mesh.feature_edges.size(), 36u);
  }
  // The strict check reports the fold.
  ExtractOptions strict;
  strict.allow_folds = false;
  try {
    extract_quad_mesh(c.igm, strict);
    ADD_FAILURE() << "strict mode accepted a fold";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("uv triangles are negatively oriented"), std::string::npos) << e.what();
  }
  return r.report;
}

TEST(ExtractConeFold, FoldInTheRingOfAConeIsRepairedInOneChart) {
  // One pushed vertex, no features: the cone's star minus one face is a chart (no sectors needed).
  for (double push : {1.3, 2.0}) EXPECT_FALSE(check_cone_fold(push, false, false).fold_repair_sectors);
}

TEST(ExtractConeFold, FoldAtAConeOnFeaturesIsRepairedSectorBySector) {
  // The cube corner is also a feature corner: the fold region is split along the features.
  for (double push : {1.3, 2.0}) EXPECT_TRUE(check_cone_fold(push, true, false).fold_repair_sectors);
}

TEST(ExtractConeFold, FoldsAllAroundAConeAreRepairedSectorBySector) {
  // A fold on each of the cone's three sides: the region wraps around the cone, no single chart
  // exists, so it is cut into sectors at the cone.
  for (double push : {1.3, 2.0}) EXPECT_TRUE(check_cone_fold(push, false, true).fold_repair_sectors);
}

}  // namespace
}  // namespace rsp::testing
