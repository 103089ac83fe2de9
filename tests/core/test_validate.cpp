// Mesh validation: every bad input gives its specific error; statistics of known surfaces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/validate.h"
#include "tests/support/bad_meshes.h"

namespace rsp::core {
namespace {

namespace fs = std::filesystem;
using rsp::testing::BadMeshCase;
using rsp::testing::BadMeshKind;

std::string error_of(Mesh m, const ValidationOptions& o = {}) {
  try {
    validate_mesh(m, o);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::bad_input_data);
    return e.what();
  }
  ADD_FAILURE() << "validation passed";
  return "";
}

Mesh octahedron(double dx = 0) {
  Mesh m;
  m.vertices.resize(6, 3);
  m.vertices << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  m.vertices.col(0).array() += dx;
  m.triangles.resize(8, 3);
  m.triangles << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  return m;
}

// n x m quad grid on a torus (wrap_j) or an open cylinder (!wrap_j), each quad split in two.
Mesh torus_like(int n, int m, bool wrap_j) {
  const int mj = wrap_j ? m : m + 1;
  Mesh t;
  t.vertices.resize(n * mj, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < mj; ++j) {
      const double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
      t.vertices.row(i * mj + j) = wrap_j ? Vec3((2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u),
                                                 std::sin(v)).transpose()
                                          : Vec3(std::cos(u), std::sin(u), 0.3 * j).transpose();
    }
  t.triangles.resize(2 * n * m, 3);
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * mj + j, b = ((i + 1) % n) * mj + j, c = ((i + 1) % n) * mj + (j + 1) % mj,
                d = i * mj + (j + 1) % mj;
      t.triangles.row(f++) << a, b, c;
      t.triangles.row(f++) << a, c, d;
    }
  return t;
}

Mesh concat(const Mesh& a, const Mesh& b) {
  Mesh m;
  m.vertices.resize(a.num_vertices() + b.num_vertices(), 3);
  m.vertices << a.vertices, b.vertices;
  m.triangles.resize(a.num_faces() + b.num_faces(), 3);
  m.triangles << a.triangles, (b.triangles.array() + a.num_vertices()).matrix();
  return m;
}

class ValidateBadMesh : public ::testing::TestWithParam<BadMeshKind> {};

TEST_P(ValidateBadMesh, GivesSpecificCodeAndMessage) {
  const fs::path dir = fs::temp_directory_path() /
                       ("rsp_validate_bad_" + std::to_string(static_cast<int>(GetParam())) + "_" +
                        std::to_string(reinterpret_cast<uintptr_t>(this)));
  fs::create_directories(dir);
  const BadMeshCase c = rsp::testing::write_bad_mesh(GetParam(), dir.string());
  SCOPED_TRACE(c.name);
  std::string message;
  try {
    Mesh m = read_mesh(c.path);
    validate_mesh(m);
    ADD_FAILURE() << "no error for " << c.name;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), c.code) << e.what();
    message = e.what();
  }
  ASSERT_FALSE(c.message_fragments.empty());
  for (const auto& frag : c.message_fragments)
    EXPECT_NE(message.find(frag), std::string::npos) << "message '" << message << "' lacks '" << frag << "'";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, ValidateBadMesh, ::testing::ValuesIn(rsp::testing::validate_rejected_kinds()),
                         [](const ::testing::TestParamInfo<BadMeshKind>& info) {
                           return std::string(rsp::testing::bad_mesh_kind_name(info.param));
                         });

