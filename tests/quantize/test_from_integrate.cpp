// Adapter from the `integrate` artifact to the quantize input.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/halfedge.h"
#include "quantize/from_integrate.h"
#include "quantize/quantize.h"
#include "tests/support/seamless_map_generators.h"

namespace rsp::quantize {
namespace {

TEST(FromIntegrate, BoxParameterizationRoundTripsAndQuantizes) {
  const SeamlessMap ref = testing::make_box_seamless_map(3, Eigen::Vector3d(1, 1, 1), 1.37, true);
  const core::HalfedgeMesh topo(ref.mesh.triangles, ref.mesh.num_vertices());
  stages::Parameterization par;
  par.corner_uv = ref.corner_uv;
  par.halfedge_rotation.assign(topo.num_halfedges(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.is_boundary_edge(e)) continue;
    par.halfedge_rotation[topo.edge_h0(e)] = ref.edge_rotation[e];
    par.halfedge_rotation[topo.edge_h1(e)] = (4 - ref.edge_rotation[e]) % 4;
  }
  stages::FrameField field;
  field.vertex_index.resize(ref.mesh.num_vertices());
  for (int v = 0; v < ref.mesh.num_vertices(); ++v) field.vertex_index[v] = 0.25 * ref.vertex_index_quarters[v];
  const SeamlessMap m = seamless_map_from_integrate(ref.mesh, par, ref.edge_feature, field);
  EXPECT_EQ(m.edge_rotation, ref.edge_rotation);
  EXPECT_EQ(m.vertex_index_quarters, ref.vertex_index_quarters);
  EXPECT_EQ(m.edge_feature, ref.edge_feature);
  QuantizeOptions o;
  o.uv_scale = 1.0;
  const QuantizeResult r = quantize_seamless_map(m, o);
  EXPECT_TRUE(r.validity.valid) << r.validity.summary();
  EXPECT_EQ(r.report.num_cones, 8);

  field.vertex_index[0] = 0.3;
  EXPECT_THROW(seamless_map_from_integrate(ref.mesh, par, ref.edge_feature, field), core::Error);
}

}  // namespace
}  // namespace rsp::quantize
