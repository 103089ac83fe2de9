// Mesh core: topology counts, Euler characteristic, genus, boundary loops, Gauss-Bonnet,
// cotan Laplacian exactness on linear functions, ring order, orientation and error paths.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh_generators.h"

using namespace rsp::core;

namespace {

struct Expected {
  const char* name;
  Mesh mesh;
  int v, e, f, chi, genus, loops;
};

std::vector<Expected> generated_meshes() {
  // V/E/F computed by hand from each construction.
  return {
      {"icosphere2", make_icosphere(2), 162, 480, 320, 2, 0, 0},
      {"torus12x8", make_torus(12, 8), 96, 288, 192, 0, 1, 0},
      {"cylinder10x4", make_open_cylinder(10, 4), 50, 130, 80, 0, 0, 2},
      {"disk3", make_disk(3), 37, 90, 54, 1, 0, 1},
      {"cube3", make_cube(3), 56, 162, 108, 2, 0, 0},
  };
}

double total_gaussian_curvature(const Geometry& g) {
  return std::accumulate(g.angle_defect.begin(), g.angle_defect.end(), 0.0);
}

}  // namespace

TEST(MeshCore, CountsEulerGenusBoundary) {
  for (const auto& m : generated_meshes()) {
    SCOPED_TRACE(m.name);
    HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
    EXPECT_EQ(topo.num_vertices(), m.v);
    EXPECT_EQ(topo.num_edges(), m.e);
    EXPECT_EQ(topo.num_faces(), m.f);
    EXPECT_EQ(topo.euler_characteristic(), m.chi);
    EXPECT_EQ(topo.genus(), m.genus);
    EXPECT_EQ(topo.num_boundary_loops(), m.loops);
    EXPECT_EQ(topo.num_components(), 1);
  }
}

TEST(MeshCore, GaussBonnetTo1e10) {
  for (const auto& m : generated_meshes()) {
    SCOPED_TRACE(m.name);
    HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
    Geometry g = compute_geometry(m.mesh, topo);
    // Sum of angle defects (interior 2pi - sum, boundary pi - sum) = 2 pi chi.
    EXPECT_NEAR(total_gaussian_curvature(g), 2 * M_PI * topo.euler_characteristic(), 1e-10);
  }
}

TEST(MeshCore, HalfedgeInvariants) {
  for (const auto& m : generated_meshes()) {
    SCOPED_TRACE(m.name);
    HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
    int boundary_halfedges = 0;
    for (int h = 0; h < topo.num_halfedges(); ++h) {
      const int t = topo.twin(h);
      if (t < 0) {
        ++boundary_halfedges;
        EXPECT_EQ(topo.edge_h0(topo.edge(h)), h);  // h0 is the interior halfedge
        continue;
      }
      EXPECT_EQ(topo.twin(t), h);
      EXPECT_EQ(topo.from(t), topo.to(h));
      EXPECT_EQ(topo.to(t), topo.from(h));
      EXPECT_EQ(topo.edge(t), topo.edge(h));
      EXPECT_EQ(topo.edge_sign(h), -topo.edge_sign(t));
    }
    int loop_halfedges = 0;
    for (const auto& loop : topo.boundary_loops()) {
      loop_halfedges += static_cast<int>(loop.size());
      for (size_t i = 0; i < loop.size(); ++i)
        EXPECT_EQ(topo.to(loop[i]), topo.from(loop[(i + 1) % loop.size()]));
    }
    EXPECT_EQ(loop_halfedges, boundary_halfedges);
  }
}

