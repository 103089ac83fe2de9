// Stage `features`: sharp/boundary/user edges, curves and corners, refinement invariants.
#include <gtest/gtest.h>

#include "tests/support/shared_data.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh_io.h"
#include "stages/features/features.h"
#include "tests/support/mesh_generators.h"
#include "tests/support/mesh_generators_frame.h"

namespace rsp::stages {
namespace {

// The two refinement invariants (RSP_MATH 3.3) plus "only splits": same positions, same area,
// same Euler characteristic, same constrained edges.
void expect_refined(const core::Mesh& input, const FeatureMesh& fm) {
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  ASSERT_EQ(static_cast<int>(fm.edge_constrained.size()), topo.num_edges());
  std::vector<char> on_curve(topo.num_vertices(), 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (fm.edge_constrained[e]) {
      const int h = topo.edge_h0(e);
      on_curve[topo.from(h)] = on_curve[topo.to(h)] = 1;
      EXPECT_GE(fm.edge_curve[e], 0);
    } else {
      EXPECT_EQ(fm.edge_curve[e], -1);
    }
  for (int f = 0; f < topo.num_faces(); ++f) {
    int count = 0;
    for (int c = 0; c < 3; ++c) count += fm.edge_constrained[topo.edge(3 * f + c)];
    EXPECT_LE(count, 1) << "face " << f << " has " << count << " constrained edges";
  }
  int free_between_curves = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h = topo.edge_h0(e);
    if (!fm.edge_constrained[e] && on_curve[topo.from(h)] && on_curve[topo.to(h)]) ++free_between_curves;
    if (topo.is_boundary_edge(e)) {
      EXPECT_TRUE(fm.edge_constrained[e]);
      EXPECT_TRUE(fm.edge_boundary[e]);
    }
  }
  EXPECT_EQ(free_between_curves, 0);
  ASSERT_GE(fm.mesh.num_vertices(), input.num_vertices());
  EXPECT_EQ(fm.num_input_vertices, input.num_vertices());
  EXPECT_EQ((fm.mesh.vertices.topRows(input.num_vertices()) - input.vertices).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(core::surface_area(fm.mesh), core::surface_area(input), 1e-12 * core::surface_area(input));
  const core::HalfedgeMesh in_topo(input.triangles, input.num_vertices());
  EXPECT_EQ(topo.euler_characteristic(), in_topo.euler_characteristic());
}

TEST(Features, CubeHasTwelveSharpCurvesAndEightCorners) {
  const core::Mesh cube = core::make_cube(4);
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(cube, {}, &rep);
  EXPECT_EQ(rep.num_sharp_edges, 12 * 4);
  EXPECT_EQ(rep.num_boundary_edges, 0);
  EXPECT_EQ(fm.num_curves, 12);
  EXPECT_EQ(rep.num_constrained_edges, 48);
  ASSERT_EQ(fm.feature_corners.size(), 8u);
  for (int v : fm.feature_corners) EXPECT_EQ(fm.mesh.vertices.row(v).cwiseAbs().minCoeff(), 1.0) << v;
  // Corner quads whose diagonal joins two edge vertices get that diagonal split at its midpoint.
  expect_refined(cube, fm);
  EXPECT_GT(rep.num_midpoint_splits, 0);
  // Every curve has length 2 (4 edges of length 1/2).
  std::vector<int> edges_per_curve(fm.num_curves, 0);
  for (int c : fm.edge_curve)
    if (c >= 0) ++edges_per_curve[c];
  for (int n : edges_per_curve) EXPECT_EQ(n, 4);
}

TEST(Features, CoarsestCubeNeedsBarycentreSplits) {
  const core::Mesh cube = core::make_cube(1);  // every triangle has two sharp edges
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(cube, {}, &rep);
  EXPECT_EQ(rep.num_sharp_edges, 12);
  EXPECT_EQ(rep.num_barycentre_splits, 12);
  EXPECT_EQ(fm.num_curves, 12);
  EXPECT_EQ(rep.num_output_faces, 12 * 3 + 2 * rep.num_midpoint_splits);
  expect_refined(cube, fm);
}

TEST(Features, SharpAngleThresholdAndNoRefinement) {
  const core::Mesh cube = core::make_cube(3);
  FeaturesOptions opt;
  opt.sharp_angle_deg = 95.0;  // cube edges are 90 degrees
  FeaturesReport rep;
  const FeatureMesh none = detect_features(cube, opt, &rep);
  EXPECT_EQ(rep.num_sharp_edges, 0);
  EXPECT_EQ(none.num_curves, 0);
  EXPECT_EQ(none.mesh.num_faces(), cube.num_faces());
  opt.sharp_angle_deg = 85.0;
  opt.refine = false;
  const FeatureMesh raw = detect_features(cube, opt, &rep);
  EXPECT_EQ(rep.num_sharp_edges, 36);
  EXPECT_EQ(rep.num_barycentre_splits + rep.num_midpoint_splits, 0);
  EXPECT_EQ(raw.mesh.num_faces(), cube.num_faces());
}

TEST(Features, SmoothSphereHasNoFeatures) {
  const core::Mesh sphere = core::make_icosphere(3);
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(sphere, {}, &rep);
  EXPECT_EQ(rep.num_constrained_edges, 0);
  EXPECT_EQ(fm.num_curves, 0);
  EXPECT_TRUE(fm.feature_corners.empty());
  EXPECT_EQ(fm.mesh.num_faces(), sphere.num_faces());
}

TEST(Features, PlanarSquareBoundaryIsConstrainedWithFourCorners) {
  const core::Mesh grid = core::make_grid(6, 5, 1.0, 1.0, 0.1);
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(grid, {}, &rep);
  EXPECT_EQ(rep.num_boundary_edges, 2 * (6 + 5));
  EXPECT_EQ(rep.num_sharp_edges, 0);
  EXPECT_EQ(fm.num_curves, 4);
  EXPECT_EQ(fm.feature_corners.size(), 4u);
  expect_refined(grid, fm);
}

TEST(Features, DiskBoundaryIsOneClosedCurve) {
  const core::Mesh disk = core::make_disk(4);
  const FeatureMesh fm = detect_features(disk, {});
  EXPECT_EQ(fm.num_curves, 1);
  EXPECT_TRUE(fm.feature_corners.empty());
  expect_refined(disk, fm);
}

TEST(Features, ShortCurvesAreDropped) {
  const core::Mesh cube = core::make_cube(2);  // curves of length 2, bbox diagonal 2 sqrt 3
  FeaturesOptions opt;
  opt.min_curve_length = 0.5;  // 1.73 < 2: keep
  FeaturesReport rep;
  detect_features(cube, opt, &rep);
  EXPECT_EQ(rep.num_dropped_curves, 0);
  EXPECT_EQ(rep.num_curves, 12);
  opt.min_curve_length = 0.7;  // 2.42 > 2: drop all
  const FeatureMesh fm = detect_features(cube, opt, &rep);
  EXPECT_EQ(rep.num_dropped_curves, 12);
  EXPECT_EQ(rep.num_dropped_edges, 24);
  EXPECT_EQ(rep.num_constrained_edges, 0);
  EXPECT_EQ(fm.mesh.num_faces(), cube.num_faces());
}

TEST(Features, UserEdgesFromFileAndErrors) {
  const core::Mesh grid = core::make_grid(4, 4);
  const core::HalfedgeMesh topo(grid.triangles, grid.num_vertices());
  int interior = -1;
  for (int e = 0; e < topo.num_edges() && interior < 0; ++e) {
    const int h = topo.edge_h0(e);
    if (!topo.is_boundary_vertex(topo.from(h)) && !topo.is_boundary_vertex(topo.to(h))) interior = e;
  }
  ASSERT_GE(interior, 0);
  const int a = topo.from(topo.edge_h0(interior)), b = topo.to(topo.edge_h0(interior));
  const std::string path = ::testing::TempDir() + "rsp_user_edges.txt";
  {
    std::ofstream out(path);
    out << "# user features\n" << a << " " << b << "\n";
    out << "l " << b + 1 << " " << a + 1 << "\n";  // the same edge as an OBJ polyline
  }
  const auto edges = read_feature_edge_file(path);
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[1][0], b);
  FeaturesOptions opt;
  opt.feature_edges_file = path;
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(grid, opt, &rep);
  EXPECT_EQ(rep.num_user_edges, 1);
  EXPECT_EQ(rep.num_constrained_edges, 16 + 1);
  expect_refined(grid, fm);

  opt.feature_edges_file.clear();
  opt.user_feature_edges = {{0, grid.num_vertices() - 1}};
  try {
    detect_features(grid, opt);
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("is not an edge of the mesh"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << "1 2 3\n";
  }
  try {
    read_feature_edge_file(path);
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find(":1:"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  EXPECT_THROW(read_feature_edge_file(path), core::Error);
}

TEST(Features, ObjWithLinesRoundTripsTheConstrainedEdges) {
  const FeatureMesh fm = detect_features(core::make_cube(2), {});
  const std::string path = ::testing::TempDir() + "rsp_features.obj";
  write_feature_obj(path, fm);
  const auto edges = read_feature_edge_file(path);
  std::set<std::pair<int, int>> read;
  for (const auto& e : edges) read.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  std::set<std::pair<int, int>> expected;
  for (int e = 0; e < topo.num_edges(); ++e)
    if (fm.edge_constrained[e]) {
      const int h = topo.edge_h0(e);
      expected.insert({std::min(topo.from(h), topo.to(h)), std::max(topo.from(h), topo.to(h))});
    }
  EXPECT_EQ(read, expected);
  EXPECT_EQ(expected.size(), 24u);
  std::ifstream in(path);
  std::string line;
  int faces = 0, points = 0;
  while (std::getline(in, line)) {
    faces += line.rfind("f ", 0) == 0;
    points += line.rfind("p ", 0) == 0;
  }
  EXPECT_EQ(faces, fm.mesh.num_faces());
  EXPECT_EQ(points, 8);
  std::remove(path.c_str());
}

TEST(Features, FandiskSharpEdgesAreStable) {
  RSP_REQUIRE_SHARED_MESH("fandisk.obj");
  const core::Mesh m = core::read_mesh(std::string(RSP_SHARED_DATA_DIR) + "/fandisk.obj");
  FeaturesReport r35, r40, r45;
  FeaturesOptions opt;
  opt.refine = false;
  opt.sharp_angle_deg = 35.0;
  detect_features(m, opt, &r35);
  opt.sharp_angle_deg = 45.0;
  detect_features(m, opt, &r45);
  opt.sharp_angle_deg = 40.0;
  opt.refine = true;
  const FeatureMesh fm = detect_features(m, opt, &r40);
  // Measured: 716 / 710 / 706 sharp edges at 35 / 40 / 45 degrees, 35 curves and 25 corners at
  // all three: the curve structure does not move, the edge count by less than 2 %.
  EXPECT_EQ(r35.num_curves, r40.num_curves);
  EXPECT_EQ(r45.num_curves, r40.num_curves);
  EXPECT_EQ(r35.num_feature_corners, r40.num_feature_corners);
  EXPECT_LE(std::abs(r35.num_sharp_edges - r40.num_sharp_edges), r40.num_sharp_edges / 50);
  EXPECT_LE(std::abs(r45.num_sharp_edges - r40.num_sharp_edges), r40.num_sharp_edges / 50);
  EXPECT_GE(r45.num_sharp_edges, 600);
  // Deterministic: a second run gives the same mesh and flags.
  const FeatureMesh again = detect_features(m, opt);
  EXPECT_EQ(again.mesh.triangles, fm.mesh.triangles);
  EXPECT_EQ(again.edge_constrained, fm.edge_constrained);
  expect_refined(m, fm);
}

// Issue 8 (cow.obj: corners up to 173 deg, the rsp solve stalled): a cap triangle (A, B, P) with a
// 168.6 deg corner at P next to (A, Q, B) with 53 deg at Q. Edge AB is not locally Delaunay
// (168.6 + 53 > 180) and the two faces are coplanar, so it is flipped to PQ; nothing else changes.
core::Mesh cap_mesh(double q_height) {
  core::Mesh m;
  m.vertices.resize(6, 3);
  m.vertices << 0, 0, 0,  1, 0, 0,  0.5, 0.05, 0,  0.5, -1, q_height,  1, 1, 0,  0, 1, 0;  // A B P Q C D
  m.triangles.resize(5, 3);
  m.triangles << 0, 3, 1,  0, 1, 2,  0, 2, 5,  2, 1, 4,  2, 4, 5;
  return m;
}

bool has_edge(const core::Mesh& m, int a, int b) {
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int x = m.triangles(f, c), y = m.triangles(f, (c + 1) % 3);
      if ((x == a && y == b) || (x == b && y == a)) return true;
    }
  return false;
}

double max_corner_deg(const core::Mesh& m) {
  double worst = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const core::Vec3 p = m.vertices.row(m.triangles(f, c)).transpose();
      const core::Vec3 a = m.vertices.row(m.triangles(f, (c + 1) % 3)).transpose() - p;
      const core::Vec3 b = m.vertices.row(m.triangles(f, (c + 2) % 3)).transpose() - p;
      worst = std::max(worst, std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI);
    }
  return worst;
}

TEST(Features, CapTriangleIsFlippedBeforeDetection) {
  const core::Mesh input = cap_mesh(0.0);
  EXPECT_GT(max_corner_deg(input), 168.0);
  FeaturesOptions o;
  o.refine = false;  // look at the flipped triangulation itself
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(input, o, &rep);
  EXPECT_EQ(rep.num_cap_flips, 1);
  EXPECT_EQ(fm.mesh.num_faces(), 5);
  EXPECT_EQ(fm.mesh.vertices, input.vertices);      // vertices and positions kept
  EXPECT_FALSE(has_edge(fm.mesh, 0, 1));
  EXPECT_TRUE(has_edge(fm.mesh, 2, 3));
  EXPECT_LT(max_corner_deg(fm.mesh), 90.0);          // measured 84 deg
  EXPECT_NO_THROW(core::HalfedgeMesh(fm.mesh.triangles, fm.mesh.num_vertices()));  // consistent orientation
  int boundary = 0;
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  for (int e = 0; e < topo.num_edges(); ++e) boundary += topo.is_boundary_edge(e);
  EXPECT_EQ(boundary, 5);
}

TEST(Features, CapFlipIsSkippedWhenDisabledProtectedOrFolded) {
  FeaturesOptions o;
  o.refine = false;
  FeaturesReport rep;
  o.flip_obtuse_angle_deg = 180.0;  // disabled
  FeatureMesh fm = detect_features(cap_mesh(0.0), o, &rep);
  EXPECT_EQ(rep.num_cap_flips, 0);
  EXPECT_EQ(fm.mesh.triangles, cap_mesh(0.0).triangles);
  o = FeaturesOptions{};
  o.refine = false;
  o.user_feature_edges = {{0, 1}};  // a user edge is never flipped
  fm = detect_features(cap_mesh(0.0), o, &rep);
  EXPECT_EQ(rep.num_cap_flips, 0);
  EXPECT_TRUE(has_edge(fm.mesh, 0, 1));
  EXPECT_EQ(rep.num_user_edges, 1);
  o = FeaturesOptions{};
  o.refine = false;
  fm = detect_features(cap_mesh(0.5), o, &rep);  // Q lifted: the faces at AB meet at 26.6 deg > 10
  EXPECT_EQ(rep.num_cap_flips, 0);
  EXPECT_TRUE(has_edge(fm.mesh, 0, 1));
}

}  // namespace
}  // namespace rsp::stages
