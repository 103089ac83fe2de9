// Stage `frame_field`: smoothest cross field with feature alignment, cones, Poincare-Hopf.
#include <gtest/gtest.h>

#include "tests/support/shared_data.h"

#include <cmath>
#include <fstream>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh_io.h"
#include "stages/features/features.h"
#include "stages/frame_field/cross_field.h"
#include "stages/frame_field/frame_field_stage.h"
#include "tests/support/mesh_generators.h"
#include "tests/support/mesh_generators_frame.h"

namespace rsp::stages {
namespace {

std::string shared(const char* name) { return std::string(RSP_SHARED_DATA_DIR) + "/" + name; }

int count_quarter(const FrameField& ff, const std::vector<int>& vs, double index) {
  int n = 0;
  for (int v : vs) n += ff.vertex_index[v] == index;
  return n;
}

struct Result {
  FeatureMesh fm;
  FrameField ff;
  FrameFieldReport rep;
};

Result run(const core::Mesh& mesh, const FrameFieldOptions& opt = {}) {
  Result r;
  r.fm = detect_features(mesh, {});
  r.ff = compute_frame_field(r.fm, opt, &r.rep);
  return r;
}

void expect_poincare_hopf(const Result& r) {
  const core::HalfedgeMesh topo(r.fm.mesh.triangles, r.fm.mesh.num_vertices());
  const double sum = std::accumulate(r.ff.vertex_index.begin(), r.ff.vertex_index.end(), 0.0);
  EXPECT_NEAR(sum, topo.euler_characteristic(), 1e-9);
  EXPECT_NEAR(r.rep.index_sum, topo.euler_characteristic(), 1e-9);
  for (int v : r.ff.cones) EXPECT_EQ(4.0 * r.ff.vertex_index[v], std::round(4.0 * r.ff.vertex_index[v]));
}

TEST(FrameFieldStage, CubeHasEightQuarterConesAtTheCornersAndAlignedFaces) {
  const Result r = run(core::make_cube(6));
  expect_poincare_hopf(r);
  ASSERT_EQ(r.ff.cones.size(), 8u);
  EXPECT_EQ(count_quarter(r.ff, r.ff.cones, 0.25), 8);
  for (int v : r.ff.cones) EXPECT_EQ(r.fm.mesh.vertices.row(v).cwiseAbs().minCoeff(), 1.0) << "cone " << v;
  EXPECT_EQ(r.rep.num_odd_cones, 8);
  EXPECT_LT(r.rep.max_alignment_error, 1e-12);
  EXPECT_EQ(r.rep.num_conflicting_faces, 0);
  // Every face touching a cube edge is fixed; the field of a flat cube face is then parallel.
  EXPECT_GT(r.rep.num_fixed_faces, 12 * 6);
  double max_omega = 0.0;
  for (double w : r.ff.edge_omega0) max_omega = std::max(max_omega, std::abs(w));
  EXPECT_LT(max_omega, 1e-9) << "the cube's field is parallel inside each face";
}

TEST(FrameFieldStage, PlanarSquareIsBoundaryAlignedWithoutInteriorCones) {
  const Result r = run(core::make_grid(12, 12, 1.0, 1.0, 0.25));
  expect_poincare_hopf(r);
  EXPECT_TRUE(r.ff.cones.empty());
  double max_omega = 0.0;
  for (double w : r.ff.edge_omega0) max_omega = std::max(max_omega, std::abs(w));
  EXPECT_LT(max_omega, 1e-12);
  EXPECT_LT(r.rep.energy, 1e-20);
  ASSERT_EQ(r.ff.boundary_cones.size(), 4u);
  EXPECT_EQ(count_quarter(r.ff, r.ff.boundary_cones, 0.25), 4);
  EXPECT_LT(r.rep.max_alignment_error, 1e-12);
}

TEST(FrameFieldStage, IcosphereSmoothestFieldBeatsRandomFieldsAndHasEightCones) {
  const core::Mesh sphere = core::make_icosphere(3);
  const Result r = run(sphere);
  expect_poincare_hopf(r);
  EXPECT_GT(r.rep.power_iterations, 0);
  EXPECT_EQ(r.rep.num_fixed_faces, 0);
  EXPECT_EQ(r.ff.cones.size(), 8u);
  EXPECT_EQ(count_quarter(r.ff, r.ff.cones, 0.25), 8);
  const core::HalfedgeMesh topo(r.fm.mesh.triangles, r.fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(r.fm.mesh, topo);
  EXPECT_NEAR(cross_field_energy(topo, geom, r.ff.face_angle), r.rep.energy, 1e-9 * r.rep.energy);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), small(-0.3, 0.3);
  std::vector<double> random(topo.num_faces()), perturbed(topo.num_faces());
  for (int f = 0; f < topo.num_faces(); ++f) {
    random[f] = angle(rng);
    perturbed[f] = r.ff.face_angle[f] + small(rng);
  }
  const double e_random = cross_field_energy(topo, geom, random);
  const double e_perturbed = cross_field_energy(topo, geom, perturbed);
  EXPECT_LT(r.rep.energy, 0.05 * e_random);
  EXPECT_LT(r.rep.energy, e_perturbed);
}

TEST(FrameFieldStage, TorusAndDoubleTorusSumToEulerCharacteristic) {
  const Result torus = run(core::make_torus(32, 16));
  expect_poincare_hopf(torus);
  EXPECT_EQ(torus.rep.num_fixed_faces, 0);
  const Result dt = run(testing::make_voxel_double_torus(3, 6));
  expect_poincare_hopf(dt);
  EXPECT_NEAR(dt.rep.index_sum, -2.0, 1e-9);
  EXPECT_GT(dt.ff.cones.size(), 0u);
}

TEST(FrameFieldStage, SharpDoubleTorusIsAlignedToItsVoxelEdges) {
  const Result r = run(testing::make_voxel_double_torus(2));
  expect_poincare_hopf(r);
  EXPECT_LT(r.rep.max_alignment_error, 1e-12);
  EXPECT_EQ(r.rep.num_conflicting_faces, 0);
  // Convex voxel corners are +1/4, the saddle corners around the holes -1/4.
  EXPECT_GT(count_quarter(r.ff, r.ff.cones, 0.25), 0);
  EXPECT_GT(count_quarter(r.ff, r.ff.cones, -0.25), 0);
}

TEST(FrameFieldStage, SharedGenus3And4MeshesSumToChi) {
  for (const char* name : {"3holes.off", "fertility.off"}) {
    RSP_REQUIRE_SHARED_MESH(name);
    const core::Mesh m = core::read_mesh(shared(name));
    const Result r = run(m);
    expect_poincare_hopf(r);
    const core::HalfedgeMesh topo(r.fm.mesh.triangles, r.fm.mesh.num_vertices());
    EXPECT_EQ(topo.genus(), std::string(name) == "3holes.off" ? 3 : 4) << name;
    EXPECT_GT(r.ff.cones.size(), 0u) << name;
  }
}

TEST(FrameFieldStage, FandiskFeatureFacesAreAligned) {
  RSP_REQUIRE_SHARED_MESH("fandisk.obj");
  const core::Mesh m = core::read_mesh(shared("fandisk.obj"));
  const Result r = run(m);
  expect_poincare_hopf(r);
  EXPECT_EQ(r.rep.num_conflicting_faces, 0);
  EXPECT_LT(r.rep.max_alignment_error, 1e-9);
  EXPECT_GT(r.rep.num_fixed_faces, 1000);
  // Every fixed face is next to a constrained edge and vice versa.
  const core::HalfedgeMesh topo(r.fm.mesh.triangles, r.fm.mesh.num_vertices());
  for (int f = 0; f < topo.num_faces(); ++f) {
    bool touches = false;
    for (int c = 0; c < 3; ++c) touches |= r.fm.edge_constrained[topo.edge(3 * f + c)] != 0;
    ASSERT_EQ(r.ff.face_fixed[f] != 0, touches) << "face " << f;
  }
}

TEST(FrameFieldStage, SmoothingStepsKeepAlignmentAndTopology) {
  FrameFieldOptions opt;
  opt.smoothing_steps = 3;
  const Result r = run(core::make_cube(4), opt);
  expect_poincare_hopf(r);
  EXPECT_LT(r.rep.max_alignment_error, 1e-12);
  EXPECT_EQ(r.ff.cones.size(), 8u);
}

TEST(FrameFieldStage, ObjHasTwoSegmentsPerFaceAndTheCones) {
  const Result r = run(core::make_cube(2));
  const std::string path = ::testing::TempDir() + "rsp_frame.obj";
  write_frame_field_obj(path, r.fm.mesh, r.ff);
  std::ifstream in(path);
  std::string line;
  int v = 0, l = 0, p = 0;
  while (std::getline(in, line)) {
    v += line.rfind("v ", 0) == 0;
    l += line.rfind("l ", 0) == 0;
    p += line.rfind("p ", 0) == 0;
  }
  EXPECT_EQ(v, r.fm.mesh.num_vertices() + 4 * r.fm.mesh.num_faces());
  EXPECT_EQ(l, 2 * r.fm.mesh.num_faces());
  EXPECT_EQ(p, 8);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace rsp::stages

namespace rsp::stages {
namespace {

TEST(FrameFieldStage, SameInputGivesBitIdenticalFrames) {
  const FeatureMesh fm = detect_features(core::make_torus(20, 10), {});
  const FrameField a = compute_frame_field(fm, {});
  const FrameField b = compute_frame_field(fm, {});
  EXPECT_EQ(a.face_angle, b.face_angle);  // exact double equality
  EXPECT_EQ(a.edge_omega0, b.edge_omega0);
  EXPECT_EQ(a.edge_jump, b.edge_jump);
  EXPECT_EQ(a.corner_sign, b.corner_sign);
  EXPECT_EQ(a.cones, b.cones);
}

}  // namespace
}  // namespace rsp::stages