TEST(MeshCore, VertexRingsAreCcwAndComplete) {
  for (const auto& m : generated_meshes()) {
    SCOPED_TRACE(m.name);
    HalfedgeMesh topo(m.mesh.triangles, m.mesh.num_vertices());
    Geometry g = compute_geometry(m.mesh, topo);
    int total = 0;
    for (int v = 0; v < topo.num_vertices(); ++v) {
      const auto ring = topo.vertex_corners(v);
      total += static_cast<int>(ring.size());
      for (size_t i = 0; i < ring.size(); ++i) {
        EXPECT_EQ(topo.from(ring[i]), v);
        if (i + 1 < ring.size()) {
          // consecutive corners: the incoming halfedge of one is the twin of the next's outgoing
          EXPECT_EQ(topo.twin(HalfedgeMesh::prev(ring[i])), ring[i + 1]);
        }
      }
      if (topo.is_boundary_vertex(v)) {
        EXPECT_LT(topo.twin(ring.front()), 0);                      // most-cw corner first
        EXPECT_LT(topo.twin(HalfedgeMesh::prev(ring.back())), 0);   // ends at the other boundary edge
      } else {
        EXPECT_EQ(topo.twin(HalfedgeMesh::prev(ring.back())), ring.front());
        // ccw about the normal: consecutive outgoing edges turn positively about the vertex normal
        const Vec3 x = m.mesh.vertices.row(v).transpose();
        const Vec3 a = m.mesh.vertices.row(topo.to(ring[0])).transpose() - x;
        const Vec3 b = m.mesh.vertices.row(topo.to(ring[1 % ring.size()])).transpose() - x;
        EXPECT_GT(a.cross(b).dot(g.face_normal[HalfedgeMesh::face(ring[0])]), 0.0);
      }
    }
    EXPECT_EQ(total, topo.num_halfedges());
  }
}

TEST(MeshCore, CotanLaplacianOfLinearFunctionVanishesInside) {
  Mesh grid = make_grid(9, 7, 1.0, 0.8, 0.3);  // jittered, so cotans are not all equal
  HalfedgeMesh topo(grid.triangles, grid.num_vertices());
  Geometry g = compute_geometry(grid, topo);
  auto lin = [&](int v) { return 0.7 * grid.vertices(v, 0) - 1.3 * grid.vertices(v, 1) + 0.2; };
  std::vector<double> lap(topo.num_vertices(), 0.0);
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h = topo.edge_h0(e), i = topo.from(h), j = topo.to(h);
    const double d = g.edge_cot_weight[e] * (lin(j) - lin(i));
    lap[i] += d;
    lap[j] -= d;
  }
  int interior = 0;
  double max_abs = 0.0;
  for (int v = 0; v < topo.num_vertices(); ++v)
    if (!topo.is_boundary_vertex(v)) {
      ++interior;
      max_abs = std::max(max_abs, std::abs(lap[v]));
    }
  EXPECT_EQ(interior, 8 * 6);
  EXPECT_LT(max_abs, 1e-13);
  // and it is not trivially zero on the boundary
  double boundary_max = 0.0;
  for (int v = 0; v < topo.num_vertices(); ++v)
    if (topo.is_boundary_vertex(v)) boundary_max = std::max(boundary_max, std::abs(lap[v]));
  EXPECT_GT(boundary_max, 1e-3);
}

TEST(MeshCore, AreasAnglesAndBases) {
  Mesh cube = make_cube(2);
  HalfedgeMesh topo(cube.triangles, cube.num_vertices());
  Geometry g = compute_geometry(cube, topo);
  EXPECT_NEAR(g.total_area, 24.0, 1e-12);
  EXPECT_NEAR(std::accumulate(g.vertex_area.begin(), g.vertex_area.end(), 0.0), 24.0, 1e-12);
  for (int f = 0; f < topo.num_faces(); ++f) {
    EXPECT_NEAR(g.corner_angle[3 * f] + g.corner_angle[3 * f + 1] + g.corner_angle[3 * f + 2], M_PI, 1e-14);
    EXPECT_NEAR(g.face_basis_x[f].dot(g.face_basis_y[f]), 0.0, 1e-15);
    EXPECT_NEAR(g.face_basis_x[f].cross(g.face_basis_y[f]).dot(g.face_normal[f]), 1.0, 1e-14);
    // outward normals on the cube: normal points away from the centre
    const Vec3 c = (cube.vertices.row(cube.triangles(f, 0)) + cube.vertices.row(cube.triangles(f, 1)) +
                    cube.vertices.row(cube.triangles(f, 2))).transpose() / 3.0;
    EXPECT_GT(g.face_normal[f].dot(c), 0.0);
    // halfedge directions: the angle beta_h reproduces the 3D direction of h
    for (int c2 = 0; c2 < 3; ++c2) {
      const int h = 3 * f + c2;
      const Vec3 d = (cube.vertices.row(topo.to(h)) - cube.vertices.row(topo.from(h))).transpose().normalized();
      EXPECT_NEAR((g.vector_in_face(f, g.halfedge_angle[h]) - d).norm(), 0.0, 1e-14);
    }
  }
  // Corners of the cube: defect pi/2; edge vertices and face vertices: 0.
  int corners = 0;
  for (int v = 0; v < topo.num_vertices(); ++v) {
    if (std::abs(g.angle_defect[v] - M_PI / 2) < 1e-12) ++corners;
    else EXPECT_NEAR(g.angle_defect[v], 0.0, 1e-12);
  }
  EXPECT_EQ(corners, 8);
}

