// Degenerate uv faces in the IGM checker (issue 5, goal 3): three distinct collinear corners are a
// limit of positive triangles that extract handles exactly, so they are accepted on request (angle
// sums still checked) unless a corner is a cone; coincident corners and flips never are.
#include <gtest/gtest.h>

#include "core/exact_predicates.h"
#include "core/halfedge.h"
#include "quantize/igm_assemble.h"
#include "quantize/igm_validity.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

IntegerGridMap igm_from(const SeamlessMap& m) {
  const core::HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
  return assemble_integer_grid_map(m.mesh, topo, m.corner_uv, m.edge_rotation, m.edge_feature,
                                   m.vertex_index_quarters, 1e-9);
}

// Moves every corner of vertex v to p.
void move_vertex(IntegerGridMap& m, const core::HalfedgeMesh& topo, int v, const Eigen::Vector2d& p) {
  for (const int c : topo.vertex_corners(v)) m.corner_uv[c] = p;
}

int count_sign(const IntegerGridMap& m, int sign) {
  int n = 0;
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    n += core::orient2d_sign(m.corner_uv[3 * f], m.corner_uv[3 * f + 1], m.corner_uv[3 * f + 2]) == sign;
  return n;
}

TEST(IgmCollinearFaces, DistinctCollinearCornersAreAcceptedOnRequest) {
  const IntegerGridMap good = igm_from(testing::make_grid_seamless_map(4, 4, 4.0, 4.0, 1.0));
  const core::HalfedgeMesh topo(good.mesh.triangles, good.mesh.num_vertices());
  ASSERT_TRUE(check_integer_grid_map(good).valid);
  // An interior vertex moved to the midpoint of the opposite edge of one of its faces: that face
  // collapses onto a segment (angle pi at the vertex), the others stay positive.
  bool found = false;
  for (int v = 0; v < good.mesh.num_vertices() && !found; ++v) {
    if (topo.is_boundary_vertex(v)) continue;
    for (const int c : topo.vertex_corners(v)) {
      IntegerGridMap m = good;
      const Eigen::Vector2d mid =
          0.5 * (good.corner_uv[core::HalfedgeMesh::next(c)] + good.corner_uv[core::HalfedgeMesh::prev(c)]);
      move_vertex(m, topo, v, mid);
      if (count_sign(m, -1) != 0 || count_sign(m, 0) != 1) continue;
      const int a = topo.from(core::HalfedgeMesh::next(c)), b = topo.from(core::HalfedgeMesh::prev(c));
      if (good.vertex_index_quarters[a] != 0 || good.vertex_index_quarters[b] != 0) {
        // a collinear face at a (grid corner) cone is never accepted: its sectors must stay open
        const IgmValidity at_cone = check_integer_grid_map(m, 1e-6, true);
        EXPECT_FALSE(at_cone.valid);
        EXPECT_EQ(at_cone.num_collinear_faces, 0);
        EXPECT_EQ(at_cone.num_non_positive_faces, 1);
        continue;
      }
      found = true;
      const IgmValidity strict = check_integer_grid_map(m);
      EXPECT_FALSE(strict.valid);
      EXPECT_EQ(strict.num_non_positive_faces, 1);
      EXPECT_EQ(strict.num_collinear_faces, 1);
      EXPECT_EQ(strict.num_coincident_faces, 0);
      EXPECT_EQ(strict.num_negative_faces, 0);
      const IgmValidity lenient = check_integer_grid_map(m, 1e-6, true);
      EXPECT_TRUE(lenient.valid) << lenient.summary();
      EXPECT_EQ(lenient.num_collinear_faces, 1);
      EXPECT_EQ(lenient.num_bad_angle_sums, 0);  // the pi at the moved vertex closes its 2 pi
      EXPECT_EQ(lenient.expected_quads, 16);
      break;
    }
  }
  ASSERT_TRUE(found) << "no interior vertex with a collinear-only move";
}

TEST(IgmCollinearFaces, CoincidentCornersAndFlipsStayInvalid) {
  const IntegerGridMap good = igm_from(testing::make_grid_seamless_map(4, 4, 4.0, 4.0, 1.0));
  const core::HalfedgeMesh topo(good.mesh.triangles, good.mesh.num_vertices());
  int v = 0;
  while (topo.is_boundary_vertex(v)) ++v;
  {  // vertex onto a neighbour: its two faces along that edge have coincident corners
    IntegerGridMap m = good;
    const int c = topo.vertex_corners(v).front();
    move_vertex(m, topo, v, good.corner_uv[core::HalfedgeMesh::next(c)]);
    const IgmValidity r = check_integer_grid_map(m, 1e-6, true);
    EXPECT_FALSE(r.valid);
    EXPECT_GE(r.num_coincident_faces, 2);
  }
  {  // vertex pushed past the midpoint of an opposite edge: a flip, not accepted
    IntegerGridMap m = good;
    const int c = topo.vertex_corners(v).front();
    const Eigen::Vector2d a = good.corner_uv[core::HalfedgeMesh::next(c)], b = good.corner_uv[core::HalfedgeMesh::prev(c)];
    const Eigen::Vector2d mid = 0.5 * (a + b);
    move_vertex(m, topo, v, mid + 0.25 * (mid - good.corner_uv[c]));
    const IgmValidity r = check_integer_grid_map(m, 1e-6, true);
    EXPECT_FALSE(r.valid);
    EXPECT_GE(r.num_negative_faces, 1);
    EXPECT_EQ(r.num_collinear_faces, 0);
  }
}

}  // namespace
}  // namespace rsp::quantize
