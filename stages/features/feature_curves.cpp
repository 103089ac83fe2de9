// Feature curves and corners from the constrained-edge flags (FeaturesOptions, issue 10).
#include <algorithm>
#include <cmath>

#include "core/halfedge.h"
#include "stages/features/features.h"

namespace rsp::stages {

void compute_feature_curves(FeatureMesh& fm, double corner_turn_angle_deg) {
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const int ne = topo.num_edges(), nv = topo.num_vertices();
  std::vector<std::vector<int>> vertex_edges(nv);  // constrained edges per vertex, ascending ids
  for (int e = 0; e < ne; ++e) {
    if (!fm.edge_constrained[e]) continue;
    const int h = topo.edge_h0(e);
    vertex_edges[topo.from(h)].push_back(e);
    vertex_edges[topo.to(h)].push_back(e);
  }
  auto other_end = [&](int e, int v) {
    const int h = topo.edge_h0(e);
    return topo.from(h) == v ? topo.to(h) : topo.from(h);
  };
  auto position = [&](int v) { return core::Vec3(fm.mesh.vertices.row(v).transpose()); };

  std::vector<char> corner(nv, 0);
  const double turn_limit = corner_turn_angle_deg * M_PI / 180.0;
  fm.feature_corners.clear();
  for (int v = 0; v < nv; ++v) {
    const int valence = static_cast<int>(vertex_edges[v].size());
    if (valence == 0) continue;
    if (valence != 2) {
      corner[v] = 1;
    } else {
      const core::Vec3 a = position(other_end(vertex_edges[v][0], v)) - position(v);
      const core::Vec3 b = position(other_end(vertex_edges[v][1], v)) - position(v);
      const double angle = std::atan2(a.cross(b).norm(), a.dot(b));  // pi for a straight curve
      corner[v] = (M_PI - angle) > turn_limit;
    }
    if (corner[v]) fm.feature_corners.push_back(v);
  }

  fm.edge_curve.assign(ne, -1);
  int curves = 0;
  // Walks from vertex v along edge e until a corner (or back to the start of a closed loop).
  auto walk = [&](int v, int e, int id) {
    while (fm.edge_curve[e] < 0) {
      fm.edge_curve[e] = id;
      v = other_end(e, v);
      if (corner[v]) break;
      const std::vector<int>& ve = vertex_edges[v];  // valence 2 here
      e = ve[0] == e ? ve[1] : ve[0];
    }
  };
  for (int v : fm.feature_corners)
    for (int e : vertex_edges[v])
      if (fm.edge_curve[e] < 0) walk(v, e, curves++);
  for (int e = 0; e < ne; ++e)  // closed loops without corners
    if (fm.edge_constrained[e] && fm.edge_curve[e] < 0) walk(topo.from(topo.edge_h0(e)), e, curves++);
  fm.num_curves = curves;
}

}  // namespace rsp::stages
