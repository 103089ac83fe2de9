// Surface-constrained smoothing of extracted quad meshes (extract/smooth.h) on maps whose ideal
// result is known: a warped uv on a plane / bent sheet relaxes to the uniform grid, the cube's
// feature edges and corners stay put.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "extract/extract_quads.h"
#include "extract/quad_metrics.h"
#include "extract/smooth.h"
#include "tests/extract/extract_test_util.h"
#include "tests/support/extract_smooth_cases.h"
#include "tests/support/igm_generators.h"

namespace rsp::testing {
namespace {

using extract::compute_quad_metrics;
using extract::extract_quad_mesh;
using extract::QuadMesh;
using extract::smooth_quad_mesh;
using extract::SmoothOptions;

std::vector<int> index_vertices(const quantize::IntegerGridMap& igm) {
  std::vector<int> out;
  for (int v = 0; v < igm.mesh.num_vertices(); ++v)
    if (igm.vertex_index_quarters[v] != 0) out.push_back(v);
  return out;
}

SmoothOptions sweeps(int n) {
  SmoothOptions o;
  o.iterations = n;
  return o;
}

TEST(ExtractSmooth, OffByDefaultMovesNothing) {
  const auto igm = make_warped_planar_igm(12, 6, 0.1);
  QuadMesh q = extract_quad_mesh(igm).mesh;
  const Eigen::MatrixX3d before = q.vertices;
  const auto rep = smooth_quad_mesh(q, igm.mesh, igm.edge_feature, index_vertices(igm), SmoothOptions{});
  EXPECT_EQ(SmoothOptions{}.iterations, 0);
  EXPECT_EQ((q.vertices - before).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(rep.moves_accepted, 0);
  EXPECT_EQ(rep.max_displacement, 0.0);
}

TEST(ExtractSmooth, WarpedPlaneRelaxesToTheUniformGrid) {
  const int s = 8;
  const auto igm = make_warped_planar_igm(16, s, 0.1);
  QuadMesh q = extract_quad_mesh(igm).mesh;
  ASSERT_EQ(q.num_quads(), s * s);
  const auto before = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  EXPECT_GT(before.angle_deviation_max, 10.0);  // the warp bends the grid lines
  const auto quads = q.quads;
  const auto rep = smooth_quad_mesh(q, igm.mesh, igm.edge_feature, index_vertices(igm), sweeps(300));
  EXPECT_EQ(rep.fixed_vertices, 4);  // the square corners
  EXPECT_EQ(rep.curve_vertices, 4 * (s - 1));
  EXPECT_EQ(rep.free_vertices, (s - 1) * (s - 1));
  EXPECT_EQ(rep.num_curves, 4);  // split at the 4 corners
  EXPECT_EQ(q.quads, quads);     // connectivity untouched
  const auto after = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  // Fixed point of the uniform Laplacian with sliding boundaries: the regular s x s grid.
  // (The descent guards stop the last moves a little short of it.)
  EXPECT_LT(after.angle_deviation_max, 0.1);
  double lattice_error = 0.0;  // in cells
  for (int v = 0; v < q.num_vertices(); ++v) {
    const double x = q.vertices(v, 0) * s, y = q.vertices(v, 1) * s;
    lattice_error = std::max({lattice_error, std::abs(x - std::round(x)), std::abs(y - std::round(y))});
    EXPECT_EQ(q.vertices(v, 2), 0.0);
  }
  EXPECT_LT(lattice_error, 2e-3);
  EXPECT_LT(rep.max_curve_distance, 1e-15);
  EXPECT_NEAR(after.feature_coverage, 1.0, 1e-12);
}

TEST(ExtractSmooth, BentSheetStaysOnSurfaceAndCurvesAndImprovesAngles) {
  const auto igm = make_warped_bent_igm(16, 8, 0.1, 0.5);
  QuadMesh q = extract_quad_mesh(igm).mesh;
  const QuadMesh unsmoothed = q;
  const auto before = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  EXPECT_LT(before.vertex_distance_max, 1e-12);
  const auto rep = smooth_quad_mesh(q, igm.mesh, igm.edge_feature, index_vertices(igm), sweeps(10));
  const auto after = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  EXPECT_GT(rep.moves_accepted, 0);
  // 10 sweeps: 13.96 -> 9.29 degrees mean (the slowest Laplacian mode is the warp itself).
  EXPECT_LT(after.angle_deviation_mean, 0.75 * before.angle_deviation_mean)
      << before.angle_deviation_mean << " -> " << after.angle_deviation_mean;
  EXPECT_LT(after.angle_deviation_median, before.angle_deviation_median);
  EXPECT_LT(after.angle_deviation_max, before.angle_deviation_max);
  // On the input surface (8.1: distance <= 1e-9 bbox) and on the feature curves.
  EXPECT_LT(after.vertex_distance_max, 1e-9);
  EXPECT_LT(rep.max_surface_distance, 1e-9);
  EXPECT_LT(rep.max_curve_distance, 1e-12);
  for (int v = 0; v < q.num_vertices(); ++v) {
    const double x0 = unsmoothed.vertices(v, 0), y0 = unsmoothed.vertices(v, 1);
    // Boundary vertices stay on their side of the square (x or y fixed at 0 or 1).
    for (double side : {0.0, 1.0}) {
      if (x0 == side) {
        EXPECT_NEAR(q.vertices(v, 0), side, 1e-12);
      }
      if (y0 == side) {
        EXPECT_NEAR(q.vertices(v, 1), side, 1e-12);
      }
    }
  }
  EXPECT_LT(after.hausdorff, 2.0 * before.hausdorff + 1e-3);
  // Feature vertices stay on the curved feature polylines, but once they leave the input vertices
  // the chords between them miss more of the polyline (0.937 -> 0.845 here): coverage is not kept.
  EXPECT_GT(after.feature_coverage, before.feature_coverage - 0.15);
  EXPECT_GT(after.scaled_jacobian_min, 0.2);
}

TEST(ExtractSmooth, CubeCornersFixedFeatureVerticesStayOnCubeEdges) {
  const auto igm = make_cube_igm(6, 6);
  QuadMesh q = extract_quad_mesh(igm).mesh;
  const QuadMesh perfect = q;
  // Shake the face-interior vertices within their cube face (stays on the surface).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.06, 0.06);
  for (int v = 0; v < q.num_vertices(); ++v) {
    int ones = 0;
    for (int k = 0; k < 3; ++k) ones += std::abs(std::abs(q.vertices(v, k)) - 1.0) < 1e-12;
    if (ones != 1) continue;
    for (int k = 0; k < 3; ++k)
      if (std::abs(std::abs(q.vertices(v, k)) - 1.0) > 1e-12) q.vertices(v, k) += u(rng);
  }
  const auto shaken = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  EXPECT_GT(shaken.angle_deviation_mean, 3.0);
  const auto rep = smooth_quad_mesh(q, igm.mesh, igm.edge_feature, index_vertices(igm), sweeps(60));
  EXPECT_EQ(rep.fixed_vertices, 8);
  EXPECT_EQ(rep.curve_vertices, 12 * 5);
  EXPECT_EQ(rep.num_curves, 12);
  const auto after = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  EXPECT_LT(after.angle_deviation_mean, 0.1 * shaken.angle_deviation_mean);
  EXPECT_LT(after.vertex_distance_max, 1e-9);
  EXPECT_NEAR(after.feature_coverage, 1.0, 1e-9);
  const extract::QuadMeshCheck c = extract::check_quad_mesh(q);
  for (int v = 0; v < q.num_vertices(); ++v) {
    int ones = 0;
    for (int k = 0; k < 3; ++k) ones += std::abs(std::abs(perfect.vertices(v, k)) - 1.0) < 1e-12;
    int ones_after = 0;
    for (int k = 0; k < 3; ++k) ones_after += std::abs(std::abs(q.vertices(v, k)) - 1.0) < 1e-12;
    if (ones == 3) {  // corners (valence 3) exactly where they were
      EXPECT_EQ(c.valence[v], 3);
      EXPECT_EQ((q.vertices.row(v) - perfect.vertices.row(v)).norm(), 0.0);
    }
    if (ones >= 2) {
      EXPECT_GE(ones_after, 2) << "feature vertex " << v << " left its cube edge";
    }
    EXPECT_GE(ones_after, 1);  // on the cube surface
  }
}

TEST(ExtractSmooth, StrictJacobianGuardNeverLowersTheWorstCorner) {
  const auto igm = make_warped_bent_igm(16, 8, 0.15, 0.8);
  QuadMesh q = extract_quad_mesh(igm).mesh;
  const auto before = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  SmoothOptions o = sweeps(10);
  o.min_scaled_jacobian = 1.0;  // only moves that keep every incident quad at least as good
  const auto rep = smooth_quad_mesh(q, igm.mesh, igm.edge_feature, index_vertices(igm), o);
  const auto after = compute_quad_metrics(q, igm.mesh, igm.edge_feature);
  EXPECT_GT(rep.moves_rejected, 0);
  EXPECT_GE(after.scaled_jacobian_min, before.scaled_jacobian_min - 1e-12);
}

TEST(ExtractSmooth, MismatchedFeatureArrayIsRejected) {
  const auto igm = make_warped_planar_igm(8, 4, 0.1);
  QuadMesh q = extract_quad_mesh(igm).mesh;
  EXPECT_THROW(smooth_quad_mesh(q, igm.mesh, std::vector<char>(3, 1), {}, sweeps(1)), core::Error);
  EXPECT_THROW(smooth_quad_mesh(q, igm.mesh, igm.edge_feature, {igm.mesh.num_vertices()}, sweeps(1)), core::Error);
}

}  // namespace
}  // namespace rsp::testing
