#include "core/subdivision.h"

#include <cmath>

#include "core/error.h"
#include "core/halfedge.h"

namespace rsp::core {

Mesh subdivide(const Mesh& mesh, SubdivisionScheme scheme) {
  const HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const int nv = mesh.num_vertices(), ne = topo.num_edges(), nf = mesh.num_faces();
  Mesh out;
  out.vertices.resize(nv + ne, 3);
  out.triangles.resize(4 * nf, 3);
  auto pos = [&](int v) { return Vec3(mesh.vertices.row(v).transpose()); };
  const bool loop = scheme == SubdivisionScheme::loop;
  // Edge (odd) points.
  for (int e = 0; e < ne; ++e) {
    const int h0 = topo.edge_h0(e), h1 = topo.edge_h1(e);
    const Vec3 a = pos(topo.from(h0)), b = pos(topo.to(h0));
    Vec3 p = 0.5 * (a + b);
    if (loop && h1 >= 0) p = 0.375 * (a + b) + 0.125 * (pos(topo.opposite_vertex(h0)) + pos(topo.opposite_vertex(h1)));
    out.vertices.row(nv + e) = p.transpose();
  }
  // Vertex (even) points.
  for (int v = 0; v < nv; ++v) {
    Vec3 p = pos(v);
    if (loop && !topo.is_isolated_vertex(v)) {
      const int* begin = topo.vertex_corners_begin(v);
      const int* end = topo.vertex_corners_end(v);
      if (topo.is_boundary_vertex(v)) {
        // Ring starts at the most-cw corner: its outgoing halfedge and the last corner's incoming
        // halfedge are the two boundary edges.
        const int right = topo.to(*begin), left = topo.opposite_vertex(*(end - 1));
        p = 0.75 * p + 0.125 * (pos(left) + pos(right));
      } else {
        const int n = static_cast<int>(end - begin);
        const double c = 0.375 + 0.25 * std::cos(2.0 * M_PI / n);
        const double beta = (0.625 - c * c) / n;
        Vec3 sum = Vec3::Zero();
        for (const int* k = begin; k != end; ++k) sum += pos(topo.to(*k));
        p = (1.0 - n * beta) * p + beta * sum;
      }
    }
    out.vertices.row(v) = p.transpose();
  }
  for (int f = 0; f < nf; ++f) {
    const int v0 = mesh.triangles(f, 0), v1 = mesh.triangles(f, 1), v2 = mesh.triangles(f, 2);
    const int m01 = nv + topo.edge(3 * f), m12 = nv + topo.edge(3 * f + 1), m20 = nv + topo.edge(3 * f + 2);
    out.triangles.row(4 * f) << v0, m01, m20;
    out.triangles.row(4 * f + 1) << m01, v1, m12;
    out.triangles.row(4 * f + 2) << m20, m12, v2;
    out.triangles.row(4 * f + 3) << m01, m12, m20;
  }
  return out;
}

Mesh subdivide(const Mesh& mesh, int levels, SubdivisionScheme scheme) {
  if (levels < 0) throw Error(ErrorCode::bad_config, "subdivide: negative level count " + std::to_string(levels));
  Mesh m = mesh;
  for (int k = 0; k < levels; ++k) m = subdivide(m, scheme);
  return m;
}

}  // namespace rsp::core
