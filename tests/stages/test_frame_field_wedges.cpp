// Narrow wedges between feature curves (stages/frame_field/wedge_turns.h, features refinement pass 3):
// a 20 deg sector between two feature rays must become a quad corner (uv angle 90 deg, the two rays
// on different axes), not collapse to zero width in uv (the cause of the fandisk and MAMBO flips).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "core/mesh_io.h"
#include "stages/frame_field/wedge_turns.h"

#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/integrate/integrate.h"
#include "stages/integrate/param_report.h"
#include "stages/rsp/rsp_solver.h"

namespace rsp::stages {
namespace {

// Planar disk: centre 0, two rings (radius 1 and 2) at angles 0, 20, 60, 100, ..., 340 degrees.
// Rays 0 and 20 deg (centre -> ring 1 -> ring 2) are user feature curves.
struct WedgeDisk {
  core::Mesh mesh;
  std::vector<std::array<int, 2>> feature_edges;
};

WedgeDisk wedge_disk() {
  std::vector<double> angles = {0.0, 20.0};
  for (double a = 60.0; a < 360.0; a += 40.0) angles.push_back(a);
  const int n = static_cast<int>(angles.size());
  WedgeDisk d;
  d.mesh.vertices.resize(1 + 2 * n, 3);
  d.mesh.vertices.row(0) << 0.0, 0.0, 0.0;
  for (int k = 0; k < n; ++k)
    for (int r = 1; r <= 2; ++r) {
      const double t = angles[k] * M_PI / 180.0;
      d.mesh.vertices.row(1 + (r - 1) * n + k) << r * std::cos(t), r * std::sin(t), 0.0;
    }
  std::vector<std::array<int, 3>> tris;
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n, a = 1 + k, b = 1 + k1, A = 1 + n + k, B = 1 + n + k1;
    tris.push_back({0, a, b});
    tris.push_back({a, A, B});
    tris.push_back({a, B, b});
  }
  d.mesh.triangles.resize(static_cast<int>(tris.size()), 3);
  for (int f = 0; f < static_cast<int>(tris.size()); ++f)
    for (int c = 0; c < 3; ++c) d.mesh.triangles(f, c) = tris[f][c];
  d.feature_edges = {{0, 1}, {1, 1 + n}, {0, 2}, {2, 2 + n}};
  return d;
}

struct WedgeRun {
  FrameFieldReport field_report;
  double sector_uv_deg = 0.0;  // uv angle at the centre between the two feature rays
  int flips = 0;
  std::vector<int> collapsed;
  bool converged = false;
};

// solve = false: the reference frame itself (u = v = theta = 0), enough to show a collapse.
WedgeRun run_wedge(double wedge_turn_angle_deg, bool solve) {
  const WedgeDisk d = wedge_disk();
  FeaturesOptions fo;
  fo.user_feature_edges = d.feature_edges;
  const FeatureMesh fm = detect_features(d.mesh, fo);
  FrameFieldOptions ffo;
  ffo.wedge_turn_angle_deg = wedge_turn_angle_deg;
  ffo.round_sector_turns = wedge_turn_angle_deg > 0.0;  // off: neither fix (rounding would also turn it)
  WedgeRun run;
  const FrameField field = compute_frame_field(fm, ffo, &run.field_report);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  RspSolution sol;
  if (solve) {
    sol = solve_rsp(topo, geom, field, fm.edge_constrained, RspOptions{});
  } else {
    sol.u.assign(topo.num_vertices(), 0.0);
    sol.v.assign(topo.num_vertices(), 0.0);
    sol.theta.assign(topo.num_faces(), 0.0);
    sol.converged = true;
  }
  run.converged = sol.converged;
  const CutGraph cut = build_cut_graph(topo, field);
  const Parameterization p =
      integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v, sol.theta);
  run.flips = compute_param_report(topo, geom, field, p, sol.u, sol.v, sol.theta).flipped_triangles;
  run.collapsed = p.collapsed_sector_vertices;
  // Walk the centre's ring ccw from the 0 deg ray (vertex 1) to the 20 deg ray (vertex 2).
  const int* ring = topo.vertex_corners_begin(0);
  const int deg = static_cast<int>(topo.vertex_corners_end(0) - ring);
  int start = 0;
  while (topo.to(ring[start]) != 1) ++start;
  for (int s = 0; s < deg; ++s) {
    const int c = ring[(start + s) % deg];
    const Eigen::Vector2d a = p.corner_uv[core::HalfedgeMesh::next(c)] - p.corner_uv[c];
    const Eigen::Vector2d b = p.corner_uv[core::HalfedgeMesh::prev(c)] - p.corner_uv[c];
    run.sector_uv_deg += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)) * 180.0 / M_PI;
    if (topo.opposite_vertex(c) == 2) break;
  }
  return run;
}

