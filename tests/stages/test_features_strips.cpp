// Second auto trigger of features.remesh (stages/features/feature_strips.h): a one-triangle-wide plateau
// between two creases that meet at a narrow angle (the shape of MAMBO M4's and mambo_S1_evocube's strips)
// is remeshed; the same plateau with its creases 1.8 edge lengths apart is left alone, bit-identically.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "stages/features/feature_strips.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

constexpr int kColumns = 14;       // strip length in unit edges
constexpr int kSideRows = 3;       // rows of each slope
const double kStripAngle = 9.5 * M_PI / 180.0;
const double kSlope = std::tan(50.0 * M_PI / 180.0);  // both creases have a dihedral angle of about 50 deg

// A flat plateau (z = 0) between crease A (y = 0, unit edges along x) and crease B (y = gap0 + x tan 9.5deg),
// one triangle wide (every strip edge joins A and B); planes falling at 50 deg on both sides. gap0 = 0: A and
// B start at one tip vertex (a 9.5 deg wedge).
core::Mesh strip_plateau(double gap0) {
  std::vector<core::Vec3> pos;
  std::vector<std::array<int, 3>> tris;
  auto add = [&](double x, double y, double z) {
    pos.emplace_back(x, y, z);
    return int(pos.size()) - 1;
  };
  const double t = std::tan(kStripAngle);
  // P[i][k]: below A (P[i][0] = A_i); Q[i][k]: above B (Q[i][0] = B_i).
  std::vector<std::array<int, kSideRows + 1>> P(kColumns + 1), Q(kColumns + 1);
  for (int i = 0; i <= kColumns; ++i)
    for (int k = 0; k <= kSideRows; ++k) P[i][k] = add(i, -k, -k * kSlope);
  for (int i = 0; i <= kColumns; ++i)
    for (int k = 0; k <= kSideRows; ++k)
      Q[i][k] = (i == 0 && k == 0 && gap0 == 0.0) ? P[0][0] : add(i, gap0 + i * t + k, -k * kSlope);
  for (int i = 0; i < kColumns; ++i) {
    if (!(i == 0 && gap0 == 0.0)) tris.push_back({P[i][0], P[i + 1][0], Q[i][0]});
    tris.push_back({P[i + 1][0], Q[i + 1][0], Q[i][0]});
    for (int k = 0; k < kSideRows; ++k) {
      tris.push_back({P[i][k + 1], P[i + 1][k + 1], P[i + 1][k]});
      tris.push_back({P[i][k + 1], P[i + 1][k], P[i][k]});
      tris.push_back({Q[i][k], Q[i + 1][k], Q[i + 1][k + 1]});
      tris.push_back({Q[i][k], Q[i + 1][k + 1], Q[i][k + 1]});
    }
  }
  core::Mesh mesh;
  mesh.vertices.resize(int(pos.size()), 3);
  for (int v = 0; v < int(pos.size()); ++v) mesh.vertices.row(v) = pos[v].transpose();
  mesh.triangles.resize(int(tris.size()), 3);
  for (int f = 0; f < int(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) mesh.triangles(f, c) = tris[f][c];
  return mesh;
}

FeaturesOptions no_cusp_options(FeaturesRemesh remesh) {
  FeaturesOptions o;
  o.cusp_angle_deg = 0.0;  // keep both creases up to the tip, so the strip geometry is exactly the one built
  o.remesh = remesh;
  o.log_summary = false;
  return o;
}

StripStats stats_of(const core::Mesh& mesh) {
  FeaturesOptions o = no_cusp_options(FeaturesRemesh::off);
  o.refine = false;
  const FeatureMesh fm = detect_features(mesh, o);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  return narrow_strip_stats(fm.mesh, topo, fm.edge_constrained, 8.5, 1.6);
}

TEST(FeaturesStrips, NarrowConvergingStripIsMeasuredFromItsGeometry) {
  const core::Mesh mesh = strip_plateau(0.0);
  const StripStats s = stats_of(mesh);
  // Strip edges A_i B_i (length i t, t = tan 9.5deg) and A_{i+1} B_i (sqrt(1 + (i t)^2)); those whose ends are
  // more than 6 crease edges apart through the tip (i + j >= 7) and on the far side (the right end edge
  // A_14 B_14 joins the creases: 29 - i - j >= 7) are rungs: A_iB_i for i = 4..11, A_{i+1}B_i for i = 3..10.
  EXPECT_EQ(s.rungs, 8 + 8);
  // Narrow (length <= 1.6 x mean crease edge 1.0069): A_iB_i for i <= 9 (A_9B_9 1.506, A_10B_10 1.673), A_{i+1}B_i
  // for i <= 7 (A_8B_7 1.540, A_9B_8 1.671); all meet at exactly 9.5 deg >= 8.5.
  EXPECT_EQ(s.converging_rungs, 6 + 5);
  // A_4B_3 ... A_8B_8 share triangles (10 edges); A_9B_9 is alone (A_9B_8 is too long).
  EXPECT_EQ(s.longest_run, 10);
  EXPECT_NEAR(s.longest_run_max_angle_deg, 9.5, 1e-9);
}

TEST(FeaturesStrips, NarrowConvergingStripIsRemeshedByAuto) {
  const core::Mesh mesh = strip_plateau(0.0);
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(mesh, no_cusp_options(FeaturesRemesh::automatic), &rep);
  EXPECT_LT(rep.sliver_fraction, 0.03);  // not the sliver trigger: no corner below 5 deg
  EXPECT_TRUE(rep.remeshed);
  EXPECT_EQ(rep.remesh_trigger, "narrow_strips");
  EXPECT_EQ(rep.strip_longest_run, 10);
  EXPECT_EQ(rep.strip_converging_rungs, 11);
  EXPECT_NE(fm.mesh.num_faces(), mesh.num_faces());
  EXPECT_EQ(fm.num_input_vertices, 0);
  EXPECT_LT(rep.remesh_max_distance, 0.01);

  // remesh_trigger_strip_rungs = 0 disables the trigger; a run shorter than the threshold does not fire.
  for (int rungs : {0, 11}) {
    FeaturesOptions o = no_cusp_options(FeaturesRemesh::automatic);
    o.remesh_trigger_strip_rungs = rungs;
    FeaturesReport r2;
    const FeatureMesh kept = detect_features(mesh, o, &r2);
    EXPECT_FALSE(r2.remeshed) << rungs;
    EXPECT_EQ(r2.remesh_trigger, "") << rungs;
    EXPECT_EQ(r2.strip_longest_run, 10) << rungs;
    EXPECT_EQ(kept.num_input_vertices, mesh.num_vertices()) << rungs;
    // The remeshed mesh keeps the curve network: the creases, the boundary and their corners.
    EXPECT_EQ(rep.num_curves, r2.num_curves) << rungs;
    EXPECT_EQ(rep.num_feature_corners, r2.num_feature_corners) << rungs;
  }
}

TEST(FeaturesStrips, WellSeparatedCreasesAreLeftAloneBitIdentically) {
  const core::Mesh mesh = strip_plateau(1.8);
  const StripStats s = stats_of(mesh);
  // Every strip edge joins the creases (17 are far enough from both end edges A_0B_0 and A_14B_14 to be rungs),
  // but all are at least 1.8 + 3 tan 9.5deg = 2.30 long, above 1.6 x the mean crease edge (1.61).
  EXPECT_EQ(s.rungs, 17);
  EXPECT_EQ(s.converging_rungs, 0);
  EXPECT_EQ(s.longest_run, 0);

  FeaturesReport a, b;
  const FeatureMesh with_auto = detect_features(mesh, no_cusp_options(FeaturesRemesh::automatic), &a);
  const FeatureMesh with_off = detect_features(mesh, no_cusp_options(FeaturesRemesh::off), &b);
  EXPECT_FALSE(a.remeshed);
  EXPECT_EQ(a.remesh_trigger, "");
  EXPECT_EQ(a.strip_longest_run, 0);
  ASSERT_EQ(with_auto.mesh.num_faces(), with_off.mesh.num_faces());
  EXPECT_TRUE(with_auto.mesh.triangles == with_off.mesh.triangles);
  EXPECT_TRUE(with_auto.mesh.vertices == with_off.mesh.vertices);
  EXPECT_EQ(with_auto.edge_constrained, with_off.edge_constrained);
  EXPECT_EQ(a.num_curves, b.num_curves);
  EXPECT_EQ(a.num_constrained_edges, b.num_constrained_edges);
}

TEST(FeaturesStrips, BadTriggerOptionsAreConfigErrors) {
  const core::Mesh mesh = strip_plateau(1.8);
  auto message = [&](const FeaturesOptions& o) -> std::string {
    try {
      detect_features(mesh, o);
    } catch (const core::Error& e) {
      return e.code() == core::ErrorCode::bad_config ? e.what() : "wrong code";
    }
    return "no error";
  };
  FeaturesOptions o = no_cusp_options(FeaturesRemesh::automatic);
  o.remesh_trigger_strip_gap = 0.0;
  EXPECT_NE(message(o).find("features.remesh_trigger_strip_gap"), std::string::npos) << message(o);
  o = no_cusp_options(FeaturesRemesh::automatic);
  o.remesh_trigger_strip_rungs = -1;
  EXPECT_NE(message(o).find("features.remesh_trigger_strip_rungs"), std::string::npos) << message(o);
  o = no_cusp_options(FeaturesRemesh::automatic);
  o.remesh_trigger_strip_angle_deg = 91.0;
  EXPECT_NE(message(o).find("features.remesh_trigger_strip_angle_deg"), std::string::npos) << message(o);
}

}  // namespace
}  // namespace rsp::stages
