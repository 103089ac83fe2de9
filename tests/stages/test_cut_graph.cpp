// Stage `cut` (RSP_MATH 6.2, QUANTIZE_EXTRACT 4.1, 8.1): disk topology through every cone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh_io.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/frame_field/reference_frame.h"
#include "tests/support/mesh_generators.h"
#include "tests/support/mesh_generators_frame.h"

namespace rsp::stages {
namespace {

struct Case {
  core::Mesh mesh;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  FrameField field;
  explicit Case(core::Mesh m) : mesh(std::move(m)), topo(mesh.triangles, mesh.num_vertices()) {
    geom = core::compute_geometry(mesh, topo);
    // Cross field: projection of the world axis least aligned with the normal (many cones on
    // curved shapes, none on planar ones).
    std::vector<double> xi(topo.num_faces());
    for (int f = 0; f < topo.num_faces(); ++f) {
      const core::Vec3& n = geom.face_normal[f];
      int a = 0;
      n.cwiseAbs().maxCoeff(&a);
      core::Vec3 w = core::Vec3::Unit((a + 1) % 3);
      w -= w.dot(n) * n;
      xi[f] = geom.angle_in_face(f, w);
    }
    std::vector<char> constrained(topo.num_edges(), 0);
    for (int e = 0; e < topo.num_edges(); ++e) constrained[e] = topo.is_boundary_edge(e);
    field = build_reference_frame(topo, geom, xi, constrained, 0);
  }
};

// Planar grid with two square holes (three boundary loops), unused vertices removed.
core::Mesh grid_with_holes(int n) {
  core::Mesh g = core::make_grid(n, n, 1.0, 1.0, 0.15);
  std::vector<int> keep;
  for (int f = 0; f < g.num_faces(); ++f) {
    const core::Vec3 c = (g.vertices.row(g.triangles(f, 0)) + g.vertices.row(g.triangles(f, 1)) +
                          g.vertices.row(g.triangles(f, 2))).transpose() / 3.0;
    const bool hole1 = c.x() > 0.2 && c.x() < 0.4 && c.y() > 0.3 && c.y() < 0.6;
    const bool hole2 = c.x() > 0.6 && c.x() < 0.8 && c.y() > 0.4 && c.y() < 0.7;
    if (!hole1 && !hole2) keep.push_back(f);
  }
  std::vector<int> remap(g.num_vertices(), -1);
  core::Mesh out;
  out.triangles.resize(static_cast<int>(keep.size()), 3);
  int nv = 0;
  for (size_t i = 0; i < keep.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      int& r = remap[g.triangles(keep[i], c)];
      if (r < 0) r = nv++;
      out.triangles(static_cast<int>(i), c) = r;
    }
  out.vertices.resize(nv, 3);
  for (int v = 0; v < g.num_vertices(); ++v)
    if (remap[v] >= 0) out.vertices.row(remap[v]) = g.vertices.row(v);
  return out;
}

void expect_disk(const Case& s, const CutGraph& cut, int expected_genus) {
  const CutCheck chk = check_cut_graph(s.topo, s.field, cut);
  EXPECT_TRUE(chk.ok()) << chk.summary();
  EXPECT_EQ(chk.euler_characteristic, 1);
  EXPECT_EQ(chk.boundary_loops, 1);
  EXPECT_EQ(chk.cones_off_cut, 0);
  EXPECT_EQ(chk.dangling_leaves, 0);
  EXPECT_EQ(chk.cut_edges_not_split, 0);
  EXPECT_EQ(chk.jump_edges_not_cut, 0);
  if (s.topo.num_boundary_loops() == 0) {
    EXPECT_EQ(chk.cycle_rank, 2 * expected_genus);
  }
  // Copy counts (RSP_MATH 6.2 step 4): interior vertex max(1, cut degree), boundary 1 + cut degree.
  std::vector<int> copies(s.topo.num_vertices(), 0);
  for (int v : cut.copy_vertex) ++copies[v];
  for (int v = 0; v < s.topo.num_vertices(); ++v) {
    if (s.topo.is_isolated_vertex(v)) continue;
    const int d = cut.vertex_cut_degree[v];
    const int expected = s.topo.is_boundary_vertex(v) ? 1 + d : std::max(1, d);
    ASSERT_EQ(copies[v], expected) << "vertex " << v;
  }
  // Every corner has a copy of its own vertex.
  for (int h = 0; h < s.topo.num_halfedges(); ++h)
    ASSERT_EQ(cut.copy_vertex[cut.corner_copy[h]], s.topo.from(h)) << h;
  // Arcs cover every cut edge once; their ends are nodes; jumps consistent with the field.
  int arc_edges = 0;
  for (const CutArc& arc : cut.arcs) {
    arc_edges += static_cast<int>(arc.halfedges.size());
    EXPECT_TRUE(cut.vertex_is_node[arc.vertices.front()]);
    EXPECT_TRUE(cut.vertex_is_node[arc.vertices.back()]);
    for (size_t i = 1; i + 1 < arc.vertices.size(); ++i) EXPECT_EQ(cut.vertex_cut_degree[arc.vertices[i]], 2);
    for (int h : arc.halfedges) {
      const int k = s.field.edge_jump[s.topo.edge(h)] * s.topo.edge_sign(h);
      EXPECT_EQ(((k % 4) + 4) % 4, arc.jump);
    }
  }
  EXPECT_EQ(arc_edges, cut.num_cut_edges);
}

TEST(CutGraph, SpherifiedCubeIsCutThroughItsEightCones) {
  Case s(core::make_spherified_cube(6));
  ASSERT_EQ(s.field.cones.size(), 8u);
  const CutGraph cut = build_cut_graph(s.topo, s.field);
  expect_disk(s, cut, 0);
  // A tree through 8 leaves on a sphere: no cycles, the 8 cones are leaves or branch points.
  int leaves = 0;
  for (int v = 0; v < s.topo.num_vertices(); ++v) leaves += cut.vertex_cut_degree[v] == 1;
  EXPECT_LE(leaves, 8);
  EXPECT_GT(cut.num_pruned_edges, 0);
}

TEST(CutGraph, IcosphereTorusAndDoubleTorus) {
  {
    Case s(core::make_icosphere(2));
    expect_disk(s, build_cut_graph(s.topo, s.field), 0);
  }
  {
    Case s(core::make_torus(24, 12));
    expect_disk(s, build_cut_graph(s.topo, s.field), 1);
  }
  {
    Case s(testing::make_voxel_double_torus(2, 2));
    ASSERT_EQ(s.topo.genus(), 2);
    expect_disk(s, build_cut_graph(s.topo, s.field), 2);
  }
}

TEST(CutGraph, SurfacesWithBoundaryLoops) {
  {
    Case s(core::make_disk(6));  // planar, aligned field: no cones, empty cut
    const CutGraph cut = build_cut_graph(s.topo, s.field);
    expect_disk(s, cut, 0);
    EXPECT_EQ(cut.num_cut_edges, 0);
  }
  {
    Case s(core::make_open_cylinder(16, 6));  // two loops: one path joins them
    ASSERT_EQ(s.topo.num_boundary_loops(), 2);
    const CutGraph cut = build_cut_graph(s.topo, s.field);
    expect_disk(s, cut, 0);
    EXPECT_GE(cut.num_cut_edges, 6);
  }
  {
    Case s(grid_with_holes(14));
    ASSERT_EQ(s.topo.num_boundary_loops(), 3);
    expect_disk(s, build_cut_graph(s.topo, s.field), 0);
  }
}

TEST(CutGraph, SharedGenusThreeAndGenusNineMeshes) {
  const std::string dir = RSP_SHARED_DATA_DIR;
  for (const auto& [name, genus] : {std::pair<std::string, int>{"3holes.off", 3}, {"mambo/M1.obj", 9}}) {
    std::ifstream probe(dir + "/" + name);
    if (!probe) GTEST_SKIP() << "shared mesh missing: " << name;
    Case s(core::read_mesh(dir + "/" + name));
    ASSERT_EQ(s.topo.genus(), genus) << name;
    const CutGraph cut = build_cut_graph(s.topo, s.field);
    SCOPED_TRACE(name);
    expect_disk(s, cut, genus);
  }
}

TEST(CutGraph, CheckerDetectsDanglingBranchesWithoutPruning) {
  Case s(core::make_torus(12, 8));
  CutOptions opt;
  opt.prune = false;
  const CutGraph raw = build_cut_graph(s.topo, s.field, opt);
  const CutCheck chk = check_cut_graph(s.topo, s.field, raw);
  EXPECT_GT(chk.dangling_leaves, 0);  // the unpruned cotree has leaves at regular vertices
  EXPECT_FALSE(chk.ok());
  EXPECT_EQ(chk.euler_characteristic, 1);  // ... but it is still a disk
  EXPECT_GT(raw.num_cut_edges, build_cut_graph(s.topo, s.field).num_cut_edges);
}

TEST(CutGraph, RejectsJumpsThatDisconnectTheDualGraph) {
  Case s(core::make_icosphere(1));
  FrameField bad = s.field;
  for (int c = 0; c < 3; ++c) bad.edge_jump[s.topo.edge(3 * 5 + c)] = 1;  // wall around face 5
  try {
    build_cut_graph(s.topo, bad);
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("disconnect"), std::string::npos) << e.what();
  }
}

TEST(CutGraph, ObjLinesListEveryArc) {
  Case s(core::make_spherified_cube(3));
  const CutGraph cut = build_cut_graph(s.topo, s.field);
  const std::string path = ::testing::TempDir() + "/cut_arcs.obj";
  write_cut_obj(path, s.mesh, cut);
  std::ifstream in(path);
  int v = 0, f = 0, l = 0, segments = 0;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) ++v;
    if (line.rfind("f ", 0) == 0) ++f;
    if (line.rfind("l ", 0) == 0) {
      ++l;
      segments += static_cast<int>(std::count(line.begin(), line.end(), ' ')) - 1;
    }
  }
  EXPECT_EQ(v, s.mesh.num_vertices());
  EXPECT_EQ(f, s.mesh.num_faces());
  EXPECT_EQ(l, static_cast<int>(cut.arcs.size()));
  EXPECT_EQ(segments, cut.num_cut_edges);
  std::remove(path.c_str());
}

