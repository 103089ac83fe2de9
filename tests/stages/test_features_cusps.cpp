// Curve ends left by the cusp handling (stages/features/feature_cusps.h, issue 8). MAMBO S5 has 12
// tangential cusps (two fillet curves meeting at 3-5 deg; the sliver between them widens quadratically:
// 0.09, 0.37, 0.81, 1.38 mean edge lengths at the first four vertices of the dropped curve). Unflagging
// only the cusp edge leaves a curve end facing a sliver a third of an edge wide (the worst rsp rows, no
// convergence); features.cusp_trim_width trims the curve until the end faces a sliver at least that wide.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "stages/features/feature_cusps.h"
#include "stages/features/features.h"

namespace rsp::stages {
namespace {

struct CuspTrim {
  int unflagged = 0;
  int ends = 0;                 // new curve ends (interior vertices with one constrained edge left)
  double min_end_width = 0.0;   // smallest distance from a new end to the other curves, in mean edge lengths
};

// Input constrained edges of `mesh` without cusp handling and refinement, then drop_cusp_edges.
CuspTrim trim(const core::Mesh& mesh, double width, bool branch) {
  FeaturesOptions fo;
  fo.cusp_angle_deg = 0.0;
  fo.refine = false;
  const FeatureMesh fm = detect_features(mesh, fo);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  std::vector<char> flags = fm.edge_constrained;
  const std::vector<char> protect(flags.size(), 0);
  CuspTrim out;
  out.unflagged = drop_cusp_edges(fm.mesh, flags, protect, 15.0, branch, width);
  const int nv = topo.num_vertices(), ne = topo.num_edges();
  std::vector<int> before(nv, 0), after(nv, 0);
  double mean = 0.0;
  for (int e = 0; e < ne; ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    if (fm.edge_constrained[e]) ++before[a], ++before[b], mean += (fm.mesh.vertices.row(a) - fm.mesh.vertices.row(b)).norm();
    if (flags[e]) ++after[a], ++after[b];
  }
  mean /= std::count(fm.edge_constrained.begin(), fm.edge_constrained.end(), 1);
  auto pos = [&](int v) { return core::Vec3(fm.mesh.vertices.row(v).transpose()); };
  out.min_end_width = std::numeric_limits<double>::infinity();
  for (int w = 0; w < nv; ++w) {
    if (after[w] != 1 || before[w] == 1 || topo.is_boundary_vertex(w)) continue;
    ++out.ends;
    // w's own curve: from w through vertices with two constrained edges, up to a junction or end.
    std::vector<char> own(ne, 0);
    int cur = -1, x = w;
    for (int step = 0; step < 100000; ++step) {
      int next = -1;
      for (int e = 0; e < ne && next < 0; ++e) {
        if (!flags[e] || e == cur || own[e]) continue;
        const int h = topo.edge_h0(e);
        if (topo.from(h) == x || topo.to(h) == x) next = e;
      }
      if (next < 0) break;
      own[next] = 1;
      const int h = topo.edge_h0(next);
      x = topo.from(h) == x ? topo.to(h) : topo.from(h);
      cur = next;
      if (after[x] != 2) break;
    }
    double d = std::numeric_limits<double>::infinity();
    for (int e = 0; e < ne; ++e) {
      if (!flags[e] || own[e]) continue;
      const core::Vec3 a = pos(topo.from(topo.edge_h0(e))), s = pos(topo.to(topo.edge_h0(e))) - a;
      const double t = std::clamp((pos(w) - a).dot(s) / s.squaredNorm(), 0.0, 1.0);
      d = std::min(d, (pos(w) - (a + t * s)).norm());
    }
    out.min_end_width = std::min(out.min_end_width, d / mean);
  }
  return out;
}

TEST(FeatureCusps, TrimmedCurveEndsFaceASliverAtLeastTheTrimWidth) {
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/mambo/S5.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "shared mesh missing: " << path;
  core::Mesh mesh = core::read_mesh(path);
  core::normalize_area(mesh);
  const CuspTrim edge_only = trim(mesh, 0.0, false), one = trim(mesh, 1.0, false), two = trim(mesh, 2.0, false),
                 branch = trim(mesh, 0.0, true);
  std::printf("  S5 cusps: unflagged edges / new ends / min end width (mean edge lengths): edge only %d / %d / %.2f, "
              "trim 1: %d / %d / %.2f, trim 2: %d / %d / %.2f, whole branch %d\n",
              edge_only.unflagged, edge_only.ends, edge_only.min_end_width, one.unflagged, one.ends, one.min_end_width,
              two.unflagged, two.ends, two.min_end_width, branch.unflagged);
  EXPECT_EQ(edge_only.unflagged, 12);         // one edge per cusp
  EXPECT_LT(edge_only.min_end_width, 0.5);    // the end faces a sliver a fraction of an edge wide
  EXPECT_EQ(one.ends, edge_only.ends);        // the same curves end, further from the cusp
  EXPECT_GE(one.min_end_width, 1.0);
  EXPECT_GE(two.min_end_width, 2.0);
  EXPECT_GT(one.unflagged, edge_only.unflagged);
  EXPECT_GT(two.unflagged, one.unflagged);
  EXPECT_LT(two.unflagged, branch.unflagged / 2);  // a few edges per cusp, not whole branches
}

TEST(FeatureCusps, JunctionCuspsAreNotTrimmed) {
  // MAMBO S26's cusps sit at junctions (3 or 4 constrained edges, sliver 0.03-0.43 edge lengths wide
  // one edge away): only the cusp edge is unflagged there, trim or not (trimming one more edge at a
  // junction cusp of S26 made rsp fail: max|G| 0.13). S5's hairpins are trimmed (test above).
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/mambo/S26.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "shared mesh missing: " << path;
  core::Mesh mesh = core::read_mesh(path);
  core::normalize_area(mesh);
  const CuspTrim edge_only = trim(mesh, 0.0, false), one = trim(mesh, 1.0, false);
  EXPECT_GT(edge_only.unflagged, 0);
  EXPECT_EQ(one.unflagged, edge_only.unflagged);
  EXPECT_EQ(one.ends, edge_only.ends);
}

TEST(FeatureCusps, NegativeTrimWidthIsABadConfig) {
  core::Mesh mesh;
  mesh.vertices.resize(3, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  mesh.triangles.resize(1, 3);
  mesh.triangles << 0, 1, 2;
  FeaturesOptions fo;
  fo.cusp_trim_width = -1.0;
  try {
    detect_features(mesh, fo);
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_config);
    EXPECT_NE(std::string(e.what()).find("cusp_trim_width"), std::string::npos);
  }
}

}  // namespace
}  // namespace rsp::stages