TEST(MeshCore, TransportIsRigidAcrossFlatHinge) {
  // On a planar mesh Levi-Civita transport is the identity in 3D: an angle transported across an
  // edge must give the same 3D vector in the neighbouring face.
  Mesh grid = make_grid(5, 4, 1.0, 1.0, 0.25);
  HalfedgeMesh topo(grid.triangles, grid.num_vertices());
  Geometry g = compute_geometry(grid, topo);
  int checked = 0;
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.is_boundary_edge(e)) continue;
    const int f0 = HalfedgeMesh::face(topo.edge_h0(e)), f1 = HalfedgeMesh::face(topo.edge_h1(e));
    const double p = 0.37;
    EXPECT_NEAR((g.vector_in_face(f0, p) - g.vector_in_face(f1, p + g.edge_transport[e])).norm(), 0.0, 1e-13);
    ++checked;
  }
  EXPECT_GT(checked, 40);
}

TEST(MeshCore, TransportKeepsAngleToHingeOnCurvedMesh) {
  Mesh sphere = make_icosphere(1);
  HalfedgeMesh topo(sphere.triangles, sphere.num_vertices());
  Geometry g = compute_geometry(sphere, topo);
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const int f0 = HalfedgeMesh::face(h0), f1 = HalfedgeMesh::face(h1);
    const Vec3 axis = (sphere.vertices.row(topo.to(h0)) - sphere.vertices.row(topo.from(h0))).transpose().normalized();
    const double p = -1.1;
    const Vec3 a = g.vector_in_face(f0, p), b = g.vector_in_face(f1, p + g.edge_transport[e]);
    EXPECT_NEAR(a.dot(axis), b.dot(axis), 1e-13);  // same component along the hinge
  }
}

TEST(MeshCore, ErrorsOnNonManifoldAndOrientation) {
  // Three triangles on one edge.
  MatX3i fan(3, 3);
  fan << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  try {
    HalfedgeMesh topo(fan, 5);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("non-manifold edge (0, 1)"), std::string::npos) << e.what();
  }
  // Two triangles traversing the shared edge the same way.
  MatX3i flip(2, 3);
  flip << 0, 1, 2, 0, 1, 3;
  try {
    HalfedgeMesh topo(flip, 4);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("inconsistent orientation"), std::string::npos) << e.what();
  }
  // Bow-tie: two triangles sharing only vertex 0.
  MatX3i bowtie(2, 3);
  bowtie << 0, 1, 2, 0, 3, 4;
  try {
    HalfedgeMesh topo(bowtie, 5);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::bad_input_data);
    EXPECT_NE(std::string(e.what()).find("non-manifold vertex 0"), std::string::npos) << e.what();
  }
}

TEST(MeshCore, NormalizeAreaKeepsTransform) {
  Mesh m = make_torus(10, 6, 3.0, 1.0);
  Mesh original = m;
  for (int v = 0; v < m.num_vertices(); ++v) m.vertices.row(v) += Eigen::RowVector3d(5, -2, 7);
  Mesh shifted = m;
  NormalizeTransform t = normalize_area(m);
  HalfedgeMesh topo(m.triangles, m.num_vertices());
  EXPECT_NEAR(compute_geometry(m, topo).total_area, 1.0, 1e-12);
  double back = 0.0;
  for (int v = 0; v < m.num_vertices(); ++v)
    back = std::max(back, (t.to_user(m.vertices.row(v).transpose()) - shifted.vertices.row(v).transpose()).norm());
  EXPECT_LT(back, 1e-12);
  EXPECT_NEAR(t.translation.x(), 5.0, 1e-9);  // torus is symmetric: centroid at the shift
}