// Genus and boundary together: a torus with two holes (genus 1, two loops) and the pipeline's own
// field (features -> frame_field, cones and boundary cones on feature curves) on shared meshes.
TEST(CutGraph, TorusWithTwoHoles) {
  core::Mesh torus = core::make_torus(24, 12);
  std::vector<int> keep;
  for (int f = 0; f < torus.num_faces(); ++f)
    if (f != 10 && f != 11 && f != 150 && f != 151 && f != 152) keep.push_back(f);
  core::Mesh holed;
  holed.vertices = torus.vertices;
  holed.triangles.resize(static_cast<int>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) holed.triangles.row(static_cast<int>(i)) = torus.triangles.row(keep[i]);
  Case s(holed);
  ASSERT_EQ(s.topo.genus(), 1);
  ASSERT_EQ(s.topo.num_boundary_loops(), 2);
  const CutGraph cut = build_cut_graph(s.topo, s.field);
  expect_disk(s, cut, 1);  // chi = 1 and one loop although the input has chi = -2 and two loops
  EXPECT_EQ(s.topo.euler_characteristic(), -2);
  // The cut must reach both holes (a boundary vertex on the cut has 1 + cut-degree copies).
  for (const auto& loop : s.topo.boundary_loops()) {
    int on_cut = 0;
    for (int h : loop) on_cut += cut.vertex_cut_degree[s.topo.from(h)] > 0;
    EXPECT_GT(on_cut, 0);
  }
}