TEST(Validate, OctahedronStatistics) {
  Mesh m = octahedron();
  const ValidationReport r = validate_mesh(m);
  EXPECT_EQ(r.num_vertices, 6);
  EXPECT_EQ(r.num_edges, 12);
  EXPECT_EQ(r.num_faces, 8);
  EXPECT_EQ(r.num_boundary_loops, 0);
  EXPECT_EQ(r.num_components, 1);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_EQ(r.genus, 0);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(Validate, TorusCylinderAndTriangleStatistics) {
  Mesh torus = torus_like(12, 7, true);
  ValidationReport r = validate_mesh(torus);
  EXPECT_EQ(r.num_vertices, 84);
  EXPECT_EQ(r.num_edges, 3 * 84);
  EXPECT_EQ(r.num_faces, 168);
  EXPECT_EQ(r.euler_characteristic, 0);
  EXPECT_EQ(r.genus, 1);
  EXPECT_EQ(r.num_boundary_loops, 0);

  Mesh cyl = torus_like(10, 4, false);
  r = validate_mesh(cyl);
  EXPECT_EQ(r.num_vertices, 50);
  EXPECT_EQ(r.num_boundary_loops, 2);
  EXPECT_EQ(r.euler_characteristic, 0);
  EXPECT_EQ(r.genus, 0);

  Mesh tri;
  tri.vertices.resize(3, 3);
  tri.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  tri.triangles.resize(1, 3);
  tri.triangles << 0, 1, 2;
  r = validate_mesh(tri);
  EXPECT_EQ(r.num_edges, 3);
  EXPECT_EQ(r.num_boundary_loops, 1);
  EXPECT_EQ(r.euler_characteristic, 1);
  EXPECT_EQ(r.genus, 0);
}

TEST(Validate, MultipleComponentsAllowedSumsGenus) {
  Mesh m = concat(octahedron(), torus_like(8, 5, true));
  const std::string msg = error_of(m);
  EXPECT_NE(msg.find("2 connected components"), std::string::npos) << msg;
  EXPECT_NE(msg.find("80, 8"), std::string::npos) << msg;
  ValidationOptions o;
  o.allow_multiple_components = true;
  const ValidationReport r = validate_mesh(m, o);
  EXPECT_EQ(r.num_components, 2);
  EXPECT_EQ(r.euler_characteristic, 2 + 0);
  EXPECT_EQ(r.genus, 0 + 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("2 connected components"), std::string::npos);
}

TEST(Validate, MobiusStripIsInconsistentlyOriented) {
  Mesh m = rsp::testing::moebius_strip_mesh();
  const std::string msg = error_of(m);
  EXPECT_NE(msg.find("inconsistent orientation"), std::string::npos) << msg;
  EXPECT_NE(msg.find("non-orientable"), std::string::npos) << msg;
  EXPECT_NE(msg.find("edge 0 -> 1"), std::string::npos) << msg;  // t_0 -> b_0 in faces 0 and 15
  EXPECT_NE(msg.find("faces 0 and 15"), std::string::npos) << msg;
}

TEST(Validate, RemovesUnreferencedVerticesKeepingPositions) {
  Mesh m = octahedron();
  Mesh with_extra;
  with_extra.vertices.resize(8, 3);
  with_extra.vertices.row(0) << 9, 9, 9;  // unused, before every used vertex
  with_extra.vertices.middleRows(1, 6) = m.vertices;
  with_extra.vertices.row(7) << 7, 7, 7;  // unused
  with_extra.triangles = (m.triangles.array() + 1).matrix();
  const ValidationReport r = validate_mesh(with_extra);
  EXPECT_EQ(r.unreferenced_vertices_removed, 2);
  EXPECT_EQ(r.num_vertices, 6);
  ASSERT_EQ(with_extra.num_vertices(), 6);
  EXPECT_TRUE(with_extra.vertices == m.vertices);
  EXPECT_TRUE(with_extra.triangles == m.triangles);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("removed 2 unreferenced vertices"), std::string::npos);

  Mesh kept = octahedron();
  kept.vertices.conservativeResize(7, 3);
  kept.vertices.row(6) << 5, 5, 5;
  ValidationOptions o;
  o.remove_unreferenced_vertices = false;
  const ValidationReport r2 = validate_mesh(kept, o);
  EXPECT_EQ(kept.num_vertices(), 7);
  EXPECT_EQ(r2.unreferenced_vertices_removed, 0);
  EXPECT_EQ(r2.num_vertices, 6);
  EXPECT_EQ(r2.euler_characteristic, 2);
}

TEST(Validate, DegenerateToleranceIsRelativeToBoundingBox) {
  Mesh tiny = octahedron();
  tiny.vertices *= 1e-8;  // absolute areas ~1e-16, but not degenerate relative to the bbox
  EXPECT_EQ(validate_mesh(tiny).genus, 0);

  // Sliver: apex 4 moved next to edge 0-2, so face 0 has area ~7e-14 < 1e-12 * diag^2 (diag ~3).
  Mesh sliver = octahedron();
  sliver.vertices.row(4) << 0.5, 0.5, 1e-13;  // lies (almost) on edge 0-2: face 0 area ~1e-13 / 4
  const std::string msg = error_of(sliver);
  EXPECT_NE(msg.find("1 degenerate (zero-area) triangle"), std::string::npos) << msg;
  EXPECT_NE(msg.find("face 0"), std::string::npos) << msg;
  ValidationOptions loose;
  loose.degenerate_area_relative = 1e-16;
  EXPECT_NO_THROW(validate_mesh(sliver, loose));
}

TEST(Validate, CountsEveryViolationOfTheFirstFailingCheck) {
  Mesh m = octahedron();
  m.vertices.conservativeResize(8, 3);
  m.vertices.row(6) << 1, 1, 1;
  m.vertices.row(7) << -1, -1, 1;
  m.triangles.conservativeResize(10, 3);
  m.triangles.row(8) << 0, 2, 6;  // edge (0, 2) gets a third face
  m.triangles.row(9) << 1, 3, 7;  // edge (1, 3) gets a third face
  const std::string msg = error_of(m);
  EXPECT_NE(msg.find("non-manifold edge between vertices 0 and 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2 non-manifold edges in total"), std::string::npos) << msg;
}

TEST(Validate, BowtieIsANonManifoldVertexAndNegativeIndexIsOutOfRange) {
  Mesh bowtie;
  bowtie.vertices.resize(5, 3);
  bowtie.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  bowtie.triangles.resize(2, 3);
  bowtie.triangles << 0, 1, 2, 0, 3, 4;
  const std::string msg = error_of(bowtie, ValidationOptions{true, 1e-12, true});
  EXPECT_NE(msg.find("non-manifold vertex 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2 separate fans"), std::string::npos) << msg;

  Mesh neg = octahedron();
  neg.triangles(6, 1) = -1;
  const std::string msg2 = error_of(neg);
  EXPECT_NE(msg2.find("face 6 references vertex -1"), std::string::npos) << msg2;
}

}  // namespace
}  // namespace rsp::core
