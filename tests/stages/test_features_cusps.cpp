// Curve ends left by the cusp handling (stages/features/feature_cusps.h, issue 8). MAMBO S5 has 12
// tangential cusps (two fillet curves meeting at 3-5 deg; the sliver between them widens quadratically:
// 0.09, 0.37, 0.81, 1.38 mean edge lengths at the first four vertices of the dropped curve). Unflagging
// only the cusp edge leaves a curve end facing a sliver a third of an edge wide (the worst rsp rows, no
// convergence); features.cusp_trim_width trims the curve until the end faces a sliver at least that wide.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <utility>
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

// New curve ends after a cusp drop: interior vertices with one constrained edge left (`after`) that
// had another count before; their smallest distance to the other curves, in mean lengths of the
// `before` constrained edges.
void measure_ends(const core::Mesh& mesh, const std::vector<char>& before_flags, const std::vector<char>& flags,
                  CuspTrim& out) {
  const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const int nv = topo.num_vertices(), ne = topo.num_edges();
  std::vector<int> before(nv, 0), after(nv, 0);
  double mean = 0.0;
  for (int e = 0; e < ne; ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    if (before_flags[e]) ++before[a], ++before[b], mean += (mesh.vertices.row(a) - mesh.vertices.row(b)).norm();
    if (flags[e]) ++after[a], ++after[b];
  }
  mean /= std::count(before_flags.begin(), before_flags.end(), 1);
  auto pos = [&](int v) { return core::Vec3(mesh.vertices.row(v).transpose()); };
  out.ends = 0;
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
}

// Input constrained edges of `mesh` without cusp handling and refinement, then drop_cusp_edges.
CuspTrim trim(const core::Mesh& mesh, double width, bool branch, bool junctions = false) {
  FeaturesOptions fo;
  fo.cusp_angle_deg = 0.0;
  fo.refine = false;
  const FeatureMesh fm = detect_features(mesh, fo);
  std::vector<char> flags = fm.edge_constrained;
  const std::vector<char> protect(flags.size(), 0);
  CuspTrim out;
  out.unflagged = drop_cusp_edges(fm.mesh, flags, protect, 15.0, branch, width, junctions);
  measure_ends(fm.mesh, fm.edge_constrained, flags, out);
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
  // With junction trimming (the default) too: S26's junction curves stop (at a junction or end) before
  // the gap reaches one edge length, so the trim falls back to the cusp edge.
  const CuspTrim junctions = trim(mesh, 1.0, false, true);
  EXPECT_EQ(junctions.unflagged, edge_only.unflagged);
  EXPECT_EQ(junctions.ends, edge_only.ends);
}

// Planar strip with a tangential cusp at the origin (spacing h = 1): curve A along y = 0 and curve B
// along y = c x^2 (c h = 0.1, the gap grows 0.1, 0.4, 0.9, 1.6 h at the first vertices, like S5's and
// S9's fillets), both from x = 0 to x = curve_end; junction: a third curve C along y = 0 for x < 0, so
// the cusp vertex has three constrained edges. The mesh spans x in [-4, 6] and six rows.
struct CuspStrip {
  core::Mesh mesh;
  std::vector<char> flags;  // #E of core::HalfedgeMesh(mesh)
};

CuspStrip cusp_strip(bool junction, int curve_end) {
  const int i0 = -4, i1 = 6, j0 = -2, j1 = 3;
  const double c = 0.1;
  auto raw = [&](int i, int j) { return (i - i0) * (j1 - j0 + 1) + (j - j0); };
  std::vector<int> id((i1 - i0 + 1) * (j1 - j0 + 1), -1);
  std::vector<core::Vec3> pos;
  for (int i = i0; i <= i1; ++i)
    for (int j = j0; j <= j1; ++j) {
      if (j == 1 && i <= 0) {  // rows 0 and 1 meet at x <= 0
        id[raw(i, j)] = id[raw(i, 0)];
        continue;
      }
      const double x = i, y = j <= 0 ? j : (j - 1) + (i > 0 ? c * x * x : 0.0);
      id[raw(i, j)] = static_cast<int>(pos.size());
      pos.push_back(core::Vec3(x, y, 0.0));
    }
  auto vid = [&](int i, int j) { return id[raw(i, j)]; };
  std::vector<std::array<int, 3>> tris;
  for (int i = i0; i < i1; ++i)
    for (int j = j0; j < j1; ++j) {
      const int p00 = vid(i, j), p10 = vid(i + 1, j), p11 = vid(i + 1, j + 1), p01 = vid(i, j + 1);
      for (const std::array<int, 3>& t : {std::array<int, 3>{p00, p10, p11}, std::array<int, 3>{p00, p11, p01}})
        if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) tris.push_back(t);
    }
  CuspStrip s;
  s.mesh.vertices.resize(static_cast<int>(pos.size()), 3);
  for (int v = 0; v < static_cast<int>(pos.size()); ++v) s.mesh.vertices.row(v) = pos[v].transpose();
  s.mesh.triangles.resize(static_cast<int>(tris.size()), 3);
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int k = 0; k < 3; ++k) s.mesh.triangles(f, k) = tris[f][k];
  std::vector<std::pair<int, int>> curve;
  for (int i = 0; i < curve_end; ++i) {
    curve.push_back({vid(i, 0), vid(i + 1, 0)});  // A
    curve.push_back({vid(i, 1), vid(i + 1, 1)});  // B
  }
  if (junction)
    for (int i = i0; i < 0; ++i) curve.push_back({vid(i, 0), vid(i + 1, 0)});  // C
  const core::HalfedgeMesh topo(s.mesh.triangles, s.mesh.num_vertices());
  s.flags.assign(topo.num_edges(), 0);
  int found = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    for (const auto& p : curve)
      if ((p.first == a && p.second == b) || (p.first == b && p.second == a)) s.flags[e] = 1, ++found;
  }
  EXPECT_EQ(found, static_cast<int>(curve.size()));
  return s;
}

