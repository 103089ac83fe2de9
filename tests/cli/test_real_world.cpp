// rsp-remesh on real-world inputs (issue #9), one CLI case per item: several components, open
// surfaces, any scale, STL soups with flipped facets, non-manifold input (repairable and not).
// Each checks the exit status, the message on stderr and the numbers in the report / metrics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "tests/cli/cli_fixture.h"
#include "tests/support/bad_meshes.h"
#include "tests/support/shared_data.h"

namespace {
using rsp::testing::CliRun;
using rsp::testing::quote;
using rsp::testing::slurp;
using Json = nlohmann::json;

struct Obj {
  std::vector<std::array<double, 3>> v;
  int quads = 0, triangles = 0;
};
Obj read_obj(const std::string& path) {
  Obj o;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag, tok;
    ls >> tag;
    if (tag == "v") {
      std::array<double, 3> p;
      ls >> p[0] >> p[1] >> p[2];
      o.v.push_back(p);
    }
    if (tag != "f") continue;
    int n = 0;
    while (ls >> tok) ++n;
    o.quads += n == 4;
    o.triangles += n == 3;
  }
  return o;
}

rsp::core::Mesh concat(const rsp::core::Mesh& a, rsp::core::Mesh b, double dx) {
  b.vertices.col(0).array() += dx;
  rsp::core::Mesh m;
  m.vertices.resize(a.num_vertices() + b.num_vertices(), 3);
  m.vertices << a.vertices, b.vertices;
  m.triangles.resize(a.num_faces() + b.num_faces(), 3);
  m.triangles << a.triangles, (b.triangles.array() + a.num_vertices()).matrix();
  return m;
}

void write_ascii_stl(const std::string& path, const rsp::core::Mesh& m) {
  std::ofstream out(path);
  out.precision(9);
  out << "solid soup\n";
  for (int f = 0; f < m.num_faces(); ++f) {
    out << "facet normal 0 0 0\n outer loop\n";
    for (int c = 0; c < 3; ++c)
      out << "  vertex " << m.vertices(m.triangles(f, c), 0) << " " << m.vertices(m.triangles(f, c), 1) << " "
          << m.vertices(m.triangles(f, c), 2) << "\n";
    out << " endloop\nendfacet\n";
  }
  out << "endsolid soup\n";
}

class CliRealWorldTest : public rsp::testing::CliScratchTest {};

TEST_F(CliRealWorldTest, SeveralComponentsAreAllRemeshed) {
  // A cube of side 2 (area 24) and one of side 1 (area 6): 120 quads split 96 + 24.
  rsp::core::Mesh small = rsp::core::make_cube(2);
  small.vertices *= 0.5;
  rsp::core::write_obj(at("two.obj"), concat(rsp::core::make_cube(4), small, 4.0));
  CliRun r = rsp("--input two.obj --output out/two_q.obj --cache-dir cache --set target.faces=120");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("2 component(s)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[component 1/2] extract"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("components 2: 2 remeshed, 0 kept as triangles (too small), 0 dropped (too small), 0 failed "
                       "and kept as triangles; 120 quads, 0 triangles (pure quad)"),
            std::string::npos) << r.err;
  const Obj o = read_obj(at("out/two_q.obj"));
  EXPECT_EQ(o.quads, 120);
  EXPECT_EQ(o.triangles, 0);
  const Json rep = Json::parse(slurp(at("out/two_q.report.json")));
  ASSERT_EQ(rep["components"].size(), 2u);
  EXPECT_EQ(rep["components"][0]["target"]["faces"], 96);
  EXPECT_EQ(rep["components"][1]["target"]["faces"], 24);
  EXPECT_EQ(rep["total"]["num_quads"], 120);
  EXPECT_EQ(rep["total"]["euler_output"], 4);
  // Not allowed: a clear rejection (exit 65).
  CliRun strict = rsp("--input two.obj --output out/s.obj --no-cache --set stages.load.allow_multiple_components=false");
  EXPECT_EQ(strict.status, 65) << strict.err;
  EXPECT_NE(strict.err.find("mesh has 2 connected components"), std::string::npos) << strict.err;
}

TEST_F(CliRealWorldTest, SharedAbc5LoadsTenComponents) {
  RSP_REQUIRE_SHARED_MESH("abc5.obj");
  CliRun r = rsp("--input " + quote(rsp::testing::shared_mesh_path("abc5.obj")) +
                 " --output o.obj --no-cache --until load");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("5080 triangles, genus 0, 10 component(s), 0 boundary loop(s)"), std::string::npos) << r.err;
}

TEST_F(CliRealWorldTest, OpenGridKeepsItsBoundaryLoop) {
  rsp::core::write_obj(at("grid.obj"), rsp::core::make_grid(8, 8, 2.0, 2.0));
  CliRun r = rsp("--input grid.obj --output out/g.obj --cache-dir cache --set target.faces=16");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json m = Json::parse(slurp(at("out/g.metrics.json")));
  EXPECT_EQ(m["boundary_loops_input"], 1);
  EXPECT_EQ(m["boundary_loops_output"], 1);
  EXPECT_EQ(m["euler_output"], 1);
  EXPECT_EQ(read_obj(at("out/g.obj")).quads, 16);
}

