// Put-back of remeshed curve vertices onto the input curves (stages/features/feature_curve_putback.h):
// only onto finely sampled pieces of a curve. A flat plate whose boundary has a fillet sampled by 4
// segments (turns of 22.5 deg, like MAMBO M4 / M5's coarse curves) remeshed at about its own sampling:
// projecting onto the polygon's straight pieces concentrates the turning at single remeshed vertices
// (52.8 deg at a non-corner vertex before the rule; 26.5 deg with it). The same fillet sampled by 32
// segments (2.8 deg) is put back exactly, like the sliver cylinder
// (FeaturesRemesh.CurvedBoundaryVerticesStayOnTheInputPolygon).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

// Plate [0, 4] x [0, 2] in z = 0; its corner (4, 2) is a fillet of the given radius sampled by
// fillet_segments segments; the straight sides are sampled at spacing 0.1. Fan from the centre.
core::Mesh filleted_plate(double radius, int fillet_segments) {
  std::vector<core::Vec3> ring;
  auto side = [&](const core::Vec3& a, const core::Vec3& b) {  // a included, b excluded
    const int n = std::max(1, int(std::lround((b - a).norm() / 0.1)));
    for (int k = 0; k < n; ++k) ring.push_back(a + (b - a) * (double(k) / n));
  };
  side({0, 0, 0}, {4, 0, 0});
  side({4, 0, 0}, {4, 2 - radius, 0});
  for (int k = 0; k < fillet_segments; ++k) {  // centre (4 - r, 2 - r), from angle 0 to 90 deg
    const double a = 0.5 * M_PI * k / fillet_segments;
    ring.emplace_back(4 - radius + radius * std::cos(a), 2 - radius + radius * std::sin(a), 0);
  }
  side({4 - radius, 2, 0}, {0, 2, 0});
  side({0, 2, 0}, {0, 0, 0});
  core::Mesh mesh;
  const int n = int(ring.size());
  mesh.vertices.resize(n + 1, 3);
  for (int i = 0; i < n; ++i) mesh.vertices.row(i) = ring[i].transpose();
  mesh.vertices.row(n) << 2.0, 1.0, 0.0;
  mesh.triangles.resize(n, 3);
  for (int i = 0; i < n; ++i) mesh.triangles.row(i) << n, i, (i + 1) % n;
  return mesh;
}

// Largest turn (deg) of the boundary polyline at a boundary vertex that is not a feature corner.
double max_turn_off_corners(const FeatureMesh& fm) {
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  std::vector<char> corner(fm.mesh.num_vertices(), 0);
  for (int c : fm.feature_corners) corner[c] = 1;
  std::vector<std::vector<int>> nb(fm.mesh.num_vertices());
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.is_boundary_edge(e)) {
      const int h = topo.edge_h0(e);
      nb[topo.from(h)].push_back(topo.to(h));
      nb[topo.to(h)].push_back(topo.from(h));
    }
  double worst = 0;
  for (int v = 0; v < fm.mesh.num_vertices(); ++v) {
    if (corner[v] || nb[v].size() != 2) continue;
    const core::Vec3 p = fm.mesh.vertices.row(v).transpose();
    const core::Vec3 a = p - fm.mesh.vertices.row(nb[v][0]).transpose().eval();
    const core::Vec3 b = fm.mesh.vertices.row(nb[v][1]).transpose().eval() - p;
    worst = std::max(worst, std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0)) * 180 / M_PI);
  }
  return worst;
}

// Distance of p to the boundary polygon of `mesh`.
double distance_to_boundary(const core::Mesh& mesh, const core::Vec3& p) {
  const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  double best = 1e300;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (!topo.is_boundary_edge(e)) continue;
    const int h = topo.edge_h0(e);
    const core::Vec3 a = mesh.vertices.row(topo.from(h)).transpose(), b = mesh.vertices.row(topo.to(h)).transpose();
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

FeaturesOptions remesh_options(FeaturesRemesh remesh) {
  FeaturesOptions o;
  o.remesh = remesh;
  o.remesh_faces = 200;  // target edge about 0.33; the fillet's segments are 0.12 (4 segments) or 0.015 (32)
  o.log_summary = false;
  return o;
}

TEST(FeaturesRemeshPutback, CoarseFilletIsNotPutBackOntoItsStraightPieces) {
  const core::Mesh plate = filleted_plate(0.3, 4);
  FeaturesReport rep_off;
  detect_features(plate, remesh_options(FeaturesRemesh::off), &rep_off);
  FeaturesReport rep, rep_all;
  const FeatureMesh fm = detect_features(plate, remesh_options(FeaturesRemesh::on), &rep);
  FeaturesOptions everywhere = remesh_options(FeaturesRemesh::on);
  everywhere.remesh_putback_max_turn_deg = 180.0;  // the session-7 rule: every curve vertex put back
  const FeatureMesh fm_all = detect_features(plate, everywhere, &rep_all);
  ASSERT_TRUE(rep.remeshed);
  const double turn = max_turn_off_corners(fm), turn_all = max_turn_off_corners(fm_all);
  std::printf("  coarse fillet: corners %d (input %d), max turn off corners %.1f deg (put back everywhere: %.1f), "
              "%d vertices on coarse curves\n",
              rep.num_feature_corners, rep_off.num_feature_corners, turn, turn_all, rep.remesh_vertices_on_coarse_curves);
  EXPECT_EQ(rep.num_feature_corners, rep_off.num_feature_corners);
  EXPECT_EQ(rep.num_curves, rep_off.num_curves);
  EXPECT_GT(rep.remesh_vertices_on_coarse_curves, 0);
  EXPECT_EQ(rep_all.remesh_vertices_on_coarse_curves, 0);
  // The input turns by 22.5 deg per fillet vertex: the relaxed chords stay near that, the put-back doubles it.
  EXPECT_LT(turn, 1.5 * 22.5);
  EXPECT_GT(turn_all, 1.5 * 22.5);
}

TEST(FeaturesRemeshPutback, FineFilletIsPutBackExactly) {
  const core::Mesh plate = filleted_plate(0.3, 32);
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(plate, remesh_options(FeaturesRemesh::on), &rep);
  ASSERT_TRUE(rep.remeshed);
  EXPECT_EQ(rep.remesh_vertices_on_coarse_curves, 0);
  EXPECT_EQ(rep.remesh_vertices_off_curves, 0);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  int boundary = 0;
  double worst = 0;
  for (int v = 0; v < fm.mesh.num_vertices(); ++v) {
    if (!topo.is_boundary_vertex(v)) continue;
    ++boundary;
    worst = std::max(worst, distance_to_boundary(plate, fm.mesh.vertices.row(v).transpose()));
  }
  std::printf("  fine fillet: %d boundary vertices, max distance to the input boundary %.2e\n", boundary, worst);
  EXPECT_GT(boundary, 30);  // perimeter about 11.5 at edges of about 0.33
  EXPECT_LT(worst, 1e-12);
}

TEST(FeaturesRemeshPutback, TurnLimitOutsideItsRangeIsAConfigError) {
  FeaturesOptions o = remesh_options(FeaturesRemesh::on);
  for (double bad : {-1.0, 181.0}) {
    o.remesh_putback_max_turn_deg = bad;
    try {
      detect_features(filleted_plate(0.3, 4), o);
      ADD_FAILURE() << bad << ": no error";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
      EXPECT_NE(std::string(e.what()).find("features.remesh_putback_max_turn_deg"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace rsp::stages