CuspTrim trim_strip(const CuspStrip& s, double width, bool junctions) {
  std::vector<char> flags = s.flags;
  const std::vector<char> protect(flags.size(), 0);
  CuspTrim out;
  out.unflagged = drop_cusp_edges(s.mesh, flags, protect, 15.0, false, width, junctions);
  measure_ends(s.mesh, s.flags, flags, out);
  return out;
}

TEST(FeatureCusps, SyntheticHairpinIsTrimmedUntilTheEndFacesTheWidth) {
  const CuspStrip hairpin = cusp_strip(false, 6);
  const CuspTrim edge = trim_strip(hairpin, 0.0, true), one = trim_strip(hairpin, 1.0, true);
  // Two ends either way: the dropped curve's new end and the cusp vertex, now an end of the kept curve.
  EXPECT_EQ(edge.unflagged, 1);
  EXPECT_EQ(edge.ends, 2);
  EXPECT_LT(edge.min_end_width, 0.2);  // 0.1 h from the other curve, in mean edge lengths (about 1.1 h)
  EXPECT_EQ(one.ends, 2);
  EXPECT_GE(one.min_end_width, 1.0);
  EXPECT_LT(one.min_end_width, 1.6);   // not trimmed further than needed (the next vertex is 2.5 h away)
  EXPECT_GE(one.unflagged, 3);
  EXPECT_EQ(trim_strip(hairpin, 1.0, false).unflagged, one.unflagged);  // a hairpin: junction flag irrelevant
}

TEST(FeatureCusps, SyntheticJunctionIsTrimmedWithJunctionTrimming) {
  // S9's case: the fillet junction cusps v12/v13/v32/v45 (sector 7-11 deg, 4 constrained edges) left
  // curve ends 0.13-0.18 edge lengths from the other curve with the cusp edge alone; rsp failed at 2.1e-4.
  const CuspStrip junction = cusp_strip(true, 6), hairpin = cusp_strip(false, 6);
  const CuspTrim old_rule = trim_strip(junction, 1.0, false), new_rule = trim_strip(junction, 1.0, true);
  EXPECT_EQ(old_rule.unflagged, 1);
  EXPECT_LT(old_rule.min_end_width, 0.2);
  EXPECT_GE(new_rule.min_end_width, 1.0);
  EXPECT_EQ(new_rule.ends, 1);
  EXPECT_EQ(new_rule.unflagged, trim_strip(hairpin, 1.0, true).unflagged);  // same geometry, same trim
}

TEST(FeatureCusps, JunctionTrimThatCannotReachTheWidthKeepsTheCuspEdge) {
  // Curves A and B end 3 h from the cusp, where the gap is 0.9 h: a trim would stop at a curve end still
  // facing a sliver (S26's short junction curves), so only the cusp edge is unflagged.
  const CuspStrip junction = cusp_strip(true, 3);
  const CuspTrim t = trim_strip(junction, 1.0, true);
  EXPECT_EQ(t.unflagged, 1);
  EXPECT_LT(t.min_end_width, 0.2);
  // A hairpin of the same short curves is trimmed to its end (the hairpin rule has no reach test).
  EXPECT_EQ(trim_strip(cusp_strip(false, 3), 1.0, true).unflagged, 3);
}

TEST(FeatureCusps, MamboS9JunctionCuspEndsFaceTheTrimWidth) {
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/mambo/S9.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "shared mesh missing: " << path;
  core::Mesh mesh = core::read_mesh(path);
  core::normalize_area(mesh);
  const CuspTrim hairpins = trim(mesh, 1.0, false, false), all = trim(mesh, 1.0, false, true);
  std::printf("  S9 cusps: unflagged / ends / min end width: hairpins only %d / %d / %.2f, with junctions %d / %d / %.2f\n",
              hairpins.unflagged, hairpins.ends, hairpins.min_end_width, all.unflagged, all.ends, all.min_end_width);
  EXPECT_LT(hairpins.min_end_width, 0.5);  // the junction cusps' ends (0.13-0.18 measured)
  EXPECT_GE(all.min_end_width, 1.0);
  EXPECT_GT(all.unflagged, hairpins.unflagged);
  EXPECT_EQ(all.ends, hairpins.ends);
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
