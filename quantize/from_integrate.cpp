#include "quantize/from_integrate.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/halfedge.h"
#include "quantize/grid_math.h"

namespace rsp::quantize {

SeamlessMap seamless_map_from_integrate(const core::Mesh& mesh, const stages::Parameterization& param,
                                        const std::vector<char>& edge_constrained,
                                        const stages::FrameField& field) {
  const core::HalfedgeMesh topo(mesh.triangles, mesh.num_vertices());
  const int nh = topo.num_halfedges(), ne = topo.num_edges(), nv = topo.num_vertices();
  if (static_cast<int>(param.corner_uv.size()) != nh || static_cast<int>(param.halfedge_rotation.size()) != nh)
    throw core::Error(core::ErrorCode::bad_input_data, "integrate artifact: corner_uv / halfedge_rotation need #H entries");
  if (!edge_constrained.empty() && static_cast<int>(edge_constrained.size()) != ne)
    throw core::Error(core::ErrorCode::bad_input_data, "edge_constrained needs #E entries");
  if (static_cast<int>(field.vertex_index.size()) != nv)
    throw core::Error(core::ErrorCode::bad_input_data, "FrameField::vertex_index needs #V entries");
  SeamlessMap m;
  m.mesh = mesh;
  m.corner_uv = param.corner_uv;
  m.edge_rotation.assign(ne, 0);
  for (int e = 0; e < ne; ++e)
    if (!topo.is_boundary_edge(e)) m.edge_rotation[e] = mod4(param.halfedge_rotation[topo.edge_h0(e)]);
  m.edge_feature = edge_constrained.empty() ? std::vector<char>(ne, 0) : edge_constrained;
  m.vertex_index_quarters.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    const double q = 4.0 * field.vertex_index[v];
    const long r = std::lround(q);
    if (std::abs(q - static_cast<double>(r)) > 1e-6)
      throw core::Error(core::ErrorCode::bad_input_data,
                        "vertex " + std::to_string(v) + ": cone index " + std::to_string(field.vertex_index[v]) +
                            " is not a multiple of 1/4");
    m.vertex_index_quarters[v] = static_cast<int>(r);
  }
  return m;
}

}  // namespace rsp::quantize
