// The `load` stage: normalization to area 1 with an invertible transform, scale invariance,
// and errors that name the file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "stages/load/load_stage.h"

using namespace rsp;

namespace {

std::string temp_dir() {
  auto dir = std::filesystem::temp_directory_path() / ("rsp_load_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

double total_area(const core::Mesh& m) {
  core::HalfedgeMesh topo(m.triangles, m.num_vertices());
  return core::compute_geometry(m, topo).total_area;
}

}  // namespace

TEST(LoadStage, NormalizesToUnitAreaAndMapsBack) {
  core::Mesh torus = core::make_torus(16, 9, 30.0, 11.0);
  for (int v = 0; v < torus.num_vertices(); ++v) torus.vertices.row(v) += Eigen::RowVector3d(100, -50, 3);
  const std::string path = temp_dir() + "/torus.obj";
  core::write_obj(path, torus);
  stages::LoadResult r = stages::load_mesh(path);
  EXPECT_EQ(r.mesh.num_faces(), torus.num_faces());
  EXPECT_NEAR(total_area(r.mesh), 1.0, 1e-12);
  EXPECT_EQ(r.validation.genus, 1);
  EXPECT_EQ(r.validation.euler_characteristic, 0);
  double err = 0.0;
  for (int v = 0; v < torus.num_vertices(); ++v)
    err = std::max(err, (r.transform.to_user(r.mesh.vertices.row(v).transpose()) - torus.vertices.row(v).transpose()).norm());
  EXPECT_LT(err, 1e-9);
  EXPECT_NEAR(r.transform.length_to_user(1.0), std::sqrt(total_area(torus)), 1e-9);
}

TEST(LoadStage, ScaledCopiesNormalizeToTheSameMesh) {
  core::Mesh sphere = core::make_icosphere(2);
  core::Mesh small = sphere, large = sphere;
  small.vertices *= 1e-4;
  large.vertices *= 1e4;
  const std::string dir = temp_dir();
  core::write_obj(dir + "/small.obj", small);
  core::write_obj(dir + "/large.obj", large);
  stages::LoadResult a = stages::load_mesh(dir + "/small.obj");
  stages::LoadResult b = stages::load_mesh(dir + "/large.obj");
  EXPECT_LT((a.mesh.vertices - b.mesh.vertices).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(LoadStage, ErrorsNameTheFile) {
  const std::string dir = temp_dir();
  try {
    stages::load_mesh(dir + "/does_not_exist.obj");
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::missing_input);
    EXPECT_NE(std::string(e.what()).find("does_not_exist.obj"), std::string::npos) << e.what();
  }
  // Two disjoint triangles: multiple components, rejected by default, accepted when allowed.
  const std::string path = dir + "/two.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 1 2 3\nf 4 5 6\n";
  try {
    stages::load_mesh(path);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("two.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("component"), std::string::npos) << e.what();
  }
  stages::LoadOptions allow;
  allow.allow_multiple_components = true;
  EXPECT_EQ(stages::load_mesh(path, allow).validation.num_components, 2);
}
