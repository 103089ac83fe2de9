// The whole product pipeline load -> features -> frame_field -> rsp -> cut -> integrate -> quantize ->
// extract: codecs of the later artifacts (bit-exact round trips, strict reading), option tables,
// cache invalidation stage by stage, the target in user units, the quad mesh output with its
// metrics.json, determinism and stage failures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/log.h"
#include "core/mesh_generators.h"
#include "core/mesh_io.h"
#include "pipeline/config.h"
#include "pipeline/cut_artifact.h"
#include "pipeline/extract_adapter.h"
#include "pipeline/features_adapter.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/integrate_adapter.h"
#include "pipeline/integrate_artifact.h"
#include "pipeline/product.h"
#include "pipeline/quantize_adapter.h"
#include "pipeline/quantize_artifact.h"
#include "pipeline/rsp_adapter.h"
#include "pipeline/rsp_artifact.h"
#include "pipeline/runner.h"
#include "pipeline_test_util.h"
#include "quantize/from_integrate.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/rsp/rsp_solver.h"

namespace {
namespace core = rsp::core;
namespace pipeline = rsp::pipeline;
namespace stages = rsp::stages;
namespace tu = rsp::testing;
using pipeline::Config;
using pipeline::Json;
using pipeline::RunOptions;
using pipeline::RunResult;
namespace fs = std::filesystem;

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_points(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a[i].data(), b[i].data(), 16) != 0) return false;
  }
  return true;
}

void expect_io_error(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing: " << fragment;
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::io) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// Every truncation of a file is detected, and so are a trailing byte, a bad magic and a bad version.
void expect_strict_file(const tu::ScratchDir& dir, const std::string& path,
                        const std::function<void(const std::string&)>& read) {
  const std::string bytes = tu::slurp(path);
  ASSERT_GT(bytes.size(), 64u);
  for (std::size_t len : {std::size_t(0), std::size_t(7), std::size_t(15), std::size_t(20), bytes.size() / 3,
                          bytes.size() / 2, bytes.size() - 9, bytes.size() - 1}) {
    tu::spit(dir / "t.bin", bytes.substr(0, len));
    EXPECT_THROW(read(dir / "t.bin"), core::Error) << len;
  }
  tu::spit(dir / "t.bin", bytes + "x");
  expect_io_error([&] { read(dir / "t.bin"); }, "1 trailing bytes");
  std::string magic = bytes;
  magic[4] = '#';
  tu::spit(dir / "t.bin", magic);
  expect_io_error([&] { read(dir / "t.bin"); }, "bad header");
  std::string version = bytes;
  version[8] = 9;
  tu::spit(dir / "t.bin", version);
  expect_io_error([&] { read(dir / "t.bin"); }, "unknown format version 9");
}

// A cube of side 5 in "user units" (not area 1, not centred): make_cube spans [-1, 1]^3.
core::Mesh user_cube(int n) {
  core::Mesh m = core::make_cube(n);
  for (int v = 0; v < m.num_vertices(); ++v) {
    m.vertices.row(v) = (2.5 * m.vertices.row(v).transpose() + core::Vec3(1.0, -2.0, 3.0)).transpose();
  }
  return m;
}

// Every artifact of the cube, computed by calling the algorithms directly (not through the pipeline).
struct CubeArtifacts {
  core::Mesh mesh;  // normalized
  core::NormalizeTransform transform;
  stages::FeatureMesh fm;
  stages::FrameField field;
  stages::RspSolution sol;
  stages::CutGraph cut;
  stages::Parameterization param;
  rsp::quantize::QuantizeResult quantized;
  rsp::extract::ExtractResult extracted;
};

