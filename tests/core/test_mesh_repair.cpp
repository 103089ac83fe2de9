// core/mesh_repair: welding of soups (relative tolerance), BFS orientation repair, non-manifold
// vertex splitting, connected components; each checked against validate_mesh afterwards.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "core/error.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "core/mesh_repair.h"
#include "core/validate.h"
#include "tests/support/bad_meshes.h"
#include "tests/support/shared_data.h"

using namespace rsp::core;

namespace {

// Every face gets its own three vertices (a triangle soup), moved by up to `jitter` (absolute).
Mesh explode(const Mesh& m, double jitter) {
  Mesh s;
  s.vertices.resize(3 * m.num_faces(), 3);
  s.triangles.resize(m.num_faces(), 3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      s.vertices.row(3 * f + c) = m.vertices.row(m.triangles(f, c));
      for (int d = 0; d < 3; ++d) s.vertices(3 * f + c, d) += jitter * u(rng) / std::sqrt(3.0);
      s.triangles(f, c) = 3 * f + c;
    }
  return s;
}

Mesh two_octahedra_sharing_vertex() {
  const double P[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int T[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  Mesh m;
  m.vertices.resize(11, 3);
  for (int i = 0; i < 6; ++i) m.vertices.row(i) << P[i][0], P[i][1], P[i][2];
  const int second[6] = {6, 0, 7, 8, 9, 10};  // its vertex 1 (at x = -1 + 2 = 1) is vertex 0
  for (int i = 0, k = 6; i < 6; ++i)
    if (i != 1) m.vertices.row(k++) << P[i][0] + 2, P[i][1], P[i][2];
  m.triangles.resize(16, 3);
  for (int f = 0; f < 8; ++f) {
    m.triangles.row(f) << T[f][0], T[f][1], T[f][2];
    m.triangles.row(8 + f) << second[T[f][0]], second[T[f][1]], second[T[f][2]];
  }
  return m;
}

ValidationOptions multi() {
  ValidationOptions o;
  o.allow_multiple_components = true;
  return o;
}

double bbox_diagonal(const Mesh& m) {
  return (m.vertices.colwise().maxCoeff() - m.vertices.colwise().minCoeff()).norm();
}

}  // namespace

TEST(MeshRepairWeld, SoupOfAGridWeldsBackToTheGridAtEveryScale) {
  const Mesh grid = make_grid(6, 5, 3.0, 2.0);
  for (double scale : {1e-4, 1.0, 1e4}) {
    Mesh g = grid;
    g.vertices *= scale;
    // Corner copies scattered by 1e-9 of the diagonal: below the 1e-7 relative tolerance.
    Mesh soup = explode(g, 1e-9 * bbox_diagonal(g));
    const WeldReport w = weld_open_edge_vertices(soup, 1e-7);
    SCOPED_TRACE(scale);
    EXPECT_EQ(w.vertices_merged, 3 * grid.num_faces() - grid.num_vertices());  // 180 - 42 = 138
    EXPECT_EQ(w.faces_collapsed, 0);
    EXPECT_NEAR(w.tolerance, 1e-7 * bbox_diagonal(g), 1e-7 * w.tolerance);  // bbox of the jittered soup
    const ValidationReport rep = validate_mesh(soup);
    EXPECT_EQ(rep.num_vertices, grid.num_vertices());
    EXPECT_EQ(rep.num_faces, grid.num_faces());
    EXPECT_EQ(rep.num_boundary_loops, 1);
    EXPECT_EQ(rep.num_components, 1);
    EXPECT_EQ(rep.unreferenced_vertices_removed, 138);
  }
}

TEST(MeshRepairWeld, CopiesFartherThanTheToleranceStaySeparate) {
  const Mesh grid = make_grid(3, 3);
  Mesh soup = explode(grid, 1e-4 * bbox_diagonal(grid));  // 1000x the tolerance
  const WeldReport w = weld_open_edge_vertices(soup, 1e-7);
  EXPECT_EQ(w.vertices_merged, 0);
  EXPECT_EQ(soup.num_vertices(), 3 * grid.num_faces());
}

TEST(MeshRepairWeld, ClosedPartsTouchingAreNotMerged) {
  // Two closed octahedra sharing the position x = 1 with separate vertex ids: no open edges.
  Mesh m = two_octahedra_sharing_vertex();
  const Mesh before = m;
  m.vertices.conservativeResize(12, 3);
  m.vertices.row(11) = m.vertices.row(0);
  for (int f = 8; f < 16; ++f)
    for (int c = 0; c < 3; ++c)
      if (m.triangles(f, c) == 0) m.triangles(f, c) = 11;
  const WeldReport w = weld_open_edge_vertices(m, 1e-7);
  EXPECT_EQ(w.vertices_merged, 0);
  EXPECT_EQ(validate_mesh(m, multi()).num_components, 2);
}

TEST(MeshRepairWeld, DegenerateSliverCollapsesAndIsCounted) {
  Mesh m = make_grid(2, 1);  // 6 vertices, 4 faces
  // A sliver triangle between vertices 0 and 1 whose third corner is a copy of vertex 0.
  m.vertices.conservativeResize(7, 3);
  m.vertices.row(6) = m.vertices.row(0) + Eigen::RowVector3d(1e-9, 0, 0);
  m.triangles.conservativeResize(5, 3);
  m.triangles.row(4) << 1, 0, 6;
  const WeldReport w = weld_open_edge_vertices(m, 1e-7);
  EXPECT_EQ(w.vertices_merged, 1);
  EXPECT_EQ(w.faces_collapsed, 1);
  EXPECT_EQ(m.num_faces(), 4);
}

TEST(MeshRepairOrient, RandomFlipsOnSphereAndDiskAreUndone) {
  for (const Mesh& good : {make_icosphere(2), make_disk(5), make_torus(12, 7)}) {
    Mesh m = good;
    std::mt19937 rng(3);
    int flipped = 0;
    for (int f = 0; f < m.num_faces(); ++f)
      if (rng() % 10 < 3) { std::swap(m.triangles(f, 1), m.triangles(f, 2)); ++flipped; }
    ASSERT_GT(flipped, m.num_faces() / 5);
    EXPECT_THROW({ Mesh c = m; validate_mesh(c); }, Error);
    const OrientReport o = orient_consistently(m);
    EXPECT_FALSE(o.skipped);
    EXPECT_EQ(o.faces_flipped, flipped);  // the majority (70%) orientation is kept
    EXPECT_EQ(o.components_changed, 1);
    EXPECT_EQ(m.triangles, good.triangles);
    EXPECT_NO_THROW(validate_mesh(m));
  }
}

TEST(MeshRepairOrient, MoebiusStripIsReportedNotOrientable) {
  Mesh m = rsp::testing::moebius_strip_mesh();
  try {
    orient_consistently(m);
    FAIL() << "Moebius strip oriented";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::bad_input_data);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("non-orientable surface: connected component 0 (containing face 0)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Moebius strip"), std::string::npos) << msg;
  }
}

