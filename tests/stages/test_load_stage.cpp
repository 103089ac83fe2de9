// The `load` stage: normalization to area 1 with an invertible transform, scale invariance,
// and errors that name the file.
#include <gtest/gtest.h>

#include <cstdint>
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
#include "tests/support/bad_meshes.h"
#include "tests/support/shared_data.h"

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
  // Two disjoint triangles: several components, accepted by default (issue #9), rejected when not allowed.
  const std::string path = dir + "/two.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 1 2 3\nf 4 5 6\n";
  EXPECT_EQ(stages::load_mesh(path).validation.num_components, 2);
  stages::LoadOptions strict;
  strict.allow_multiple_components = false;
  try {
    stages::load_mesh(path, strict);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("two.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2 connected components"), std::string::npos) << e.what();
  }
}

namespace {

// Binary STL of a mesh (one facet per triangle, float corners): the soup an exporter writes.
void write_binary_stl(const std::string& path, const core::Mesh& m) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = "rsp test soup";
  out.write(header, 80);
  const uint32_t n = static_cast<uint32_t>(m.num_faces());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (int f = 0; f < m.num_faces(); ++f) {
    float rec[12] = {0, 0, 0};
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) rec[3 + 3 * c + d] = static_cast<float>(m.vertices(m.triangles(f, c), d));
    out.write(reinterpret_cast<const char*>(rec), 48);
    const uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

// OBJ in which every face has its own three vertices (an OBJ soup).
void write_obj_soup(const std::string& path, const core::Mesh& m) {
  std::ofstream out(path);
  out.precision(17);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      out << "v " << m.vertices(m.triangles(f, c), 0) << " " << m.vertices(m.triangles(f, c), 1) << " "
          << m.vertices(m.triangles(f, c), 2) << "\n";
  for (int f = 0; f < m.num_faces(); ++f) out << "f " << 3 * f + 1 << " " << 3 * f + 2 << " " << 3 * f + 3 << "\n";
}

bool has_warning(const stages::LoadResult& r, const std::string& fragment) {
  for (const auto& w : r.validation.warnings)
    if (w.find(fragment) != std::string::npos) return true;
  for (const auto& w : r.read_report.warnings)
    if (w.find(fragment) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(LoadStage, SoupsAreWeldedAtEveryScaleAndTheCountIsReported) {
  const core::Mesh torus = core::make_torus(16, 9, 1.0, 0.4);  // V 144, F 288
  const std::string dir = temp_dir();
  for (double scale : {1e-4, 1.0, 1e4}) {
    SCOPED_TRACE(scale);
    core::Mesh m = torus;
    m.vertices *= scale;
    write_binary_stl(dir + "/torus.stl", m);
    write_obj_soup(dir + "/torus_soup.obj", m);
    for (const char* name : {"/torus.stl", "/torus_soup.obj"}) {
      const stages::LoadResult r = stages::load_mesh(dir + name);
      EXPECT_EQ(r.repairs.vertices_welded, 3 * 288 - 144) << name;
      EXPECT_EQ(r.validation.num_vertices, 144) << name;
      EXPECT_EQ(r.validation.num_faces, 288) << name;
      EXPECT_EQ(r.validation.genus, 1) << name;
      EXPECT_EQ(r.validation.num_boundary_loops, 0) << name;
      EXPECT_NEAR(total_area(r.mesh), 1.0, 1e-9) << name;
    }
  }
  const stages::LoadResult obj = stages::load_mesh(dir + "/torus_soup.obj");
  EXPECT_TRUE(has_warning(obj, "welded 720 duplicate vertices on open edges")) << obj.validation.warnings.at(0);
  // Welding off: the OBJ soup stays 288 separate triangles.
  stages::LoadOptions off;
  off.weld_relative = 0;
  const stages::LoadResult sep = stages::load_mesh(dir + "/torus_soup.obj", off);
  EXPECT_EQ(sep.validation.num_components, 288);
  EXPECT_EQ(sep.repairs.vertices_welded, 0);
}

TEST(LoadStage, FlippedFacesAreReorientedAndCounted) {
  core::Mesh m = core::make_icosphere(2);  // 320 faces
  int flipped = 0;
  for (int f = 0; f < m.num_faces(); f += 7, ++flipped) std::swap(m.triangles(f, 1), m.triangles(f, 2));
  const std::string path = temp_dir() + "/flipped.obj";
  core::write_obj(path, m);
  const stages::LoadResult r = stages::load_mesh(path);
  EXPECT_EQ(flipped, 46);
  EXPECT_EQ(r.repairs.faces_flipped, 46);
  EXPECT_TRUE(has_warning(r, "flipped 46 faces to a consistent orientation in 1 component(s)"));
  EXPECT_EQ(r.validation.genus, 0);
  stages::LoadOptions strict;
  strict.fix_orientation = false;
  try {
    stages::load_mesh(path, strict);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("inconsistent orientation"), std::string::npos) << e.what();
  }
}

TEST(LoadStage, MoebiusStripIsAClearNonOrientableError) {
  const std::string dir = temp_dir();
  const auto c = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_orientable, dir);
  try {
    stages::load_mesh(c.path);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("moebius_strip.obj: non-orientable surface: connected component 0"), std::string::npos) << msg;
  }
}