const CubeArtifacts& cube_artifacts() {
  static const CubeArtifacts a = [] {
    CubeArtifacts c;
    c.mesh = user_cube(3);
    c.transform = core::normalize_area(c.mesh);
    c.fm = stages::detect_features(c.mesh);
    c.field = stages::compute_frame_field(c.fm);
    const core::HalfedgeMesh topo(c.fm.mesh.triangles, c.fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(c.fm.mesh, topo);
    c.sol = stages::solve_rsp(topo, geom, c.field, c.fm.edge_constrained, stages::RspOptions{});
    c.cut = stages::build_cut_graph(topo, c.field);
    c.param = stages::integrate_parameterization(topo, geom, c.field, c.fm.edge_constrained, c.cut, c.sol.u, c.sol.v,
                                                 c.sol.theta);
    rsp::quantize::QuantizeOptions qo;
    qo.target_faces = 150;
    c.quantized = rsp::quantize::quantize_seamless_map(
        rsp::quantize::seamless_map_from_integrate(c.fm.mesh, c.param, c.fm.edge_constrained, c.field), qo);
    c.extracted = rsp::extract::extract_quad_mesh(c.quantized.igm);
    return c;
  }();
  return a;
}

// An RSP solve that takes Newton iterations (the cube is solved by u = v = theta = 0).
stages::RspSolution icosphere_solution() {
  core::Mesh m = core::make_icosphere(2);
  core::normalize_area(m);
  const stages::FeatureMesh fm = stages::detect_features(m);
  const stages::FrameField field = stages::compute_frame_field(fm);
  const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
  const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
  return stages::solve_rsp(topo, geom, field, fm.edge_constrained, stages::RspOptions{});
}

// ---------------------------------------------------------------------------------------------
// Codecs

TEST(FullPipelineCodecs, RspSolutionRoundTripsBitExactlyAndIsStrict) {
  tu::ScratchDir dir;
  const stages::RspSolution s = icosphere_solution();
  ASSERT_TRUE(s.converged);
  ASSERT_GE(s.log.size(), 2u);
  pipeline::write_rsp_artifact_file(dir / "r.bin", s);
  const stages::RspSolution r = pipeline::read_rsp_artifact_file(dir / "r.bin");
  EXPECT_TRUE(same_bits(r.u, s.u));
  EXPECT_TRUE(same_bits(r.v, s.v));
  EXPECT_TRUE(same_bits(r.theta, s.theta));
  ASSERT_EQ(r.log.size(), s.log.size());
  for (std::size_t i = 0; i < s.log.size(); ++i) {
    EXPECT_EQ(r.log[i].iteration, s.log[i].iteration);
    EXPECT_EQ(r.log[i].max_residual, s.log[i].max_residual);
    EXPECT_EQ(r.log[i].grad_lagrangian, s.log[i].grad_lagrangian);
    EXPECT_EQ(r.log[i].step, s.log[i].step);
    EXPECT_EQ(r.log[i].seconds, s.log[i].seconds);
    EXPECT_EQ(r.log[i].merit, s.log[i].merit);
  }
  EXPECT_EQ(r.converged, s.converged);
  EXPECT_EQ(r.iterations, s.iterations);
  EXPECT_EQ(r.max_residual, s.max_residual);
  EXPECT_EQ(r.num_unknowns, s.num_unknowns);
  EXPECT_EQ(r.num_residual_rows, s.num_residual_rows);
  EXPECT_EQ(r.linear_solver, s.linear_solver);
  EXPECT_FALSE(r.linear_solver.empty());
  EXPECT_EQ(r.merit_steps, s.merit_steps);
  EXPECT_EQ(r.num_pinned_odd_cones, s.num_pinned_odd_cones);
  pipeline::write_rsp_artifact_file(dir / "again.bin", r);
  EXPECT_EQ(tu::slurp(dir / "again.bin"), tu::slurp(dir / "r.bin"));
  expect_strict_file(dir, dir / "r.bin", [](const std::string& p) { pipeline::read_rsp_artifact_file(p); });

  auto rejects = [&](stages::RspSolution bad, const std::string& fragment) {
    pipeline::write_rsp_artifact_file(dir / "bad.bin", bad);
    expect_io_error([&] { pipeline::read_rsp_artifact_file(dir / "bad.bin"); }, fragment);
  };
  stages::RspSolution b = s;
  b.u[3] = std::nan("");
  rejects(b, "u holds a non-finite value");
  b = s;
  b.v.pop_back();
  rejects(b, "v has the wrong length");
  b = s;
  b.log[1].iteration = 7;
  rejects(b, "log iterations not numbered");
  b = s;
  b.iterations += 1;
  rejects(b, "iterations does not match the log");
}

TEST(FullPipelineCodecs, CutGraphAndParameterizationRoundTripBitExactly) {
  tu::ScratchDir dir;
  const CubeArtifacts& a = cube_artifacts();
  ASSERT_GT(a.cut.num_cut_edges, 0);
  ASSERT_FALSE(a.cut.arcs.empty());
  pipeline::write_cut_artifact_file(dir / "c.bin", a.cut);
  const stages::CutGraph c = pipeline::read_cut_artifact_file(dir / "c.bin");
  EXPECT_EQ(c.edge_cut, a.cut.edge_cut);
  EXPECT_EQ(c.vertex_cut_degree, a.cut.vertex_cut_degree);
  EXPECT_EQ(c.vertex_is_node, a.cut.vertex_is_node);
  EXPECT_EQ(c.corner_copy, a.cut.corner_copy);
  EXPECT_EQ(c.copy_vertex, a.cut.copy_vertex);
  EXPECT_EQ(c.halfedge_jump, a.cut.halfedge_jump);
  EXPECT_EQ(c.edge_arc, a.cut.edge_arc);
  ASSERT_EQ(c.arcs.size(), a.cut.arcs.size());
  for (std::size_t i = 0; i < c.arcs.size(); ++i) {
    EXPECT_EQ(c.arcs[i].vertices, a.cut.arcs[i].vertices);
    EXPECT_EQ(c.arcs[i].halfedges, a.cut.arcs[i].halfedges);
    EXPECT_EQ(c.arcs[i].jump, a.cut.arcs[i].jump);
  }
  EXPECT_EQ(c.num_cut_edges, a.cut.num_cut_edges);
  EXPECT_EQ(c.num_pruned_edges, a.cut.num_pruned_edges);
  // The cut read back still passes the disk checks.
  const core::HalfedgeMesh topo(a.fm.mesh.triangles, a.fm.mesh.num_vertices());
  EXPECT_TRUE(stages::check_cut_graph(topo, a.field, c).ok());
  expect_strict_file(dir, dir / "c.bin", [](const std::string& p) { pipeline::read_cut_artifact_file(p); });
  stages::CutGraph bad = a.cut;
  bad.halfedge_jump[0] = 4;
  pipeline::write_cut_artifact_file(dir / "bad.bin", bad);
  expect_io_error([&] { pipeline::read_cut_artifact_file(dir / "bad.bin"); }, "halfedge_jump value out of range");
  bad = a.cut;
  bad.corner_copy[5] = a.cut.num_copies();
  pipeline::write_cut_artifact_file(dir / "bad.bin", bad);
  expect_io_error([&] { pipeline::read_cut_artifact_file(dir / "bad.bin"); }, "corner_copy value out of range");
  bad = a.cut;
  bad.num_cut_edges += 1;
  pipeline::write_cut_artifact_file(dir / "bad.bin", bad);
  expect_io_error([&] { pipeline::read_cut_artifact_file(dir / "bad.bin"); }, "num_cut_edges does not match");

  const stages::Parameterization& p = a.param;
  ASSERT_EQ(p.corner_uv.size(), 3u * a.fm.mesh.num_faces());
  pipeline::write_parameterization_artifact_file(dir / "p.bin", p);
  const stages::Parameterization q = pipeline::read_parameterization_artifact_file(dir / "p.bin");
  EXPECT_TRUE(same_points(q.corner_uv, p.corner_uv));
  EXPECT_TRUE(same_points(q.copy_uv, p.copy_uv));
  EXPECT_TRUE(same_points(q.arc_translation, p.arc_translation));
  EXPECT_TRUE(same_points(q.halfedge_translation, p.halfedge_translation));
  EXPECT_TRUE(same_points(q.target_edge_vector, p.target_edge_vector));
  EXPECT_EQ(q.corner_copy, p.corner_copy);
  EXPECT_EQ(q.halfedge_rotation, p.halfedge_rotation);
  EXPECT_EQ(q.arc_rotation, p.arc_rotation);
  EXPECT_EQ(q.halfedge_axis, p.halfedge_axis);
  EXPECT_EQ(q.seam_residual, p.seam_residual);
  EXPECT_EQ(q.num_alignment_rows, p.num_alignment_rows);
  EXPECT_EQ(q.reduced_nonzeros, p.reduced_nonzeros);
  pipeline::write_parameterization_artifact_file(dir / "p2.bin", q);
  EXPECT_EQ(tu::slurp(dir / "p2.bin"), tu::slurp(dir / "p.bin"));
  expect_strict_file(dir, dir / "p.bin", [](const std::string& f) { pipeline::read_parameterization_artifact_file(f); });
  stages::Parameterization pb = p;
  pb.halfedge_axis[2] = 2;
  pipeline::write_parameterization_artifact_file(dir / "bad.bin", pb);
  expect_io_error([&] { pipeline::read_parameterization_artifact_file(dir / "bad.bin"); },
                  "halfedge_axis value out of range");
  pb = p;
  pb.corner_uv[1].x() = INFINITY;
  pipeline::write_parameterization_artifact_file(dir / "bad.bin", pb);
  expect_io_error([&] { pipeline::read_parameterization_artifact_file(dir / "bad.bin"); },
                  "corner_uv holds a non-finite value");
}

TEST(FullPipelineCodecs, IntegerGridMapAndQuadMeshRoundTripBitExactly) {
  tu::ScratchDir dir;
  const CubeArtifacts& a = cube_artifacts();
  ASSERT_TRUE(a.quantized.validity.valid) << a.quantized.validity.summary();
  pipeline::QuantizeArtifact qa{a.quantized.igm, a.transform, Json::object()};
  pipeline::write_igm_artifact_file(dir / "g.bin", qa);
  const pipeline::QuantizeArtifact g = pipeline::read_igm_artifact_file(dir / "g.bin");
  EXPECT_TRUE(same_points(g.igm.corner_uv, qa.igm.corner_uv));
  ASSERT_EQ(g.igm.edge_transition.size(), qa.igm.edge_transition.size());
  int non_identity = 0;
  for (std::size_t e = 0; e < g.igm.edge_transition.size(); ++e) {
    EXPECT_EQ(g.igm.edge_transition[e].rotation, qa.igm.edge_transition[e].rotation);
    EXPECT_EQ(g.igm.edge_transition[e].tu, qa.igm.edge_transition[e].tu);
    EXPECT_EQ(g.igm.edge_transition[e].tv, qa.igm.edge_transition[e].tv);
    non_identity += qa.igm.edge_transition[e].rotation != 0 || qa.igm.edge_transition[e].tu != 0 ||
                    qa.igm.edge_transition[e].tv != 0;
  }
  EXPECT_GT(non_identity, 0);  // the cut carries real transitions
  EXPECT_EQ(g.igm.edge_feature, qa.igm.edge_feature);
  EXPECT_EQ(g.igm.vertex_index_quarters, qa.igm.vertex_index_quarters);
  EXPECT_EQ(g.igm.mesh.vertices, qa.igm.mesh.vertices);
  EXPECT_EQ(g.igm.mesh.triangles, qa.igm.mesh.triangles);
  EXPECT_EQ(g.transform.scale, a.transform.scale);
  EXPECT_TRUE(rsp::quantize::check_integer_grid_map(g.igm).valid);
  pipeline::write_igm_artifact_file(dir / "g2.bin", g);
  EXPECT_EQ(tu::slurp(dir / "g2.bin"), tu::slurp(dir / "g.bin"));
  expect_strict_file(dir, dir / "g.bin", [](const std::string& p) { pipeline::read_igm_artifact_file(p); });
  pipeline::QuantizeArtifact bad = qa;
  bad.igm.edge_transition[3].rotation = 5;
  pipeline::write_igm_artifact_file(dir / "bad.bin", bad);
  expect_io_error([&] { pipeline::read_igm_artifact_file(dir / "bad.bin"); }, "rotation outside 0..3");
  bad = qa;
  bad.igm.vertex_index_quarters.pop_back();
  pipeline::write_igm_artifact_file(dir / "bad.bin", bad);
  expect_io_error([&] { pipeline::read_igm_artifact_file(dir / "bad.bin"); }, "vertex_index_quarters has the wrong length");

  const rsp::extract::QuadMesh& m = a.extracted.mesh;
  ASSERT_EQ(m.num_quads(), 150);
  ASSERT_FALSE(m.feature_edges.empty());
  pipeline::write_quad_mesh_artifact_file(dir / "q.bin", m);
  const rsp::extract::QuadMesh r = pipeline::read_quad_mesh_artifact_file(dir / "q.bin");
  EXPECT_EQ(r.vertices, m.vertices);
  EXPECT_EQ(r.quads, m.quads);
  EXPECT_EQ(r.feature_edges, m.feature_edges);
  EXPECT_EQ(r.vertex_source, m.vertex_source);
  EXPECT_TRUE(rsp::extract::check_quad_mesh(r).is_valid_quad_mesh());
  expect_strict_file(dir, dir / "q.bin", [](const std::string& p) { pipeline::read_quad_mesh_artifact_file(p); });
  rsp::extract::QuadMesh mb = m;
  mb.quads[7][2] = m.num_vertices();
  pipeline::write_quad_mesh_artifact_file(dir / "bad.bin", mb);
  expect_io_error([&] { pipeline::read_quad_mesh_artifact_file(dir / "bad.bin"); }, "quads: vertex id out of range");
}

// ---------------------------------------------------------------------------------------------
// Option tables

TEST(FullPipelineOptions, TablesHoldTheAlgorithmDefaultsAndAreStrict) {
  const pipeline::StageRegistry registry = pipeline::product_registry();
  tu::ScratchDir dir;
  Config c = pipeline::resolve_config(Json{{"version", 1}}, dir.path(), "test", registry);
  // Every field of RspOptions, by its default.
  const stages::RspOptions rd;
  const stages::RspOptions ro = pipeline::rsp_options_table().to_struct(c.stage_options("rsp"));
  std::vector<std::string> rsp_keys;
  for (auto it = c.stage_options("rsp").begin(); it != c.stage_options("rsp").end(); ++it) rsp_keys.push_back(it.key());
  EXPECT_EQ(rsp_keys, (std::vector<std::string>{"alignment", "boundary_mode", "chebyshev", "curvature", "distortion",
                                                 "distortion_weight", "dual_regularization", "early_restart", "feasibility_restart",
                                                 "full_dual_step", "gradient_tolerance",
                                                 "inertia_correction", "inertia_fallback", "inertia_restart", "max_iterations",
                                                 "merit_fallback", "method", "pin_odd_cones", "prescribed_quantity",
                                                 "prescribed_value", "proximal", "regularizer", "residual_tolerance",
                                                 "restart_dual_regularization", "retry_with_sliver_flips", "second_order_correction", "stall_iterations", "stall_step",
                                                 "stall_stop_iterations", "step_expansion", "verbose"}));
  EXPECT_EQ(ro.inertia_correction, rd.inertia_correction);
  EXPECT_EQ(ro.inertia_fallback, rd.inertia_fallback);
  EXPECT_EQ(ro.inertia_restart, rd.inertia_restart);
  EXPECT_EQ(ro.early_restart, rd.early_restart);
  EXPECT_EQ(ro.feasibility_restart, rd.feasibility_restart);
  EXPECT_EQ(ro.retry_with_sliver_flips, rd.retry_with_sliver_flips);
  EXPECT_TRUE(ro.retry_with_sliver_flips);
  EXPECT_EQ(ro.dual_regularization, rd.dual_regularization);
  EXPECT_EQ(ro.restart_dual_regularization, rd.restart_dual_regularization);
  EXPECT_EQ(ro.second_order_correction, rd.second_order_correction);
  EXPECT_EQ(ro.full_dual_step, rd.full_dual_step);
  EXPECT_EQ(ro.stall_stop_iterations, rd.stall_stop_iterations);
  EXPECT_EQ(ro.step_expansion, rd.step_expansion);
  EXPECT_EQ(ro.pin_odd_cones, rd.pin_odd_cones);
  EXPECT_EQ(ro.distortion_weight, rd.distortion_weight);
  EXPECT_EQ(ro.regularizer, rd.regularizer);
  EXPECT_EQ(ro.boundary_mode, rd.boundary_mode);
  EXPECT_EQ(ro.prescribed_quantity, rd.prescribed_quantity);
  EXPECT_EQ(ro.max_iterations, rd.max_iterations);
  EXPECT_EQ(ro.proximal, rd.proximal);
  EXPECT_EQ(ro.stall_iterations, rd.stall_iterations);
  EXPECT_EQ(c.stage_options("rsp")["boundary_mode"], "aligned");
  // integrate: the FillLimit structs flattened.
  const stages::IntegrateOptions id;
  const stages::IntegrateOptions io =
      pipeline::integrate_options_table().to_struct(c.stage_options("integrate")).to_integrate_options();
  EXPECT_EQ(io.fill_limit.max_terms, id.fill_limit.max_terms);
  EXPECT_EQ(io.fill_limit.max_fill, id.fill_limit.max_fill);
  EXPECT_EQ(io.retry_fill_limit.max_fill, id.retry_fill_limit.max_fill);
  EXPECT_EQ(io.min_edge_weight, id.min_edge_weight);
  EXPECT_EQ(io.flip_reweight_rounds, id.flip_reweight_rounds);
  EXPECT_EQ(io.flip_reweight_factor, id.flip_reweight_factor);
  EXPECT_EQ(io.flip_reweight_min_weight, id.flip_reweight_min_weight);
  EXPECT_EQ(io.flip_reweight_rings, id.flip_reweight_rings);
  // quantize: the target is not an option (it is the config's "target").
  EXPECT_FALSE(c.stage_options("quantize").contains("target_faces"));
  EXPECT_FALSE(c.stage_options("quantize").contains("target_edge_length"));
  const auto qo = pipeline::quantize_options_for(c.stage_options("quantize"), c, 0.25);
  EXPECT_EQ(qo.target_faces, 3000.0);
  EXPECT_EQ(qo.target_edge_length, 0.0);
  const rsp::quantize::QuantizeOptions qd;
  EXPECT_EQ(qo.parity_repair_translations, qd.parity_repair_translations);
  EXPECT_EQ(qo.retry_locked_cone_faces, qd.retry_locked_cone_faces);
  EXPECT_EQ(qo.max_seconds, qd.max_seconds);
  EXPECT_EQ(qo.retry_near_cone_max_faces, qd.retry_near_cone_max_faces);
  EXPECT_EQ(qo.retry_near_cone_rings, qd.retry_near_cone_rings);
  EXPECT_EQ(qo.retry_near_cone_min_residue, qd.retry_near_cone_min_residue);
  EXPECT_EQ(qo.parity_first_retries, qd.parity_first_retries);
  EXPECT_EQ(qo.pin_cone_feature_offsets, qd.pin_cone_feature_offsets);
  EXPECT_EQ(qo.pin_cone_feature_max_distance, qd.pin_cone_feature_max_distance);
  EXPECT_EQ(qo.cone_separation_tied, qd.cone_separation_tied);
  EXPECT_EQ(qo.cone_offset_max_distance, qd.cone_offset_max_distance);
  EXPECT_EQ(qo.max_seconds_per_scale, qd.max_seconds_per_scale);
  EXPECT_EQ(qo.reuse_solver_ordering, qd.reuse_solver_ordering);
  Config e = pipeline::resolve_config(Json{{"version", 1}, {"target", {{"edge_length", 2.0}}}}, dir.path(), "t", registry);
  const auto qe = pipeline::quantize_options_for(e.stage_options("quantize"), e, 0.25);
  EXPECT_EQ(qe.target_faces, 0.0);
  EXPECT_DOUBLE_EQ(qe.target_edge_length, 0.5);  // user length x load scale
  // extract: extraction and metrics options in one table.
  const auto xo = pipeline::extract_options_table().to_struct(c.stage_options("extract"));
  EXPECT_EQ(xo.snap_tolerance, rsp::extract::ExtractOptions{}.snap_tolerance);
  EXPECT_EQ(xo.sample_spacing, rsp::extract::MetricsOptions{}.sample_spacing);
  EXPECT_EQ(xo.max_distance_samples, rsp::extract::MetricsOptions{}.max_distance_samples);
  EXPECT_EQ(xo.relax_collapsed_quads, rsp::extract::ExtractOptions{}.relax_collapsed_quads);
  EXPECT_EQ(xo.relax_collapsed_threshold, rsp::extract::ExtractOptions{}.relax_collapsed_threshold);
  EXPECT_EQ(xo.dissolve_folded_cone_cells, rsp::extract::ExtractOptions{}.dissolve_folded_cone_cells);
  // features: remeshing of sliver inputs.
  const stages::FeaturesOptions fd;
  const stages::FeaturesOptions fo = pipeline::features_options_table().to_struct(c.stage_options("features"));
  EXPECT_EQ(fo.remesh, fd.remesh);
  EXPECT_EQ(c.stage_options("features")["remesh"], "auto");
  EXPECT_EQ(fo.remesh_faces, fd.remesh_faces);
  EXPECT_EQ(fo.remesh_iterations, fd.remesh_iterations);
  EXPECT_EQ(fo.remesh_trigger_angle_deg, fd.remesh_trigger_angle_deg);
  EXPECT_EQ(fo.remesh_trigger_fraction, fd.remesh_trigger_fraction);
  EXPECT_EQ(fo.remesh_trigger_strip_rungs, fd.remesh_trigger_strip_rungs);
  EXPECT_EQ(fo.remesh_trigger_strip_angle_deg, fd.remesh_trigger_strip_angle_deg);
  EXPECT_EQ(fo.remesh_trigger_strip_gap, fd.remesh_trigger_strip_gap);
  EXPECT_EQ(fo.remesh_putback_max_turn_deg, fd.remesh_putback_max_turn_deg);
  EXPECT_EQ(fo.remesh_trigger_split_fraction, fd.remesh_trigger_split_fraction);
  EXPECT_EQ(fo.remesh_trigger_split_corners, fd.remesh_trigger_split_corners);
  EXPECT_EQ(fo.remesh_split_min_face_ratio, fd.remesh_split_min_face_ratio);
  EXPECT_EQ(fo.remesh_cusp_angle_deg, fd.remesh_cusp_angle_deg);
  EXPECT_FALSE(fo.refine_flip_slivers);  // on only in the runner's retry after a failed rsp

  auto error = [&](const Json& stages_json) -> std::string {
    try {
      pipeline::resolve_config(Json{{"version", 1}, {"stages", stages_json}}, dir.path(), "test", registry);
    } catch (const core::Error& err) {
      EXPECT_EQ(err.code(), core::ErrorCode::bad_config);
      return err.what();
    }
    ADD_FAILURE() << "no error for " << stages_json.dump();
    return "";
  };
  std::string b = error({{"rsp", {{"boundary_mode", "align"}}}});
  EXPECT_NE(b.find("stages.rsp.boundary_mode: invalid value \"align\" (choices: aligned, one_sided, prescribed); did you "
                   "mean \"aligned\"?"),
            std::string::npos) << b;
  std::string q = error({{"rsp", {{"prescribed_quantity", "uv"}}}});
  EXPECT_NE(q.find("stages.rsp.prescribed_quantity: invalid value \"uv\""), std::string::npos) << q;
  std::string w = error({{"rsp", {{"distortion_weight", 1.5}}}});
  EXPECT_NE(w.find("stages.rsp.distortion_weight: value 1.5 is out of range (must be [0, 1])"), std::string::npos) << w;
  std::string k = error({{"quantize", {{"target_faces", 10}}}});
  EXPECT_NE(k.find("stages.quantize.target_faces: unknown key"), std::string::npos) << k;
  std::string g = error({{"quantize", {{"parity_guard_max_class", 3}}}});
  EXPECT_NE(g.find("must be [-1, 2]"), std::string::npos) << g;
  std::string x = error({{"extract", {{"alow_folds", true}}}});
  EXPECT_NE(x.find("did you mean 'allow_folds'"), std::string::npos) << x;
  std::string i = error({{"integrate", {{"fill_max_terms", 0}}}});
  EXPECT_NE(i.find("stages.integrate.fill_max_terms: value 0 is out of range (must be >= 1)"), std::string::npos) << i;
}

// ---------------------------------------------------------------------------------------------
// Pipeline runs on the cube of side 5 (user units): 3 segments per edge, ~240 triangles

class FullPipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry = pipeline::product_registry();
    core::set_log_level(core::LogLevel::quiet);
    input = dir / "cube.obj";
    core::write_obj(input, user_cube(3));
  }
  void TearDown() override { core::set_log_level(core::LogLevel::info); }

  Config config(const std::vector<std::string>& sets = {}, const std::string& output = "out.obj",
                const std::string& cache_dir = "cache", const std::string& mesh = "") {
    pipeline::ConfigOverrides o;
    o.set = sets;
    Json raw = {{"version", 1},
                {"input", mesh.empty() ? input : mesh},
                {"output", output},
                {"target", {{"edge_length", 1.0}}},
                {"cache", {{"dir", cache_dir}}}};
    return pipeline::resolve_config(raw, dir.path(), "test", registry, o);
  }
  RunResult run(const Config& c, RunOptions o = {}) { return pipeline::run_pipeline(c, registry, o); }
  static std::vector<bool> cached(const RunResult& r) {
    std::vector<bool> c;
    for (const auto& s : r.stages) c.push_back(s.cached);
    return c;
  }
  pipeline::StageError stage_error(const Config& c, RunOptions o = {}) {
    try {
      run(c, o);
    } catch (const pipeline::StageError& e) {
      return e;
    }
    ADD_FAILURE() << "no stage error";
    return pipeline::StageError("", core::ErrorCode::internal, "");
  }

  pipeline::StageRegistry registry;
  tu::ScratchDir dir;
  std::string input;
};