TEST(MeshRepairOrient, NonManifoldEdgeIsLeftToValidation) {
  Mesh m = make_icosphere(1);
  m.vertices.conservativeResize(m.num_vertices() + 1, 3);
  m.vertices.row(m.num_vertices() - 1) << 2, 2, 2;
  m.triangles.conservativeResize(m.num_faces() + 1, 3);
  m.triangles.row(m.num_faces() - 1) << m.triangles(0, 0), m.triangles(0, 1), m.num_vertices() - 1;
  EXPECT_TRUE(orient_consistently(m).skipped);
  EXPECT_TRUE(split_nonmanifold_vertices(m).skipped);
  try {
    validate_mesh(m);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("shared by 3 faces"), std::string::npos) << e.what();
  }
}

TEST(MeshRepairSplit, TouchingOctahedraBecomeTwoClosedComponents) {
  Mesh m = two_octahedra_sharing_vertex();
  const SplitReport s = split_nonmanifold_vertices(m);
  EXPECT_EQ(s.vertices_split, 1);
  EXPECT_EQ(s.vertices_added, 1);
  ASSERT_EQ(s.split_vertex_ids, std::vector<int>{0});
  ASSERT_EQ(m.num_vertices(), 12);
  EXPECT_EQ(m.vertices.row(11), m.vertices.row(0));  // same position: the surface is unchanged
  const ValidationReport r = validate_mesh(m, multi());
  EXPECT_EQ(r.num_components, 2);
  EXPECT_EQ(r.euler_characteristic, 4);
  EXPECT_EQ(r.genus, 0);
  EXPECT_NEAR(surface_area(m), 2 * 8 * std::sqrt(3.0) / 2, 1e-12);
}

TEST(MeshRepairSplit, CowVertex253IsSplitAndTheCowIsASphere) {
  RSP_REQUIRE_SHARED_MESH("cow.obj");
  Mesh m = read_mesh(rsp::testing::shared_mesh_path("cow.obj"));
  const int V = m.num_vertices();
  EXPECT_EQ(orient_consistently(m).faces_flipped, 0);
  const SplitReport s = split_nonmanifold_vertices(m);
  ASSERT_EQ(s.split_vertex_ids, std::vector<int>{253});
  EXPECT_EQ(s.vertices_added, 1);
  EXPECT_EQ(m.num_vertices(), V + 1);
  const ValidationReport r = validate_mesh(m);
  EXPECT_EQ(r.num_components, 1);
  EXPECT_EQ(r.euler_characteristic, 2);  // was 1 with the pinched vertex (odd chi in the data README)
  EXPECT_EQ(r.genus, 0);
}

TEST(MeshRepairComponents, Abc5HasTenComponents) {
  RSP_REQUIRE_SHARED_MESH("abc5.obj");
  const Mesh m = read_mesh(rsp::testing::shared_mesh_path("abc5.obj"));
  int C = 0;
  const std::vector<int> comp = face_components(m, &C);
  EXPECT_EQ(C, 10);
  std::vector<int> count(C, 0);
  for (int c : comp) ++count[c];
  int total = 0;
  for (int c : count) { EXPECT_GT(c, 0); total += c; }
  EXPECT_EQ(total, 5080);
  EXPECT_EQ(comp[0], 0);
}
