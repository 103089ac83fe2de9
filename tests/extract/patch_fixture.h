// Real-mesh fixtures of extract's repairs (tests/extract/data/<name>_quads.obj + <name>_surface.obj):
// a patch of an extracted quad mesh (v, f, l = quad feature edges, c = quad vertex on a cone with
// its surface vertex) and the integer-grid map's triangles around it (v, f, l = sharp edges).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/halfedge.h"
#include "core/mesh.h"
#include "extract/fold_repair.h"
#include "extract/quad_mesh.h"
#include "extract/quad_metrics.h"

namespace rsp::testing {

struct QuadPatch {
  core::Mesh surface;
  std::vector<char> feature;               // per HalfedgeMesh edge of surface
  std::vector<std::pair<int, int>> sharp;  // surface vertex pairs
  extract::QuadMesh quads;                 // vertex_source set on the cone vertices
  std::vector<int> cones;                  // surface vertices
  std::vector<int> cones_on_sharp_edges;   // those with an incident sharp edge
};

// One OBJ file of tests/extract/data: v, f, l (edge) and c (vertex pair) records, 0-based ids.
struct PatchObj {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::vector<int>> f;
  std::vector<std::array<int, 2>> l, c;
};

inline PatchObj read_patch_obj(const std::string& file) {
  const std::string path = std::string(RSP_SOURCE_DIR) + "/tests/extract/data/" + file;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  PatchObj d;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    std::string tag;
    is >> tag;
    if (tag == "v") {
      Eigen::Vector3d x;
      is >> x.x() >> x.y() >> x.z();
      d.v.push_back(x);
    } else if (tag == "f" || tag == "l" || tag == "c") {
      std::vector<int> ids;
      for (int k; is >> k;) ids.push_back(k - 1);
      if (tag == "f") d.f.push_back(ids);
      else if (tag == "l") d.l.push_back({ids[0], ids[1]});
      else d.c.push_back({ids[0], ids[1]});
    }
  }
  return d;
}

inline QuadPatch read_quad_patch(const std::string& name) {
  QuadPatch p;
  const PatchObj so = read_patch_obj(name + "_surface.obj"), qo = read_patch_obj(name + "_quads.obj");
  const auto &sv = so.v, &qv = qo.v;
  const auto &sf = so.f, &qf = qo.f;
  const auto &sl = so.l, &ql = qo.l, &qc = qo.c;
  p.surface.vertices.resize(static_cast<int>(sv.size()), 3);
  for (size_t i = 0; i < sv.size(); ++i) p.surface.vertices.row(static_cast<int>(i)) = sv[i].transpose();
  p.surface.triangles.resize(static_cast<int>(sf.size()), 3);
  for (size_t i = 0; i < sf.size(); ++i)
    for (int c = 0; c < 3; ++c) p.surface.triangles(static_cast<int>(i), c) = sf[i][c];
  const core::HalfedgeMesh topo(p.surface.triangles, p.surface.num_vertices());
  std::set<std::pair<int, int>> sharp;
  for (const auto& e : sl) sharp.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  p.sharp.assign(sharp.begin(), sharp.end());
  p.feature.assign(topo.num_edges(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.from(topo.edge_h0(e)), b = topo.to(topo.edge_h0(e));
    p.feature[e] = sharp.count({std::min(a, b), std::max(a, b)}) ? 1 : 0;
  }
  p.quads.vertices.resize(static_cast<int>(qv.size()), 3);
  for (size_t i = 0; i < qv.size(); ++i) p.quads.vertices.row(static_cast<int>(i)) = qv[i].transpose();
  for (const auto& f : qf) p.quads.quads.push_back({f[0], f[1], f[2], f[3]});
  p.quads.feature_edges = ql;
  p.quads.vertex_source.assign(p.quads.num_vertices(), -1);
  for (const auto& [q, s] : qc) {
    p.quads.vertex_source[q] = s;
    p.cones.push_back(s);
    bool on_sharp = false;
    for (const auto& [a, b] : p.sharp) on_sharp = on_sharp || a == s || b == s;
    if (on_sharp) p.cones_on_sharp_edges.push_back(s);
  }
  return p;
}

inline double patch_surface_distance(const QuadPatch& p, const Eigen::Vector3d& x) {
  const core::Mesh& s = p.surface;
  double d = 1e300;
  for (int f = 0; f < s.num_faces(); ++f)
    d = std::min(d, (extract::closest_point_on_triangle(x, s.vertices.row(s.triangles(f, 0)).transpose(),
                                                         s.vertices.row(s.triangles(f, 1)).transpose(),
                                                         s.vertices.row(s.triangles(f, 2)).transpose()) -
                     x)
                        .norm());
  return d;
}

inline double patch_sharp_distance(const QuadPatch& p, const Eigen::Vector3d& x) {
  double d = 1e300;
  for (const auto& [a, b] : p.sharp) {
    const Eigen::Vector3d s = p.surface.vertices.row(a).transpose(), t = p.surface.vertices.row(b).transpose();
    const double u = std::clamp((x - s).dot(t - s) / (t - s).squaredNorm(), 0.0, 1.0);
    d = std::min(d, (s + u * (t - s) - x).norm());
  }
  return d;
}

struct PatchQuality {
  double min_sj = 1.0, max_angle = 0.0, deviation_sum = 0.0;  // corner angles in degrees
  int inverted = 0;
};
inline PatchQuality patch_quality(const extract::QuadMesh& qm) {
  PatchQuality q;
  for (const auto& f : qm.quads) {
    Eigen::Vector3d P[4];
    for (int i = 0; i < 4; ++i) P[i] = qm.vertices.row(f[i]).transpose();
    const double sj = extract::quad_scaled_jacobian(P[0], P[1], P[2], P[3]);
    q.min_sj = std::min(q.min_sj, sj);
    q.inverted += sj < 0;
    double dev = 0.0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d a = P[(i + 1) % 4] - P[i], b = P[(i + 3) % 4] - P[i];
      const double ang = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
      q.max_angle = std::max(q.max_angle, ang);
      dev = std::max(dev, std::abs(ang - 90.0));
    }
    q.deviation_sum += dev;
  }
  return q;
}

}  // namespace rsp::testing
