#include "pipeline/integrate_artifact.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include "core/halfedge.h"
#include "pipeline/binary_io_extra.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'P', 'A', 'R', 'M', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr const char* kFile = "parameterization.bin";

void expect_finite(ByteReader& r, const std::vector<Eigen::Vector2d>& v, const char* field) {
  for (const auto& p : v) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) r.fail(std::string(field) + " holds a non-finite value");
  }
}

}  // namespace

void write_parameterization_artifact_file(const std::string& path, const stages::Parameterization& p) {
  ByteWriter w;
  w.put_header(kMagic, kFormat);
  put_points2(w, p.corner_uv);
  put_points2(w, p.copy_uv);
  w.put_vector<std::int32_t>(p.corner_copy);
  w.put_vector<std::int8_t>(p.halfedge_rotation);
  w.put_vector<std::int32_t>(p.arc_rotation);
  put_points2(w, p.arc_translation);
  put_points2(w, p.halfedge_translation);
  w.put_vector<std::int8_t>(p.halfedge_axis);
  put_points2(w, p.target_edge_vector);
  for (double x : {p.uv_extent, p.seam_residual, p.translation_residual, p.alignment_residual, p.edge_vector_error})
    w.put(x);
  for (int n : {p.num_seam_rows, p.num_alignment_rows, p.num_redundant_rows, p.num_free_variables, p.num_deferred_rows,
                p.num_refinement_steps})
    w.put(std::int32_t(n));
  w.put(std::int64_t(p.reduced_nonzeros));
  w.put(std::int64_t(p.reduction_nonzeros));
  w.put(std::int32_t(p.max_expression_terms));
  w.put(std::int32_t(p.num_clamped_weights));
  w.write_file(path);
}

stages::Parameterization read_parameterization_artifact_file(const std::string& path) {
  ByteReader r(path, "parameterization artifact");
  r.expect_header(kMagic, kFormat);
  stages::Parameterization p;
  p.corner_uv = get_points2(r, "corner_uv");
  p.copy_uv = get_points2(r, "copy_uv");
  p.corner_copy = r.get_vector<std::int32_t, int>("corner_copy");
  p.halfedge_rotation = r.get_vector<std::int8_t, int>("halfedge_rotation");
  p.arc_rotation = r.get_vector<std::int32_t, int>("arc_rotation");
  p.arc_translation = get_points2(r, "arc_translation");
  p.halfedge_translation = get_points2(r, "halfedge_translation");
  p.halfedge_axis = r.get_vector<std::int8_t, signed char>("halfedge_axis");
  p.target_edge_vector = get_points2(r, "target_edge_vector");
  for (double* x : {&p.uv_extent, &p.seam_residual, &p.translation_residual, &p.alignment_residual,
                    &p.edge_vector_error})
    *x = r.get<double>("residuals");
  for (int* n : {&p.num_seam_rows, &p.num_alignment_rows, &p.num_redundant_rows, &p.num_free_variables,
                 &p.num_deferred_rows, &p.num_refinement_steps})
    *n = r.get<std::int32_t>("row counts");
  p.reduced_nonzeros = long(r.get<std::int64_t>("reduced_nonzeros"));
  p.reduction_nonzeros = long(r.get<std::int64_t>("reduction_nonzeros"));
  p.max_expression_terms = r.get<std::int32_t>("max_expression_terms");
  p.num_clamped_weights = r.get<std::int32_t>("num_clamped_weights");
  r.expect_end();

  const std::size_t nh = p.corner_uv.size();
  if (nh % 3 != 0) r.fail("corner_uv length is not a multiple of 3");
  expect_size(r, p.corner_copy, nh, "corner_copy");
  expect_size(r, p.halfedge_rotation, nh, "halfedge_rotation");
  expect_size(r, p.halfedge_translation, nh, "halfedge_translation");
  expect_size(r, p.halfedge_axis, nh, "halfedge_axis");
  expect_size(r, p.target_edge_vector, nh, "target_edge_vector");
  expect_size(r, p.arc_translation, p.arc_rotation.size(), "arc_translation");
  expect_each_in(r, p.corner_copy, 0, (long long)p.copy_uv.size() - 1, "corner_copy");
  expect_each_in(r, p.halfedge_rotation, 0, 3, "halfedge_rotation");
  expect_each_in(r, p.arc_rotation, 0, 3, "arc_rotation");
  expect_each_in(r, p.halfedge_axis, -1, 1, "halfedge_axis");
  expect_finite(r, p.corner_uv, "corner_uv");
  expect_finite(r, p.copy_uv, "copy_uv");
  return p;
}

Json param_report_json(const stages::ParamReport& q) {
  return {{"num_faces", q.num_faces},
          {"flipped_triangles", q.flipped_triangles},
          {"degenerate_triangles", q.degenerate_triangles},
          {"nonorthogonality_l2_deg", q.nonorthogonality_l2_deg},
          {"nonorthogonality_mean_deg", q.nonorthogonality_mean_deg},
          {"nonorthogonality_max_deg", q.nonorthogonality_max_deg},
          {"integration_error_l2", q.integration_error_l2},
          {"angle_deviation_l2_deg", q.angle_deviation_l2_deg},
          {"scale_deviation_l2", q.scale_deviation_l2},
          {"stretch_deviation_l2", q.stretch_deviation_l2},
          {"area_distortion_l2", q.area_distortion_l2},
          {"edge_vector_error", q.edge_vector_error},
          {"seam_residual", q.seam_residual},
          {"alignment_residual", q.alignment_residual},
          {"uv_extent", q.uv_extent}};
}

ArtifactCodec integrate_artifact_codec() {
  ArtifactCodec c;
  c.type = kIntegrateArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<IntegrateArtifact>&>(a).value;
    write_parameterization_artifact_file((fs::path(dir) / kFile).string(), typed.param);
    write_text_file_atomic((fs::path(dir) / kParamReportFile).string(), typed.report.dump(2) + "\n");
    std::vector<std::string> files{kFile, kParamReportFile};
    if (typed.debug_mesh) {
      const core::Mesh& m = typed.debug_mesh->mesh;
      const core::HalfedgeMesh topo(m.triangles, m.num_vertices());
      stages::write_parameterization_obj((fs::path(dir) / kIntegrateDebugObj).string(), m, topo, typed.param,
                                         typed.debug_mesh->edge_constrained);
      files.push_back(kIntegrateDebugObj);
    }
    return files;
  };
  c.load = [](const std::string& dir) {
    IntegrateArtifact a;
    a.param = read_parameterization_artifact_file((fs::path(dir) / kFile).string());
    const std::string report_path = (fs::path(dir) / kParamReportFile).string();
    a.report = parse_json_strict(read_text_file(report_path, int(core::ErrorCode::io)), report_path);
    return make_artifact(std::move(a));
  };
  return c;
}

}  // namespace rsp::pipeline
