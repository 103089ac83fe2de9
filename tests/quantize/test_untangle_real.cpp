// Untangler on a real seamless map (spot through integrate, QUANTIZE_EXTRACT.md 6.2 step 4, 6.4):
// folds pushed into the map far from the cut are untangled in the reduced variables, so the map
// stays exactly seamless and aligned; quantizing the untangled map gives a valid IGM.
#include <gtest/gtest.h>

#include <cmath>

#include "core/exact_predicates.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "quantize/disk_charts.h"
#include "quantize/from_integrate.h"
#include "quantize/quantize.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/integrate/integrate.h"
#include "stages/rsp/rsp_solver.h"
#include "tests/quantize/seamless_map_of_mesh.h"

namespace rsp::quantize {
namespace {

int count_non_positive(const SeamlessMap& m) {
  int n = 0;
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    n += core::orient2d_sign(m.corner_uv[3 * f], m.corner_uv[3 * f + 1], m.corner_uv[3 * f + 2]) <= 0;
  return n;
}

SeamlessMap spot_seamless_map() { return rsp::testing::seamless_map_of_mesh("examples/spot.obj"); }

TEST(UntangleReal, SpotFoldsAreRemovedAndTheMapStaysSeamless) {
  SeamlessMap map = spot_seamless_map();
  const core::HalfedgeMesh topo(map.mesh.triangles, map.mesh.num_vertices());
  DiskCharts ch = build_disk_charts(map, topo);
  map.corner_uv = ch.corner_uv;  // glued charts: one uv per disk vertex away from the cut
  map.edge_rotation = ch.edge_rotation;
  const int clean = count_non_positive(map);
  // Push 5 regular vertices whose corners all share one disk vertex (not on the cut) across their
  // one-ring: 1.5 x the mean one-ring edge along u.
  std::vector<char> on_cut(map.mesh.num_vertices(), 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (ch.edge_cut[e]) on_cut[topo.from(topo.edge_h0(e))] = on_cut[topo.to(topo.edge_h0(e))] = 1;
  int pushed = 0;
  for (int v = 7; v < map.mesh.num_vertices() && pushed < 5; v += map.mesh.num_vertices() / 7) {
    if (on_cut[v] || map.vertex_index_quarters[v] != 0 || topo.is_boundary_vertex(v)) continue;
    double len = 0.0;
    int n = 0;
    for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c, ++n)
      len += (ch.corner_uv[core::HalfedgeMesh::next(*c)] - ch.corner_uv[*c]).norm();
    for (const int* c = topo.vertex_corners_begin(v); c != topo.vertex_corners_end(v); ++c)
      map.corner_uv[*c].x() += 1.5 * len / n;
    ++pushed;
  }
  ASSERT_EQ(pushed, 5);
  const int folded = count_non_positive(map);
  ASSERT_GT(folded, clean + 4) << "the pushes must fold triangles";
  const UntangleReport rep = untangle_seamless_map(map);
  EXPECT_EQ(rep.flips_before, folded);
  EXPECT_EQ(rep.flips_after, 0) << rep.summary();
  EXPECT_EQ(count_non_positive(map), 0);
  ASSERT_FALSE(rep.passes.empty());
  EXPECT_EQ(rep.passes.front().region, "ring 2");
  // Seamless to round-off: the transitions read at the two endpoints of every edge agree.
  const DiskCharts after = build_disk_charts(map, topo);
  EXPECT_LE(after.max_seam_residual, 1e-12);
  // And it quantizes to a valid IGM.
  QuantizeOptions o;
  o.target_faces = 4000;
  const QuantizeResult r = quantize_seamless_map(map, o);
  EXPECT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_EQ(r.report.flips_before, 0);
  EXPECT_NEAR(double(r.report.expected_quads), 4000.0, 0.15 * 4000.0);
}

}  // namespace
}  // namespace rsp::quantize