TEST(LoadStage, TouchingSheetsAreSplitAndAThreeFaceEdgeIsAnError) {
  const std::string dir = temp_dir();
  const auto touching = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_manifold_vertex, dir);
  const stages::LoadResult r = stages::load_mesh(touching.path);
  EXPECT_EQ(r.repairs.nonmanifold_vertices_split, 1);
  EXPECT_EQ(r.repairs.split_vertex_ids, std::vector<int>{0});
  EXPECT_EQ(r.validation.num_components, 2);
  EXPECT_EQ(r.validation.num_vertices, 12);
  EXPECT_EQ(r.validation.euler_characteristic, 4);
  EXPECT_TRUE(has_warning(r, "split 1 non-manifold vertices (0; 0-based) into 2 vertices"));
  const auto edge = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_manifold_edge, dir);
  try {
    stages::load_mesh(edge.path);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("non-manifold edge between vertices 0 and 2: shared by 3 faces (0, 4, 8)"),
              std::string::npos) << e.what();
  }
}

TEST(LoadStage, CowIsRepairedToAGenusZeroSurface) {
  RSP_REQUIRE_SHARED_MESH("cow.obj");
  const stages::LoadResult r = stages::load_mesh(rsp::testing::shared_mesh_path("cow.obj"));
  EXPECT_EQ(r.repairs.split_vertex_ids, std::vector<int>{253});
  EXPECT_EQ(r.repairs.faces_flipped, 0);
  EXPECT_EQ(r.validation.num_vertices, 2904);
  EXPECT_EQ(r.validation.num_faces, 5804);
  EXPECT_EQ(r.validation.euler_characteristic, 2);
  EXPECT_EQ(r.validation.genus, 0);
}

TEST(LoadStage, SharedOpenMeshesKeepTheirBoundaryLoops) {
  // Loops counted by validate (boundary edges chained); the data README lists boundary edges.
  struct Case { const char* name; int faces; };
  for (const Case c : {Case{"camelhead.off", 22704}, Case{"lion.off", 16674}, Case{"alligator.obj", 5981},
                       Case{"stanford-bunny.obj", 69451}}) {
    if (!rsp::testing::shared_mesh_exists(c.name)) continue;
    const stages::LoadResult r = stages::load_mesh(rsp::testing::shared_mesh_path(c.name));
    SCOPED_TRACE(c.name);
    EXPECT_EQ(r.validation.num_faces, c.faces);
    EXPECT_EQ(r.validation.num_components, 1);
    EXPECT_GE(r.validation.num_boundary_loops, 1);
    EXPECT_EQ(r.repairs.vertices_welded, 0);  // open boundaries are not welded shut
    EXPECT_EQ(r.repairs.faces_flipped, 0);
    EXPECT_EQ(r.repairs.nonmanifold_vertices_split, 0);
  }
}
