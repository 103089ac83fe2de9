// Test helper shared by the quantize tests on real meshes: the default chain load -> features ->
// frame_field -> rsp -> cut -> integrate, handed to quantize as a seamless map.
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "quantize/from_integrate.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/integrate/integrate.h"
#include "stages/rsp/rsp_solver.h"

namespace rsp::testing {

// path: relative to the source tree (RSP_SOURCE_DIR). Flags a test failure if rsp does not converge.
inline quantize::SeamlessMap seamless_map_of_mesh(const std::string& path) {
  core::Mesh mesh = core::read_mesh(std::string(RSP_SOURCE_DIR) + "/" + path);
  core::normalize_area(mesh);
  const stages::FeatureMesh fm = stages::detect_features(mesh);
  const stages::FrameField field = stages::compute_frame_field(fm);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  const stages::RspSolution sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, stages::RspOptions{});
  EXPECT_TRUE(sol.converged);
  const stages::CutGraph cut = stages::build_cut_graph(topo, field);
  const stages::Parameterization p =
      stages::integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v, sol.theta, {});
  return quantize::seamless_map_from_integrate(fm.mesh, p, fm.edge_constrained, field);
}

}  // namespace rsp::testing
