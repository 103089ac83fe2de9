// Stage `features`: the noise filter of sharp-edge networks (issue 8) keeps CAD creases and drops
// the "sharp" edges of organic scans.
#include <gtest/gtest.h>

#include "tests/support/shared_data.h"

#include <algorithm>
#include <string>

#include "core/error.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

std::string shared(const std::string& name) { return std::string(RSP_SHARED_DATA_DIR) + "/" + name; }

int constrained_count(const FeatureMesh& fm) {
  return static_cast<int>(std::count(fm.edge_constrained.begin(), fm.edge_constrained.end(), 1));
}

TEST(FeaturesNoise, CadCreasesAreKept) {
  // fandisk: one network of 710 sharp edges; MAMBO M1: 23 networks (952 edges). Nothing dropped.
  const struct { const char* name; int sharp, networks; } cases[] = {{"fandisk.obj", 710, 1}, {"mambo/M1.obj", 952, 23}};
  for (const auto& c : cases) {
    RSP_REQUIRE_SHARED_MESH(c.name);
    const core::Mesh m = core::read_mesh(shared(c.name));
    FeaturesOptions opt;
    opt.refine = false;
    FeaturesReport rep;
    const FeatureMesh fm = detect_features(m, opt, &rep);
    EXPECT_EQ(rep.num_sharp_edges, c.sharp) << c.name;
    EXPECT_EQ(rep.num_sharp_networks, c.networks) << c.name;
    EXPECT_EQ(rep.num_networks_kept, c.networks) << c.name;
    EXPECT_EQ(rep.num_networks_dropped_short + rep.num_networks_dropped_noisy, 0) << c.name;
    EXPECT_EQ(rep.num_sharp_edges_kept, c.sharp) << c.name;
    EXPECT_EQ(rep.num_sharp_edges_dropped, 0) << c.name;
    EXPECT_EQ(constrained_count(fm), c.sharp + rep.num_boundary_edges) << c.name;
  }
}

TEST(FeaturesNoise, SpotNoiseIsDroppedAndTheFilterCanBeSwitchedOff) {
  const core::Mesh spot = core::read_mesh(std::string(RSP_SOURCE_DIR) + "/examples/spot.obj");
  FeaturesReport rep;
  const FeatureMesh fm = detect_features(spot, {}, &rep);
  // 73 edges above 40 degrees (issue 8) in 32 networks, all dropped: nothing constrained, no splits.
  EXPECT_EQ(rep.num_sharp_edges, 73);
  EXPECT_EQ(rep.num_sharp_networks, 32);
  EXPECT_EQ(rep.num_networks_kept, 0);
  EXPECT_EQ(rep.num_sharp_edges_dropped, 73);
  EXPECT_EQ(rep.num_networks_dropped_short + rep.num_networks_dropped_noisy, 32);
  EXPECT_EQ(constrained_count(fm), 0);
  EXPECT_EQ(fm.mesh.num_faces(), spot.num_faces());
  // Length alone does not drop all of spot's networks (the longest is 0.10 diagonals)...
  FeaturesOptions length_only;
  length_only.max_feature_noise = 1.0;
  length_only.min_feature_length = 0.05;
  detect_features(spot, length_only, &rep);
  EXPECT_GT(rep.num_networks_kept, 0);
  EXPECT_EQ(rep.num_networks_dropped_noisy, 0);
  // ... the band noise alone drops all of them (smallest noisy fraction 0.09 > 0.08; the length
  // rule is the second guard: the bunny has a 0.088-diagonal network with noise 0.044).
  FeaturesOptions noise_only;
  noise_only.min_feature_length = 0.0;
  detect_features(spot, noise_only, &rep);
  EXPECT_EQ(rep.num_networks_dropped_short, 0);
  EXPECT_EQ(rep.num_networks_dropped_noisy, 32);
  // Both off: the plain 40 degree rule of the reference codes.
  FeaturesOptions off;
  off.min_feature_length = 0.0;
  off.max_feature_noise = 1.0;
  const FeatureMesh raw = detect_features(spot, off, &rep);
  EXPECT_EQ(rep.num_sharp_edges_kept, 73);
  EXPECT_EQ(constrained_count(raw), 73);
}

TEST(FeaturesNoise, GeneratedCubeKeepsItsEdgesAndOptionsAreChecked) {
  FeaturesReport rep;
  detect_features(core::make_cube(3), {}, &rep);
  EXPECT_EQ(rep.num_sharp_networks, 1);
  EXPECT_EQ(rep.num_networks_kept, 1);
  EXPECT_EQ(rep.num_sharp_edges_kept, 36);
  // Raising the length threshold above the total crease length (12 x 2 = 24 / 3.46 = 6.9 diagonals) drops it.
  FeaturesOptions opt;
  opt.min_feature_length = 7.0;
  detect_features(core::make_cube(3), opt, &rep);
  EXPECT_EQ(rep.num_networks_dropped_short, 1);
  EXPECT_EQ(rep.num_constrained_edges, 0);
  opt.min_feature_length = 6.8;
  detect_features(core::make_cube(3), opt, &rep);
  EXPECT_EQ(rep.num_networks_kept, 1);
  opt.max_feature_noise = 1.5;
  try {
    detect_features(core::make_cube(3), opt);
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
    EXPECT_NE(std::string(e.what()).find("max_feature_noise must be in [0, 1]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::stages