struct ObjCounts {
  int vertices = 0, faces = 0, quads = 0, lines = 0;
  std::vector<core::Vec3> v;
  std::vector<std::vector<int>> f;
};

ObjCounts read_obj_counts(const std::string& path) {
  ObjCounts c;
  std::istringstream in(tu::slurp(path));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      core::Vec3 p;
      ls >> p.x() >> p.y() >> p.z();
      c.v.push_back(p);
      ++c.vertices;
    } else if (tag == "f") {
      std::vector<int> ids;
      std::string tok;
      while (ls >> tok) ids.push_back(std::stoi(tok) - 1);
      ++c.faces;
      c.quads += ids.size() == 4;
      c.f.push_back(ids);
    } else if (tag == "l") {
      ++c.lines;
    }
  }
  return c;
}

TEST_F(FullPipelineTest, CubeGivesUnitSquaresInUserUnitsWithMetricsNextToTheOutput) {
  RunResult r = run(config());
  ASSERT_EQ(r.stages.size(), 8u);
  EXPECT_EQ(cached(r), std::vector<bool>(8, false));
  EXPECT_EQ(r.output_stage, "extract");
  ASSERT_TRUE(r.output_written);
  std::map<std::string, Json> s;
  for (const auto& rec : r.stages) s[rec.stage] = rec.summary;

  EXPECT_EQ(s["rsp"]["converged"], true);
  EXPECT_LE(s["rsp"]["max_residual"].get<double>(), 1e-9);
  EXPECT_EQ(s["rsp"]["log"].size(), s["rsp"]["iterations"].get<std::size_t>());
  EXPECT_EQ(s["rsp"]["curvature_target"], false);
  EXPECT_EQ(s["cut"]["cut_mesh_euler_characteristic"], 1);
  EXPECT_EQ(s["cut"]["cut_mesh_boundary_loops"], 1);
  EXPECT_EQ(s["integrate"]["flipped_triangles"], 0);
  EXPECT_LE(s["integrate"]["seam_residual"].get<double>(), 1e-12);
  EXPECT_GT(s["integrate"]["num_alignment_rows"].get<int>(), 0);  // the 12 cube edges are features
  EXPECT_EQ(s["quantize"]["valid"], true);
  EXPECT_NEAR(s["quantize"]["target_quads"].get<double>(), 150.0, 1e-9);  // area 150 / edge length 1^2
  EXPECT_EQ(s["quantize"]["expected_quads"], 150);
  EXPECT_EQ(s["extract"]["quads"], 150);

  // The output: a pure quad mesh of 5 x 5 unit squares per cube face, in the input's units.
  const ObjCounts o = read_obj_counts(dir / "out.obj");
  EXPECT_EQ(o.faces, 150);
  EXPECT_EQ(o.quads, o.faces);
  EXPECT_EQ(o.vertices, 152);  // V - E + F = 2: 152 - 300 + 150
  EXPECT_EQ(o.lines, s["extract"]["feature_edges"].get<int>());
  double min_len = 1e9, max_len = 0;
  for (const auto& f : o.f)
    for (int k = 0; k < 4; ++k) {
      const double l = (o.v[f[k]] - o.v[f[(k + 1) % 4]]).norm();
      min_len = std::min(min_len, l), max_len = std::max(max_len, l);
    }
  EXPECT_NEAR(min_len, 1.0, 1e-9);
  EXPECT_NEAR(max_len, 1.0, 1e-9);
  core::Vec3 lo(1e9, 1e9, 1e9), hi(-1e9, -1e9, -1e9);
  for (const auto& p : o.v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  EXPECT_LT((lo - core::Vec3(-1.5, -4.5, 0.5)).norm(), 1e-9);
  EXPECT_LT((hi - core::Vec3(3.5, 0.5, 5.5)).norm(), 1e-9);

  // metrics.json next to the output, the same as in the cache entry and in the summary.
  const std::string metrics_path = dir / "out.metrics.json";
  EXPECT_EQ(pipeline::metrics_path_for(dir / "out.obj"), metrics_path);
  const Json m = Json::parse(tu::slurp(metrics_path));
  EXPECT_EQ(m, Json::parse(tu::slurp(r.stages[7].cache_dir + "/metrics.json")));
  EXPECT_EQ(m, s["extract"]["metrics"]);
  EXPECT_EQ(m["num_faces"], 150);
  EXPECT_EQ(m["target_faces"], 150);
  EXPECT_DOUBLE_EQ(m["face_count_ratio"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(m["quad_fraction"].get<double>(), 1.0);
  EXPECT_EQ(m["euler_input"], 2);
  EXPECT_EQ(m["euler_output"], 2);
  EXPECT_EQ(m["boundary_loops_output"], 0);
  EXPECT_EQ(m["interior_irregular"], 8);  // the cube corners, valence 3
  EXPECT_LT(m["angle_deviation_deg"]["max"].get<double>(), 1e-6);
  EXPECT_EQ(m["angle_deviation_deg"]["histogram"][0], 150);
  EXPECT_NEAR(m["scaled_jacobian_min"].get<double>(), 1.0, 1e-9);
  EXPECT_LT(m["hausdorff"].get<double>(), 1e-9);
  EXPECT_NEAR(m["feature_length"].get<double>(), 60.0, 1e-9);  // 12 edges of length 5
  EXPECT_NEAR(m["feature_coverage"].get<double>(), 1.0, 1e-9);  // 1 + round-off
  EXPECT_NEAR(m["bbox_diagonal"].get<double>(), 5 * std::sqrt(3.0), 1e-9);

  // Reports stored in the cache entries.
  const Json pr = Json::parse(tu::slurp(r.stages[5].cache_dir + "/param_report.json"));
  EXPECT_EQ(pr["flipped_triangles"], s["integrate"]["flipped_triangles"]);
  EXPECT_EQ(pr["num_faces"], s["features"]["faces"]);
  EXPECT_LT(pr["nonorthogonality_max_deg"].get<double>(), 1e-6);  // flat faces: exact squares
  const Json qr = Json::parse(tu::slurp(r.stages[6].cache_dir + "/quantize_report.json"));
  ASSERT_GE(qr["attempts"].size(), 1u);
  EXPECT_EQ(qr["attempts"].back()["valid"], true);
  EXPECT_EQ(qr["validity"]["expected_quads"], 150);
  EXPECT_NE(tu::slurp(r.stages[7].cache_dir + "/extract_report.txt").find("quads 150"), std::string::npos);
}

TEST_F(FullPipelineTest, OnlyChangedStagesAndTheirSuccessorsRerun) {
  const RunResult a = run(config());
  EXPECT_EQ(cached(run(config())), std::vector<bool>(8, true));

  // An extract option: only extract re-runs; its histogram follows the option.
  const RunResult x = run(config({"stages.extract.histogram_bin_degrees=10"}));
  EXPECT_EQ(cached(x), (std::vector<bool>{true, true, true, true, true, true, true, false}));
  EXPECT_EQ(x.stages[7].summary["metrics"]["angle_deviation_deg"]["histogram"].size(), 9u);
  EXPECT_EQ(x.stages[6].key, a.stages[6].key);

  // The target: quantize and extract re-run (same edge length given as a face count: same quads).
  const RunResult t = run(config({"target.faces=150"}));
  EXPECT_EQ(cached(t), (std::vector<bool>{true, true, true, true, true, true, false, false}));
  EXPECT_NE(t.stages[6].key, a.stages[6].key);
  EXPECT_EQ(t.stages[7].summary["quads"], 150);
  const RunResult t2 = run(config({"target.edge_length=0.5"}));
  EXPECT_EQ(cached(t2), (std::vector<bool>{true, true, true, true, true, true, false, false}));
  EXPECT_EQ(t2.stages[7].summary["quads"], 600);  // 10 x 10 per face
  EXPECT_EQ(t2.stages[7].summary["metrics"]["target_faces"], 600);

  // An rsp option: rsp and what reads it re-run; cut (features + frame_field only) stays cached.
  const RunResult r = run(config({"stages.rsp.regularizer=0.02"}));
  EXPECT_EQ(cached(r), (std::vector<bool>{true, true, true, false, true, false, false, false}));
  // A quantize option: quantize + extract.
  const RunResult q = run(config({"stages.quantize.stiffening_factor=3"}));
  EXPECT_EQ(cached(q), (std::vector<bool>{true, true, true, true, true, true, false, false}));
  // --until integrate stops there and writes no output.
  fs::remove(dir / "out.obj");
  RunOptions until;
  until.until = "integrate";
  const RunResult u = run(config({"stages.integrate.min_edge_weight=1e-4"}), until);
  ASSERT_EQ(u.stages.size(), 6u);
  EXPECT_FALSE(u.stages[5].cached);
  EXPECT_FALSE(u.output_written);
  EXPECT_FALSE(fs::exists(dir / "out.obj"));
}

TEST_F(FullPipelineTest, DebugObjsOfCutAndIntegrate) {
  const RunResult r = run(config({"stages.cut.write_debug_obj=true", "stages.integrate.write_debug_obj=true"}));
  ASSERT_EQ(r.stages[4].summary["debug_obj"], "cut.obj");
  const std::string cut_obj = tu::slurp(r.stages[4].cache_dir + "/cut.obj");
  int l_lines = 0, vt_lines = 0, f_lines = 0;
  std::istringstream in(cut_obj);
  for (std::string line; std::getline(in, line);) l_lines += line.rfind("l ", 0) == 0;
  EXPECT_EQ(l_lines, r.stages[4].summary["arcs"].get<int>());
  ASSERT_EQ(r.stages[5].summary["debug_obj"], "parameterization.obj");
  std::istringstream pin(tu::slurp(r.stages[5].cache_dir + "/parameterization.obj"));
  for (std::string line; std::getline(pin, line);) {
    vt_lines += line.rfind("vt ", 0) == 0;
    f_lines += line.rfind("f ", 0) == 0;
  }
  EXPECT_EQ(f_lines, r.stages[1].summary["faces"].get<int>());
  EXPECT_EQ(vt_lines, 3 * f_lines);  // one vt per corner
}

TEST_F(FullPipelineTest, DeterministicOutputsAndArtifacts) {
  const RunResult a = run(config({}, "a.obj", "c1"));
  const RunResult b = run(config({}, "b.obj", "c2"));
  EXPECT_EQ(cached(b), std::vector<bool>(8, false));
  EXPECT_EQ(tu::slurp(dir / "a.obj"), tu::slurp(dir / "b.obj"));
  EXPECT_EQ(tu::slurp(dir / "a.metrics.json"), tu::slurp(dir / "b.metrics.json"));
  for (const auto& [i, file] : std::vector<std::pair<int, std::string>>{{4, "cut_graph.bin"},
                                                                       {5, "parameterization.bin"},
                                                                       {6, "integer_grid_map.bin"},
                                                                       {7, "quad_mesh.bin"}}) {
    EXPECT_EQ(tu::slurp(a.stages[i].cache_dir + "/" + file), tu::slurp(b.stages[i].cache_dir + "/" + file)) << file;
  }
  const auto ra = pipeline::read_rsp_artifact_file(a.stages[3].cache_dir + "/rsp_solution.bin");
  const auto rb = pipeline::read_rsp_artifact_file(b.stages[3].cache_dir + "/rsp_solution.bin");
  EXPECT_TRUE(same_bits(ra.u, rb.u) && same_bits(ra.v, rb.v) && same_bits(ra.theta, rb.theta));

  // A damaged integer-grid map entry is detected and recomputed to the same bytes.
  const std::string igm = a.stages[6].cache_dir + "/integer_grid_map.bin";
  const std::string good = tu::slurp(igm);
  tu::spit(igm, good.substr(0, good.size() - 3));
  const RunResult c = run(config({}, "a.obj", "c1"));
  EXPECT_EQ(cached(c), (std::vector<bool>{true, true, true, true, true, true, false, true}));
  EXPECT_NE(c.stages[6].note.find("corrupt cache entry"), std::string::npos) << c.stages[6].note;
  EXPECT_EQ(tu::slurp(igm), good);
}

TEST_F(FullPipelineTest, RspFailureAndCurvatureTarget) {
  const std::string sphere = dir / "sphere.obj";
  core::write_obj(sphere, core::make_icosphere(2));
  // One Newton iteration is not enough on a sphere: stage error with the last residuals.
  const pipeline::StageError e = stage_error(config({"stages.rsp.max_iterations=1"}, "s.obj", "cache", sphere));
  EXPECT_EQ(e.stage(), "rsp");
  EXPECT_EQ(e.code(), core::ErrorCode::stage_failed);
  EXPECT_NE(std::string(e.what()).find("no convergence after 1 Newton iterations"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("max|G| = "), std::string::npos) << e.what();

  // The curvature objective needs the frame field's aspect target.
  RunOptions until;
  until.until = "rsp";
  const pipeline::StageError c = stage_error(config({"stages.rsp.curvature=1"}, "s.obj", "cache", sphere), until);
  EXPECT_EQ(c.stage(), "rsp");
  EXPECT_EQ(c.code(), core::ErrorCode::bad_config);
  EXPECT_NE(std::string(c.what()).find("set stages.frame_field.mode to \"curvature\""), std::string::npos) << c.what();
  const RunResult ok =
      run(config({"stages.rsp.curvature=1", "stages.frame_field.mode=curvature"}, "s.obj", "cache", sphere), until);
  EXPECT_EQ(ok.stages[3].summary["curvature_target"], true);
  EXPECT_EQ(ok.stages[3].summary["converged"], true);
  const RunResult plain = run(config({"stages.frame_field.mode=curvature"}, "s.obj", "cache", sphere), until);
  EXPECT_TRUE(plain.stages[2].cached);
  // Same field, the curvature term changes the objective.
  EXPECT_NE(plain.stages[3].summary["objective"], ok.stages[3].summary["objective"]);
}

}  // namespace
