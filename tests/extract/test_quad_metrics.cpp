// Quad metrics with analytically known values, and the quad mesh writers.
#include <gtest/gtest.h>

#include <cmath>

#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "extract/extract_quads.h"
#include "extract/quad_metrics.h"
#include "tests/support/igm_generators.h"

namespace rsp::testing {
namespace {

using extract::compute_quad_metrics;
using extract::QuadMesh;

// n x n quads on [0,1]^2 with vertex (i, j) at (i/n + shear * j/n, j/n, z).
QuadMesh quad_grid(int n, double shear = 0.0, double z = 0.0) {
  QuadMesh m;
  m.vertices.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.vertices.row(j * (n + 1) + i) = Eigen::RowVector3d(double(i) / n + shear * j / n, double(j) / n, z);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      m.quads.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  return m;
}

TEST(QuadMetrics, PerfectGridHasZeroAngleDeviationAndDistance) {
  const auto input = core::make_grid(6, 6);
  const auto m = compute_quad_metrics(quad_grid(6), input, {}, {36});
  EXPECT_EQ(m.num_faces, 36);
  EXPECT_DOUBLE_EQ(m.face_count_ratio, 1.0);
  EXPECT_DOUBLE_EQ(m.quad_fraction, 1.0);
  EXPECT_NEAR(m.angle_deviation_max, 0.0, 1e-9);
  EXPECT_NEAR(m.angle_deviation_median, 0.0, 1e-9);
  EXPECT_EQ(m.angle_deviation_histogram.size(), 18u);
  EXPECT_EQ(m.angle_deviation_histogram[0], 36);
  EXPECT_NEAR(m.scaled_jacobian_min, 1.0, 1e-12);
  EXPECT_NEAR(m.scaled_jacobian_mean, 1.0, 1e-12);
  EXPECT_LT(m.hausdorff, 1e-12);  // the quad mesh covers exactly the input surface
  EXPECT_LT(m.mean_distance, 1e-12);
  EXPECT_EQ(m.interior_irregular, 0);
  EXPECT_EQ(m.interior_vertices, 25);
  EXPECT_EQ(m.boundary_vertices, 24);
  EXPECT_EQ(m.boundary_irregular, 4);  // the corners (valence 2)
  EXPECT_EQ(m.euler_input, 1);
  EXPECT_EQ(m.euler_output, 1);
  EXPECT_EQ(m.boundary_loops_input, 1);
  EXPECT_EQ(m.boundary_loops_output, 1);
  EXPECT_NEAR(m.bbox_diagonal, std::sqrt(2.0), 1e-15);
}

TEST(QuadMetrics, ShearedGridDeviatesByTheShearAngle) {
  const double shear = 0.3, expected = std::atan(shear) * 180.0 / M_PI;  // 16.699 deg
  const auto m = compute_quad_metrics(quad_grid(5, shear), core::make_grid(5, 5), {}, {});
  EXPECT_NEAR(m.angle_deviation_median, expected, 1e-9);
  EXPECT_NEAR(m.angle_deviation_mean, expected, 1e-9);
  EXPECT_NEAR(m.angle_deviation_p95, expected, 1e-9);
  EXPECT_NEAR(m.angle_deviation_max, expected, 1e-9);
  EXPECT_EQ(m.angle_deviation_histogram[3], 25);  // 15..20 deg
  EXPECT_NEAR(m.scaled_jacobian_min, 1.0 / std::sqrt(1.0 + shear * shear), 1e-12);
}

TEST(QuadMetrics, OffsetSurfaceDistanceIsTheOffset) {
  const auto m = compute_quad_metrics(quad_grid(4, 0.0, 0.01), core::make_grid(4, 4), {}, {});
  EXPECT_NEAR(m.hausdorff, 0.01 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.hausdorff_quad_to_input, 0.01 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.hausdorff_input_to_quad, 0.01 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.mean_distance, 0.01 / std::sqrt(2.0), 1e-12);
}

TEST(QuadMetrics, FeatureCoverageOfExtractedMeshes) {
  for (int scale : {4, 3}) {
    auto igm = make_planar_grid_igm(8, scale, 0.0);
    core::HalfedgeMesh topo(igm.mesh.triangles, igm.mesh.num_vertices());
    for (int e = 0; e < topo.num_edges(); ++e) {
      const int h = topo.edge_h0(e);
      if (std::abs(igm.mesh.vertices(topo.from(h), 0) - 0.5) < 1e-12 &&
          std::abs(igm.mesh.vertices(topo.to(h), 0) - 0.5) < 1e-12)
        igm.edge_feature[e] = 1;
    }
    const auto r = extract::extract_quad_mesh(igm);
    const auto m = compute_quad_metrics(r.mesh, igm.mesh, igm.edge_feature, {});
    EXPECT_NEAR(m.feature_length, 5.0, 1e-12);  // boundary 4 + the line x = 0.5
    // scale 4: x = 0.5 is the iso-line u = 2; scale 3: u = 1.5 is no grid line (only the boundary).
    // (scale 3 also counts the ~6 tolerance-wide stretches where x = 0.5 meets or ends at quad edges.)
    if (scale == 4) {
      EXPECT_NEAR(m.feature_coverage, 1.0, 1e-12);
    }
    if (scale == 3) {
      EXPECT_NEAR(m.feature_coverage, 0.8, 0.005);
    }
  }
}

TEST(QuadMetrics, CubeAndTorusTopologyAndIrregularVertices) {
  const auto cube = make_cube_igm(3, 3);
  const auto rc = extract::extract_quad_mesh(cube);
  const auto mc = compute_quad_metrics(rc.mesh, cube.mesh, cube.edge_feature, {});
  EXPECT_EQ(mc.interior_irregular, 8);
  EXPECT_EQ(mc.boundary_vertices, 0);
  EXPECT_EQ(mc.euler_output, 2);
  EXPECT_NEAR(mc.angle_deviation_max, 0.0, 1e-9);  // squares on a cube
  EXPECT_LT(mc.hausdorff, 1e-12);
  EXPECT_NEAR(mc.feature_coverage, 1.0, 1e-12);
  const auto torus = make_torus_igm(12, 8, 6, 4);
  const auto mt = compute_quad_metrics(extract::extract_quad_mesh(torus).mesh, torus.mesh, {}, {});
  EXPECT_EQ(mt.euler_input, 0);
  EXPECT_EQ(mt.euler_output, 0);
  EXPECT_EQ(mt.boundary_loops_output, 0);
  EXPECT_EQ(mt.interior_irregular, 0);
  EXPECT_GT(mt.hausdorff, 0.0);  // 6 x 4 quads are a coarse torus
}

TEST(QuadMeshIo, ObjAndPlyRoundTrip) {
  QuadMesh q = quad_grid(3, 0.1);
  q.vertices(5, 2) = 1.0 / 3.0;  // a value that needs all 17 digits
  q.feature_edges.push_back({0, 1});
  const std::string obj = ::testing::TempDir() + "/quads.obj", ply = ::testing::TempDir() + "/quads.ply";
  extract::write_quad_obj(obj, q);
  extract::write_quad_ply(ply, q);
  for (const auto& path : {obj, ply}) {
    core::ReadReport rep;
    const core::Mesh back = core::read_mesh(path, &rep);
    EXPECT_EQ(rep.faces_read, 9) << path;
    EXPECT_EQ(rep.polygons_triangulated, 9) << path;
    ASSERT_EQ(back.num_vertices(), 16) << path;
    EXPECT_EQ((back.vertices - q.vertices).cwiseAbs().maxCoeff(), 0.0) << path;
  }
}

}  // namespace
}  // namespace rsp::testing
