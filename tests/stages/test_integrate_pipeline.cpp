// frame_field -> rsp -> cut -> integrate on the spherified cube (RSP_MATH 6.4, 9.3; paper Fig. 24):
// zero flips, exact seams, non-orthogonality falling about linearly under refinement.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/mesh_io.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/frame_field/reference_frame.h"
#include "stages/integrate/integrate.h"
#include "stages/integrate/param_report.h"
#include "stages/rsp/rsp_solver.h"
#include "tests/support/rsp_test_meshes.h"

namespace rsp::stages {
namespace {

// features -> frame_field -> rsp -> cut with default options on an area-normalized copy of a mesh.
core::Mesh area_normalized(core::Mesh mesh) {
  core::normalize_area(mesh);
  return mesh;
}
struct DefaultChain {
  FeatureMesh fm;
  FrameField field;
  core::HalfedgeMesh topo;
  core::Geometry geom;
  RspSolution sol;
  CutGraph cut;
  explicit DefaultChain(const core::Mesh& mesh)
      : fm(detect_features(area_normalized(mesh))),
        field(compute_frame_field(fm)),
        topo(fm.mesh.triangles, fm.mesh.num_vertices()),
        geom(core::compute_geometry(fm.mesh, topo)),
        sol(solve_rsp(topo, geom, field, fm.edge_constrained, RspOptions{})),
        cut(build_cut_graph(topo, field)) {}
};

struct PipelineRow {
  double h = 0, proto_orth_mean = 0, seconds_rsp = 0, seconds_cut_integrate = 0;
  ParamReport report;
  Parameterization param;
};

// The prototype's orthogonality error (solver.param_quality): angle between J X1 and J X2 in uv.
double prototype_orth_mean(const core::HalfedgeMesh& topo, const core::Geometry& geom, const FrameField& field,
                           const Parameterization& p, const std::vector<double>& theta) {
  double s = 0, a = 0;
  for (int f = 0; f < topo.num_faces(); ++f) {
    const double l01 = geom.halfedge_length[3 * f], l20 = geom.halfedge_length[3 * f + 2], a0 = geom.corner_angle[3 * f];
    Eigen::Matrix2d e, uv;
    e << l01, l20 * std::cos(a0), 0.0, l20 * std::sin(a0);
    uv.col(0) = p.corner_uv[3 * f + 1] - p.corner_uv[3 * f];
    uv.col(1) = p.corner_uv[3 * f + 2] - p.corner_uv[3 * f];
    const Eigen::Matrix2d j = uv * e.inverse();
    const double psi = field.face_angle[f] + theta[f];
    const Eigen::Vector2d y1 = j * Eigen::Vector2d(std::cos(psi), std::sin(psi));
    const Eigen::Vector2d y2 = j * Eigen::Vector2d(-std::sin(psi), std::cos(psi));
    const double ang = std::acos(std::clamp(y1.dot(y2) / (y1.norm() * y2.norm()), -1.0, 1.0));
    s += geom.face_area[f] * std::abs(ang - M_PI / 2) * 180 / M_PI;  // area-weighted like solver.py
    a += geom.face_area[f];
  }
  return s / a;
}

PipelineRow run_spherified_cube(int n) {
  const test::ChartMesh cm = test::spherified_cube_mesh(n);
  core::HalfedgeMesh topo(cm.mesh.triangles, cm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(cm.mesh, topo);
  std::vector<double> xi(topo.num_faces());
  for (int f = 0; f < topo.num_faces(); ++f)
    xi[f] = geom.angle_in_face(f, test::spherified_cube_axes(cm.face_chart[f])[0]);
  const std::vector<char> constrained(topo.num_edges(), 0);
  const FrameField field = build_reference_frame(topo, geom, xi, constrained, 0);
  RspOptions opt;
  const auto t0 = std::chrono::steady_clock::now();
  const RspSolution sol = solve_rsp(topo, geom, field, constrained, opt);
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_TRUE(sol.converged);
  const CutGraph cut = build_cut_graph(topo, field);
  EXPECT_TRUE(check_cut_graph(topo, field, cut).ok());
  PipelineRow row;
  IntegrateOptions iopt;
  if (std::getenv("RSP_NOCLAMP")) iopt.min_edge_weight = -1e30;
  row.param = integrate_parameterization(topo, geom, field, constrained, cut, sol.u, sol.v, sol.theta, iopt);
  const auto t2 = std::chrono::steady_clock::now();
  row.report = compute_param_report(topo, geom, field, row.param, sol.u, sol.v, sol.theta);
  row.proto_orth_mean = prototype_orth_mean(topo, geom, field, row.param, sol.theta);
  double hs = 0;
  for (double l : geom.halfedge_length) hs += l;
  row.h = hs / geom.halfedge_length.size();
  row.seconds_rsp = std::chrono::duration<double>(t1 - t0).count();
  row.seconds_cut_integrate = std::chrono::duration<double>(t2 - t1).count();
  return row;
}

TEST(IntegratePipeline, SpherifiedCubeZeroFlipsAndLinearConvergence) {
  std::vector<PipelineRow> rows;
  for (int n : {6, 8, 12}) rows.push_back(run_spherified_cube(n));
  for (const PipelineRow& r : rows) {
    const ParamReport& q = r.report;
    std::printf("  sph cube h=%.4f flips %d degen %d | nonorth l2 %.3f mean %.3f max %.2f deg (prototype def %.3f) | "
                "int err %.3e angle dev %.3f deg scale dev %.2e stretch dev %.2e area dist %.3f | edge err %.2e "
                "seam %.1e | rsp %.2fs cut+integrate %.3fs\n",
                r.h, q.flipped_triangles, q.degenerate_triangles, q.nonorthogonality_l2_deg,
                q.nonorthogonality_mean_deg, q.nonorthogonality_max_deg, r.proto_orth_mean, q.integration_error_l2,
                q.angle_deviation_l2_deg, q.scale_deviation_l2, q.stretch_deviation_l2, q.area_distortion_l2,
                q.edge_vector_error, q.seam_residual, r.seconds_rsp, r.seconds_cut_integrate);
    EXPECT_EQ(q.flipped_triangles, 0);
    EXPECT_EQ(q.degenerate_triangles, 0);
    EXPECT_LE(q.seam_residual, 1e-12);
    // Times are printed only: "cut + integrate cheaper than rsp" (issue 4) is measured by
    // benchmarks/bench_cut_integrate.cpp, not asserted here (it failed under load).
  }
  // Fitted log-log slope of each error against h (paper Fig. 24: linear).
  auto slope = [&](auto metric) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = static_cast<double>(rows.size());
    for (const PipelineRow& r : rows) {
      const double x = std::log(r.h), y = std::log(metric(r));
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (m * sxy - sx * sy) / (m * sxx - sx * sx);
  };
  const double s_orth = slope([](const PipelineRow& r) { return r.report.nonorthogonality_mean_deg; });
  const double s_orth_l2 = slope([](const PipelineRow& r) { return r.report.nonorthogonality_l2_deg; });
  const double s_int = slope([](const PipelineRow& r) { return r.report.integration_error_l2; });
  const double s_ang = slope([](const PipelineRow& r) { return r.report.angle_deviation_l2_deg; });
  std::printf("  fitted slopes: non-orthogonality mean %.2f l2 %.2f, integration error %.2f, angle deviation %.2f\n",
              s_orth, s_orth_l2, s_int, s_ang);
  EXPECT_GE(s_orth, 0.8);
  EXPECT_GE(s_orth_l2, 0.6);  // l2 is dominated by the cone rings (max ~12 deg does not shrink)
  EXPECT_GE(s_int, 0.7);
  EXPECT_GE(s_ang, 0.7);
  // Same mesh, field and solver as prototype test_sphere.py: its recorded N = 8 value (out_sphere.txt).
  EXPECT_NEAR(rows[1].proto_orth_mean, 1.867, 0.01);
  for (size_t k = 1; k < rows.size(); ++k)
    EXPECT_LT(rows[k].report.nonorthogonality_l2_deg, rows[k - 1].report.nonorthogonality_l2_deg);
}

// Full chain with default options on the shared spot mesh (issue 4 flip census; benchmarks/
// param_census.cpp has the other meshes): no flipped or degenerate triangle, exact seams, and the
// stored arc transitions reproduce the seams.
TEST(IntegratePipeline, SpotFullChainHasNoFlips) {
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/spot.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "shared mesh missing: " << path;
  const DefaultChain chain(core::read_mesh(path));
  const FeatureMesh& fm = chain.fm;
  const FrameField& field = chain.field;
  const core::HalfedgeMesh& topo = chain.topo;
  const core::Geometry& geom = chain.geom;
  const RspSolution& sol = chain.sol;
  const CutGraph& cut = chain.cut;
  ASSERT_TRUE(sol.converged);
  ASSERT_TRUE(check_cut_graph(topo, field, cut).ok());
  const Parameterization p = integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v,
                                                        sol.theta);
  const ParamReport r = compute_param_report(topo, geom, field, p, sol.u, sol.v, sol.theta);
  std::printf("  spot: %zu cones, %zu arcs, flips %d, degenerate %d, non-orth l2 %.2f max %.2f deg, seam %.1e, "
              "translation %.1e, deferred rows %d\n",
              field.cones.size(), cut.arcs.size(), r.flipped_triangles, r.degenerate_triangles,
              r.nonorthogonality_l2_deg, r.nonorthogonality_max_deg, p.seam_residual, p.translation_residual,
              p.num_deferred_rows);
  EXPECT_GT(field.cones.size(), 10u);
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_EQ(r.degenerate_triangles, 0);
  EXPECT_LE(p.seam_residual, 1e-12);
  EXPECT_LE(p.translation_residual, 1e-12);
  EXPECT_LT(r.nonorthogonality_l2_deg, 5.0);  // census: 3.32 deg
  ASSERT_EQ(p.arc_translation.size(), cut.arcs.size());
  for (size_t a = 0; a < cut.arcs.size(); ++a) {
    const CutArc& arc = cut.arcs[a];
    const int hl = arc.halfedges.front();
    // First arc vertex: corner hl (left side) and corner next(twin hl) (right side).
    Eigen::Vector2d l = p.corner_uv[hl], r2 = p.corner_uv[core::HalfedgeMesh::next(topo.twin(hl))];
    for (int q = 0; q < p.arc_rotation[a]; ++q) l = Eigen::Vector2d(-l.y(), l.x());
    EXPECT_LE((r2 - l - p.arc_translation[a]).cwiseAbs().maxCoeff(), 1e-12 * p.uv_extent) << "arc " << a;
  }
}

// Flip census on fandisk (issue 4). Until 2026-12-14 there were 16-19 flips, a cluster in a 19 deg
// wedge between two feature curves (vertex 319) that the smoothest cross field matched with zero
// quarter turns (both curves on v: the sector collapsed in uv). frame_field now turns narrow sectors
// a quarter (wedge_turns.h): the wedge is a quad corner and no sector is reported. One flip is left
// (recorded bound, the goal is 0): a triangle at a -1/4 cone in a flat region (index -1/4, uv angle
// sum 450 deg, one corner would need 256 deg), present before the wedge change too; the quantize
// untangler removes it.
TEST(IntegratePipeline, FandiskHasNoCollapsedSectorAndNoFlip) {
  const std::string path = std::string(RSP_SHARED_DATA_DIR) + "/fandisk.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "shared mesh missing: " << path;
  const DefaultChain chain(core::read_mesh(path));
  const FeatureMesh& fm = chain.fm;
  const FrameField& field = chain.field;
  const core::HalfedgeMesh& topo = chain.topo;
  const core::Geometry& geom = chain.geom;
  const RspSolution& sol = chain.sol;
  const CutGraph& cut = chain.cut;
  ASSERT_TRUE(sol.converged);
  ASSERT_TRUE(check_cut_graph(topo, field, cut).ok());
  const Parameterization p = integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v,
                                                        sol.theta);
  const ParamReport r = compute_param_report(topo, geom, field, p, sol.u, sol.v, sol.theta);
  std::printf("  fandisk: flips %d (plain least squares %d, %d reweighting rounds), degenerate %d, reported "
              "sectors %zu, non-orth l2 %.2f deg, seam %.1e, align %.1e\n",
              r.flipped_triangles, p.flips_before_reweighting, p.flip_reweight_rounds, r.degenerate_triangles,
              p.collapsed_sector_vertices.size(), r.nonorthogonality_l2_deg, p.seam_residual, p.alignment_residual);
  EXPECT_TRUE(p.collapsed_sector_vertices.empty());
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_EQ(r.degenerate_triangles, 0);
  EXPECT_LE(p.seam_residual, 1e-12);
  EXPECT_LE(p.alignment_residual, 1e-12);
  EXPECT_LT(r.nonorthogonality_l2_deg, 5.0);  // measured 4.10 deg (4.45 before the wedge turn)

  // Without reweighting the plain least-squares map folds only at cones (measured: 1 triangle at the
  // -1/4 cone 5096, whose ring carries the cone's extra 90 deg on one corner), and the report counts it.
  IntegrateOptions plain;
  plain.flip_reweight_rounds = 0;
  const Parameterization q = integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v,
                                                        sol.theta, plain);
  const std::vector<int> orient = uv_orientations(q, topo.num_faces());
  int plain_flips = 0;
  for (int f = 0; f < topo.num_faces(); ++f) {
    if (orient[f] >= 0) continue;
    ++plain_flips;
    bool at_cone = false;
    for (int k = 0; k < 3; ++k) at_cone |= field.vertex_index[topo.from(3 * f + k)] != 0.0;
    EXPECT_TRUE(at_cone) << "flipped face " << f << " does not touch a cone";
  }
  EXPECT_EQ(q.flip_reweight_rounds, 0);
  EXPECT_EQ(q.flips_before_reweighting, plain_flips);
  EXPECT_EQ(p.flips_before_reweighting, plain_flips);  // same first solve
  EXPECT_LE(plain_flips, 1);  // recorded bound of the plain solve (measured 1)
}

}  // namespace
}  // namespace rsp::stages
