// Reference frame X0 from a cross field (RSP_MATH 3.4): BFS labelling, jumps, omega0, corner
// signs, cone indices.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/frame_field/reference_frame.h"
#include "tests/support/mesh_generators.h"
#include "tests/support/mesh_generators_frame.h"

namespace rsp::stages {
namespace {

struct FieldMesh {
  core::Mesh mesh;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  explicit FieldMesh(core::Mesh m) : mesh(std::move(m)), topo(mesh.triangles, mesh.num_vertices()) {
    geom = core::compute_geometry(mesh, topo);
  }
};

// Per-face angle of the projection of the world axis that is "first tangent" of the dominant
// normal axis (the cube chart axes: x-faces use y, y-faces use z, z-faces use x).
std::vector<double> cube_axis_field(const FieldMesh& s) {
  std::vector<double> xi(s.topo.num_faces());
  for (int f = 0; f < s.topo.num_faces(); ++f) {
    const core::Vec3& n = s.geom.face_normal[f];
    int a = 0;
    n.cwiseAbs().maxCoeff(&a);
    core::Vec3 w = core::Vec3::Unit((a + 1) % 3);
    w -= w.dot(n) * n;
    xi[f] = s.geom.angle_in_face(f, w);
  }
  return xi;
}

double index_sum(const FrameField& ff) {
  return std::accumulate(ff.vertex_index.begin(), ff.vertex_index.end(), 0.0);
}

// Invariants every reference frame must satisfy, whatever the field.
void expect_frame_invariants(const FieldMesh& s, const FrameField& ff) {
  const int nf = s.topo.num_faces(), ne = s.topo.num_edges();
  ASSERT_EQ(static_cast<int>(ff.face_angle.size()), nf);
  ASSERT_EQ(static_cast<int>(ff.edge_jump.size()), ne);
  ASSERT_EQ(static_cast<int>(ff.corner_sign.size()), 3 * nf);
  int tree = 0;
  for (int e = 0; e < ne; ++e) {
    EXPECT_GT(ff.edge_omega0[e], -M_PI / 4 - 1e-12) << e;
    EXPECT_LE(ff.edge_omega0[e], M_PI / 4 + 1e-12) << e;
    EXPECT_GE(ff.edge_jump[e], -2);
    EXPECT_LE(ff.edge_jump[e], 2);
    if (ff.edge_in_tree[e]) {
      ++tree;
      EXPECT_EQ(ff.edge_jump[e], 0) << "tree edge " << e << " carries a jump";
    }
    // omega0 + k pi/2 is the rotation from transported X0_f0 to X0_f1 (mod 2 pi).
    const int h0 = s.topo.edge_h0(e), h1 = s.topo.edge_h1(e);
    if (h1 < 0) continue;
    const double moved = ff.face_angle[h0 / 3] + s.geom.edge_transport[e];
    const double diff = core::wrap_angle(ff.face_angle[h1 / 3] - moved -
                                         ff.edge_omega0[e] - ff.edge_jump[e] * M_PI / 2);
    EXPECT_NEAR(diff, 0.0, 1e-9) << "edge " << e;
  }
  EXPECT_EQ(tree, nf - 1) << "BFS tree must span the dual graph";
  // Corner signs flip exactly across odd-jump edges, except where a ring closes at an odd cone.
  for (int v = 0; v < s.topo.num_vertices(); ++v) {
    const std::vector<int> ring = s.topo.vertex_corners(v);
    int flips = 0;
    for (size_t i = 0; i < ring.size(); ++i) {
      const int hin = core::HalfedgeMesh::prev(ring[i]);
      if (s.topo.twin(hin) < 0) continue;
      const int next = ring[(i + 1) % ring.size()];
      const int expected = ff.corner_sign[ring[i]] * ((ff.edge_jump[s.topo.edge(hin)] % 2) ? -1 : 1);
      if (ff.corner_sign[next] != expected) ++flips;
    }
    EXPECT_EQ(flips, ff.vertex_odd_cone[v] ? 1 : 0) << "vertex " << v;
    EXPECT_EQ(ff.corner_sign[ring[0]], 1);
  }
  // Indices are multiples of 1/4 and sum to chi (discrete Gauss-Bonnet + Poincare-Hopf).
  for (int v = 0; v < s.topo.num_vertices(); ++v) {
    if (!s.topo.is_boundary_vertex(v)) {
      EXPECT_EQ(4.0 * ff.vertex_index[v], std::round(4.0 * ff.vertex_index[v])) << v;
    }
  }
  EXPECT_NEAR(index_sum(ff), s.topo.euler_characteristic(), 1e-9);
  // Odd cones are exactly the interior vertices whose 4 * index is odd.
  for (int v = 0; v < s.topo.num_vertices(); ++v) {
    if (s.topo.is_boundary_vertex(v)) continue;
    const int q = static_cast<int>(std::lround(4.0 * ff.vertex_index[v]));
    EXPECT_EQ(ff.vertex_odd_cone[v] != 0, (q % 2) != 0) << "vertex " << v;
  }
}

TEST(ReferenceFrame, SpherifiedCubeHasEightQuarterCones) {
  FieldMesh s(core::make_spherified_cube(8));
  const FrameField ff = build_reference_frame(s.topo, s.geom, cube_axis_field(s), {});
  expect_frame_invariants(s, ff);
  ASSERT_EQ(ff.cones.size(), 8u);
  for (int v : ff.cones) {
    EXPECT_DOUBLE_EQ(ff.vertex_index[v], 0.25);
    EXPECT_NEAR(s.mesh.vertices.row(v).cwiseAbs().minCoeff(), 1.0 / std::sqrt(3.0), 1e-9)
        << "cone " << v << " is not a cube corner";
  }
  EXPECT_EQ(std::count(ff.vertex_odd_cone.begin(), ff.vertex_odd_cone.end(), 1), 8);
  EXPECT_TRUE(ff.boundary_cones.empty());
}

TEST(ReferenceFrame, RelabellingTheInputDoesNotChangeTheFrame) {
  FieldMesh s(core::make_spherified_cube(6));
  std::vector<double> xi = cube_axis_field(s);
  const FrameField a = build_reference_frame(s.topo, s.geom, xi, {});
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> quarter(-5, 5);
  for (double& x : xi) x += quarter(rng) * M_PI / 2;
  const FrameField b = build_reference_frame(s.topo, s.geom, xi, {});
  for (int f = 0; f < s.topo.num_faces(); ++f)
    EXPECT_NEAR(core::wrap_angle(a.face_angle[f] - b.face_angle[f]), 0.0, 1e-12) << f;
  EXPECT_EQ(a.edge_jump, b.edge_jump);
  EXPECT_EQ(a.cones, b.cones);
}

TEST(ReferenceFrame, RandomFieldOnTorusSumsToZero) {
  FieldMesh s(core::make_torus(24, 12));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::vector<double> xi(s.topo.num_faces());
  for (double& x : xi) x = angle(rng);
  const FrameField ff = build_reference_frame(s.topo, s.geom, xi, {}, 17);
  expect_frame_invariants(s, ff);
  EXPECT_EQ(s.topo.euler_characteristic(), 0);
  EXPECT_GT(ff.cones.size(), 10u) << "a random field must have many singularities";
  EXPECT_GT(std::count_if(ff.edge_jump.begin(), ff.edge_jump.end(), [](int k) { return k != 0; }), 0);
  const double d = core::wrap_angle(ff.face_angle[17] - xi[17]) / (M_PI / 2);
  EXPECT_NEAR(d, std::round(d), 1e-12) << "seed keeps one of its four directions";
  EXPECT_GT(ff.face_angle[17], -M_PI / 4);
  EXPECT_LE(ff.face_angle[17], M_PI / 4);
}

TEST(ReferenceFrame, RandomFieldOnDoubleTorusSumsToChi) {
  FieldMesh s(testing::make_voxel_double_torus(2, 3));
  ASSERT_EQ(s.topo.euler_characteristic(), -2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::vector<double> xi(s.topo.num_faces());
  for (double& x : xi) x = angle(rng);
  const FrameField ff = build_reference_frame(s.topo, s.geom, xi, {});
  expect_frame_invariants(s, ff);
}

TEST(ReferenceFrame, PlanarGridAlignedFieldHasNoInteriorCones) {
  FieldMesh s(core::make_grid(10, 10, 1.0, 1.0, 0.2));
  std::vector<double> xi(s.topo.num_faces());
  for (int f = 0; f < s.topo.num_faces(); ++f) xi[f] = s.geom.angle_in_face(f, core::Vec3::UnitX());
  std::vector<char> constrained(s.topo.num_edges(), 0);
  for (int e = 0; e < s.topo.num_edges(); ++e) constrained[e] = s.topo.is_boundary_edge(e);
  const FrameField ff = build_reference_frame(s.topo, s.geom, xi, constrained);
  expect_frame_invariants(s, ff);
  double max_omega = 0.0;
  for (double w : ff.edge_omega0) max_omega = std::max(max_omega, std::abs(w));
  EXPECT_LT(max_omega, 1e-12);
  EXPECT_TRUE(ff.cones.empty());
  // The four square corners are the boundary cones, +1/4 each (boundary turning pi/2).
  ASSERT_EQ(ff.boundary_cones.size(), 4u);
  for (int v : ff.boundary_cones) EXPECT_DOUBLE_EQ(ff.vertex_index[v], 0.25);
  int fixed = 0;
  for (int f = 0; f < s.topo.num_faces(); ++f) {
    bool touches = false;
    for (int c = 0; c < 3; ++c) touches |= s.topo.twin(3 * f + c) < 0;
    EXPECT_EQ(ff.face_fixed[f] != 0, touches) << f;
    fixed += ff.face_fixed[f];
  }
  EXPECT_GE(fixed, 36);
}

TEST(ReferenceFrame, RejectsSizeMismatch) {
  FieldMesh s(core::make_icosphere(1));
  try {
    build_reference_frame(s.topo, s.geom, std::vector<double>(3, 0.0), {});
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("80 faces"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsp::stages