TEST(CutGraph, PipelineFieldOnSharedFeatureMeshes) {
  const std::string dir = RSP_SHARED_DATA_DIR;
  for (const auto& [name, genus] : {std::pair<std::string, int>{"fandisk.obj", 0}, {"mambo/M1.obj", 9}}) {
    std::ifstream probe(dir + "/" + name);
    if (!probe) GTEST_SKIP() << "shared mesh missing: " << name;
    SCOPED_TRACE(name);
    core::Mesh mesh = core::read_mesh(dir + "/" + name);
    core::normalize_area(mesh);
    const FeatureMesh fm = detect_features(mesh);
    const FrameField field = compute_frame_field(fm);
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    ASSERT_EQ(topo.genus(), genus);
    EXPECT_GT(field.cones.size() + field.boundary_cones.size(), 0u);
    const CutGraph cut = build_cut_graph(topo, field);
    const CutCheck chk = check_cut_graph(topo, field, cut);
    EXPECT_TRUE(chk.ok()) << chk.summary();
    EXPECT_EQ(chk.euler_characteristic, 1);
    EXPECT_EQ(chk.boundary_loops, 1);
    EXPECT_EQ(chk.cones_off_cut, 0);
    EXPECT_EQ(chk.cycle_rank, 2 * genus);
    std::printf("  %s: %zu cones, %d cut edges, %zu arcs, cycle rank %d\n", name.c_str(), field.cones.size(),
                cut.num_cut_edges, cut.arcs.size(), chk.cycle_rank);
  }
}

}  // namespace
}  // namespace rsp::stages
