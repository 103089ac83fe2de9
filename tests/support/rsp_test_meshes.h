// Test meshes of the numpy prototype (shared/prototype/meshes.py) ported for the rsp tests:
// same vertex order and triangles (jitter uses a deterministic hash instead of numpy's RNG).
#pragma once
#include <array>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "core/mesh.h"

namespace rsp::test {

// Vertex dedup by rounding to 1e-9 (meshes.py vid()).
struct VertexPool {
  std::map<std::tuple<long long, long long, long long>, int> ids;
  std::vector<core::Vec3> x;
  int id(const core::Vec3& p) {
    auto key = std::make_tuple(std::llround(p.x() * 1e9), std::llround(p.y() * 1e9), std::llround(p.z() * 1e9));
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    ids.emplace(key, static_cast<int>(x.size()));
    x.push_back(p);
    return static_cast<int>(x.size()) - 1;
  }
};


struct ChartMesh {
  core::Mesh mesh;
  std::vector<int> face_chart;                 // per face: chart / cube-face id
  std::vector<std::array<double, 2>> chart_uv; // per vertex chart coordinates (planar, band)
};

// meshes.py shifted_lattice: near-equilateral lattice on [s0,s1] x [t0,t1]; chart coords in chart_uv.
ChartMesh shifted_lattice(int n, int m, double s0, double s1, double t0, double t1, double jitter);
// meshes.py planar_mesh: lattice on [1,2] x [0.2,1.2] in the z = 0 plane.
ChartMesh planar_mesh(int n, double jitter = 0.1);
// meshes.py sphere_band_mesh: chart (lambda, phi) in [0, pi/2] x [-pi/4, pi/4] on the unit sphere.
ChartMesh sphere_band_mesh(int n, double jitter = 0.1);
// meshes.py cube_corner_mesh: faces x=1, y=1, z=1 of the unit cube (warped grids); face_chart = 0,1,2.
ChartMesh cube_corner_mesh(int n, double warp = 0.06);
// cube_chart / cube_chart_axes of meshes.py.
std::array<double, 2> cube_chart(int chart, const core::Vec3& p);
std::array<core::Vec3, 2> cube_chart_axes(int chart);
// meshes.py spherified_cube_mesh (blend 1): face_chart = cube face 0..5; chart axes below.
ChartMesh spherified_cube_mesh(int n);
std::array<core::Vec3, 2> spherified_cube_axes(int cube_face);
// Planar annulus r in [r0, r1], n_around x n_radial quads split in two (two boundary loops).
ChartMesh planar_annulus(int n_around, int n_radial, double r0 = 0.5, double r1 = 1.0);
// Circumcenter of every face (meshes' cc).
std::vector<core::Vec3> circumcenters(const core::Mesh& mesh);

}  // namespace rsp::test