TEST_F(CliRealWorldTest, ScaledCopiesGiveTheSameResultUpToScale) {
  const rsp::core::Mesh cube = rsp::core::make_cube(4);
  std::vector<Obj> outs;
  const std::vector<double> scales = {1e-4, 1.0, 1e4};
  for (double s : scales) {
    rsp::core::Mesh m = cube;
    m.vertices *= s;
    const std::string name = "cube_" + std::to_string(outs.size());
    rsp::core::write_obj(at(name + ".obj"), m);
    CliRun r = rsp("--input " + name + ".obj --output out/" + name + "_q.obj --no-cache --set target.faces=96");
    ASSERT_EQ(r.status, 0) << s << "\n" << r.err;
    outs.push_back(read_obj(at("out/" + name + "_q.obj")));
  }
  for (size_t k = 0; k < outs.size(); ++k) {
    EXPECT_EQ(outs[k].quads, 96) << scales[k];
    ASSERT_EQ(outs[k].v.size(), outs[1].v.size()) << scales[k];
    // Vertex sets compared as point sets (ids may be numbered differently): symmetric nearest distance.
    double err = 0;
    for (int dir = 0; dir < 2; ++dir) {
      const Obj& a = dir ? outs[1] : outs[k];
      const Obj& b = dir ? outs[k] : outs[1];
      const double sa = dir ? 1.0 : scales[k], sb = dir ? scales[k] : 1.0;
      for (const auto& p : a.v) {
        double best = 1e300;
        for (const auto& q : b.v) {
          double d2 = 0;
          for (int d = 0; d < 3; ++d) d2 += std::pow(p[d] / sa - q[d] / sb, 2);
          best = std::min(best, d2);
        }
        err = std::max(err, std::sqrt(best));
      }
    }
    EXPECT_LT(err, 1e-9) << "scale " << scales[k] << ": max coordinate difference / scale";
  }
}

TEST_F(CliRealWorldTest, StlSoupWithFlippedFacetsIsWeldedAndReoriented) {
  rsp::core::Mesh m = rsp::core::make_cube(4);  // 98 vertices, 192 faces
  for (int f = 0; f < m.num_faces(); f += 5) std::swap(m.triangles(f, 1), m.triangles(f, 2));  // 39 facets flipped
  write_ascii_stl(at("soup.stl"), m);
  CliRun r = rsp("--input soup.stl --output out/soup_q.obj --cache-dir cache --set target.faces=96");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("STL: welded 478 duplicate corner vertices into 98 vertices"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("flipped 39 faces to a consistent orientation"), std::string::npos) << r.err;
  const Json rep = Json::parse(slurp(at("out/soup_q.report.json")));
  EXPECT_EQ(rep["stages"][0]["summary"]["vertices_welded"], 478);
  EXPECT_EQ(rep["stages"][0]["summary"]["faces_flipped"], 39);
  EXPECT_EQ(read_obj(at("out/soup_q.obj")).quads, 96);
  // A Moebius strip cannot be oriented: exit 65 naming it.
  const auto c = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_orientable, dir);
  CliRun bad = rsp("--input " + quote(c.path) + " --output out/m.obj --no-cache");
  EXPECT_EQ(bad.status, 65) << bad.err;
  EXPECT_NE(bad.err.find("error: stage load failed: " + c.path + ": non-orientable surface: connected component 0"),
            std::string::npos) << bad.err;
}

TEST_F(CliRealWorldTest, TouchingSheetsAreSplitAndAThreeFaceEdgeExits65) {
  const auto touching = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_manifold_vertex, dir);
  CliRun r = rsp("--input " + quote(touching.path) + " --output o.obj --no-cache --until load");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("split 1 non-manifold vertices (0; 0-based) into 2 vertices"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("12 vertices, 16 triangles, genus 0, 2 component(s)"), std::string::npos) << r.err;
  const auto edge = rsp::testing::write_bad_mesh(rsp::testing::BadMeshKind::non_manifold_edge, dir);
  CliRun bad = rsp("--input " + quote(edge.path) + " --output out/e.obj --no-cache");
  EXPECT_EQ(bad.status, 65) << bad.err;
  EXPECT_NE(bad.err.find("non-manifold edge between vertices 0 and 2: shared by 3 faces (0, 4, 8)"), std::string::npos)
      << bad.err;
  const Json rep = Json::parse(slurp(at("out/e.report.json")));
  EXPECT_EQ(rep["exit_code"], 65);
  EXPECT_EQ(rep["stage"], "load");
}

TEST_F(CliRealWorldTest, SharedCowVertex253IsSplit) {
  RSP_REQUIRE_SHARED_MESH("cow.obj");
  CliRun r = rsp("--input " + quote(rsp::testing::shared_mesh_path("cow.obj")) + " --output o.obj --no-cache --until load");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("split 1 non-manifold vertices (253; 0-based)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2904 vertices, 5804 triangles, genus 0, 1 component(s)"), std::string::npos) << r.err;
}

}  // namespace