TEST(FrameFieldWedges, ReferenceFrameAlreadyOpensTheSector) {
  const WedgeRun run = run_wedge(45.0, false);
  EXPECT_NEAR(run.sector_uv_deg, 90.0, 1e-6);
  EXPECT_TRUE(run.collapsed.empty());
}

TEST(FrameFieldWedges, NarrowSectorBecomesAQuadCorner) {
  const WedgeRun run = run_wedge(45.0, true);
  std::printf("  wedge turn on: %d narrow, %d turned, %d faces; sector uv %.2f deg, flips %d, converged %d\n",
              run.field_report.num_narrow_sectors, run.field_report.num_turned_sectors,
              run.field_report.num_wedge_faces, run.sector_uv_deg, run.flips, run.converged);
  EXPECT_EQ(run.field_report.num_narrow_sectors, 1);
  EXPECT_EQ(run.field_report.num_turned_sectors, 1);
  EXPECT_GE(run.field_report.num_wedge_faces, 2);  // refinement gave the sector >= 4 faces
  ASSERT_TRUE(run.converged);
  EXPECT_NEAR(run.sector_uv_deg, 90.0, 1e-6);  // the rays are iso-lines of different axes: exact
  EXPECT_EQ(run.flips, 0);
  EXPECT_TRUE(run.collapsed.empty());
}

TEST(FrameFieldWedges, WithoutTheTurnTheSectorCollapses) {
  // Regression guard: the smoothest field turns with the rays, both get one axis, the sector is 0
  // (shown on the reference frame; the rsp solve on this field does not even converge: 200 its,
  // max|G| 0.33, measured 2026-12-15).
  const WedgeRun run = run_wedge(0.0, false);
  std::printf("  wedge turn off: sector uv %.2e deg, flips %d, reported sectors %zu\n", run.sector_uv_deg, run.flips,
              run.collapsed.size());
  EXPECT_EQ(run.field_report.num_narrow_sectors, 0);
  EXPECT_LT(std::abs(run.sector_uv_deg), 1e-6);
  ASSERT_FALSE(run.collapsed.empty());
  EXPECT_EQ(run.collapsed.front(), 0);
}

// Quarter turns of every feature sector of MAMBO M4 (four 23 deg wedges, and one 217 deg sector the
// smoothest field gives 270 deg): zero-q sectors, and sectors whose q deviates from the 3D angle by
// more than 10 deg beyond max(1, round(angle / 90 deg)).
struct SectorCensus {
  int zero = 0, worse = 0;
  size_t sectors = 0;
};

SectorCensus sector_census(const FeatureMesh& fm, const FrameFieldOptions& options) {
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  const FrameField ff = compute_frame_field(fm, options);
  SectorCensus c;
  const std::vector<FeatureSector> sectors = feature_sectors(topo, geom.corner_angle, fm.edge_constrained);
  c.sectors = sectors.size();
  for (const FeatureSector& s : sectors) {
    const int q = sector_quarter_turns(topo, ff, s);
    const int qt = std::max(1, static_cast<int>(std::lround(s.angle / (0.5 * M_PI))));
    auto dev = [&](int n) { return std::abs(s.angle - n * 0.5 * M_PI); };
    if (q < 1)
      ++c.zero;
    else if (dev(q) - dev(qt) > 10.0 * M_PI / 180.0)
      ++c.worse;
  }
  return c;
}

TEST(FrameFieldWedges, MamboM4SectorsGetTheirRoundedQuarterTurns) {
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/mambo/M4.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "shared mesh missing: " << path;
  core::Mesh mesh = core::read_mesh(path);
  core::normalize_area(mesh);
  FeaturesOptions unremeshed;  // the lens tips of M4's own triangulation (auto remeshes M4: narrow strips)
  unremeshed.remesh = FeaturesRemesh::off;
  const FeatureMesh fm = detect_features(mesh, unremeshed);
  FrameFieldOptions off, wedges_only, both;
  off.wedge_turn_angle_deg = 0.0;
  off.round_sector_turns = false;
  wedges_only.round_sector_turns = false;
  const SectorCensus c_off = sector_census(fm, off), c_wedges = sector_census(fm, wedges_only),
                     c_both = sector_census(fm, both);
  std::printf("  M4: %zu sectors; zero-q / worse-q: off %d / %d, wedge turns %d / %d, + rounding %d / %d\n",
              c_both.sectors, c_off.zero, c_off.worse, c_wedges.zero, c_wedges.worse, c_both.zero, c_both.worse);
  EXPECT_EQ(c_off.zero, 4);  // measured 2026-12-15: the four 23 deg wedges
  EXPECT_GE(c_off.worse, 1);
  EXPECT_EQ(c_wedges.zero, 0);
  EXPECT_GE(c_wedges.worse, 1);  // the 217 deg sector at the wedge vertex 41: 270 deg
  EXPECT_EQ(c_both.zero, 0);
  EXPECT_EQ(c_both.worse, 0);
}

}  // namespace
}  // namespace rsp::stages
