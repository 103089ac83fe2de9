// Test fixture shared by the rsp solver tests: the spherified cube with the face-axis reference
// frame (8 cones, closed surface), small enough for many solves per test.
#pragma once
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_generators.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/rsp/rsp_solver.h"

namespace rsp::testing {

struct CubeCase {
  core::Mesh mesh;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  stages::FrameField field;
};

// n segments per cube edge; the frame of each face points along the next axis after its dominant one.
inline CubeCase make_cube(int n) {
  CubeCase s;
  s.mesh = core::make_spherified_cube(n);
  core::normalize_area(s.mesh);
  s.topo = core::HalfedgeMesh(s.mesh.triangles, s.mesh.num_vertices());
  s.geom = core::compute_geometry(s.mesh, s.topo);
  std::vector<double> xi(s.topo.num_faces());
  for (int f = 0; f < s.topo.num_faces(); ++f) {
    core::Vec3 c = core::Vec3::Zero();
    for (int k = 0; k < 3; ++k) c += s.mesh.vertices.row(s.mesh.triangles(f, k)).transpose();
    int ax = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(c[k]) > std::abs(c[ax])) ax = k;
    core::Vec3 a1 = core::Vec3::Zero();
    a1[(ax + 1) % 3] = 1.0;
    xi[f] = s.geom.angle_in_face(f, a1);
  }
  s.field = stages::build_reference_frame(s.topo, s.geom, xi, {}, 0);
  return s;
}

// Start x = [u, v, theta]: u, v and theta uniform in [-1, 1] (std::mt19937(seed)).
inline std::vector<double> random_start(const CubeCase& s, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> x0(2 * s.topo.num_vertices() + s.topo.num_faces());
  for (double& x : x0) x = unit(rng);
  return x0;
}

// Start x = [u, v, theta]: u, v uniform in [-1, 1] (std::mt19937(seed)), theta = 0.
inline std::vector<double> random_uv_start(const CubeCase& s, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> x0(2 * s.topo.num_vertices() + s.topo.num_faces(), 0.0);
  for (int k = 0; k < 2 * s.topo.num_vertices(); ++k) x0[k] = unit(rng);
  return x0;
}

// Max |difference| over u, v and theta of two solutions on the same mesh.
inline double max_difference(const stages::RspSolution& a, const stages::RspSolution& b) {
  double d = 0;
  for (size_t i = 0; i < a.u.size(); ++i) d = std::max({d, std::abs(a.u[i] - b.u[i]), std::abs(a.v[i] - b.v[i])});
  for (size_t f = 0; f < a.theta.size(); ++f) d = std::max(d, std::abs(a.theta[f] - b.theta[f]));
  return d;
}

}  // namespace rsp::testing
