#include "pipeline/extract_artifact.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "pipeline/binary_io_extra.h"
#include "pipeline/output_file.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'Q', 'U', 'A', 'D', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr const char* kFile = "quad_mesh.bin";

}  // namespace

void write_quad_mesh_artifact_file(const std::string& path, const extract::QuadMesh& m) {
  ByteWriter w;
  w.put_header(kMagic, kFormat);
  w.put(std::int64_t(m.vertices.rows()));
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    for (int k = 0; k < 3; ++k) w.put(double(m.vertices(i, k)));
  w.put(std::int64_t(m.quads.size()));
  for (const auto& q : m.quads)
    for (int v : q) w.put(std::int32_t(v));
  w.put(std::int64_t(m.feature_edges.size()));
  for (const auto& e : m.feature_edges)
    for (int v : e) w.put(std::int32_t(v));
  w.put_vector<std::int32_t>(m.vertex_source);
  w.write_file(path);
}

extract::QuadMesh read_quad_mesh_artifact_file(const std::string& path) {
  ByteReader r(path, "quad mesh artifact");
  r.expect_header(kMagic, kFormat);
  extract::QuadMesh m;
  const auto nv = r.get<std::int64_t>("vertex count");
  if (nv < 0 || nv > (1LL << 31)) r.fail("bad vertex count");
  m.vertices.resize(nv, 3);
  for (std::int64_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) {
      m.vertices(i, k) = r.get<double>("vertex positions");
      if (!std::isfinite(m.vertices(i, k))) r.fail("vertex positions hold a non-finite value");
    }
  auto ids = [&](const char* field) {
    const auto v = r.get<std::int32_t>(field);
    if (v < 0 || v >= nv) r.fail(std::string(field) + ": vertex id out of range");
    return int(v);
  };
  const auto nq = r.get<std::int64_t>("quad count");
  if (nq < 0 || nq > (1LL << 31)) r.fail("bad quad count");
  m.quads.resize(static_cast<std::size_t>(nq));
  for (auto& q : m.quads)
    for (int& v : q) v = ids("quads");
  const auto nl = r.get<std::int64_t>("feature edge count");
  if (nl < 0 || nl > (1LL << 31)) r.fail("bad feature edge count");
  m.feature_edges.resize(static_cast<std::size_t>(nl));
  for (auto& e : m.feature_edges)
    for (int& v : e) v = ids("feature_edges");
  m.vertex_source = r.get_vector<std::int32_t, int>("vertex_source");
  r.expect_end();
  expect_size(r, m.vertex_source, std::size_t(nv), "vertex_source");
  for (int s : m.vertex_source) {
    if (s < -1) r.fail("vertex_source value out of range");
  }
  return m;
}

Json quad_metrics_json(const extract::QuadMetrics& q) {
  return {{"num_faces", q.num_faces},
          {"target_faces", q.target_faces},
          {"face_count_ratio", q.face_count_ratio},
          {"quad_fraction", q.quad_fraction},
          {"num_vertices", q.num_vertices},
          {"interior_vertices", q.interior_vertices},
          {"boundary_vertices", q.boundary_vertices},
          {"interior_irregular", q.interior_irregular},
          {"boundary_irregular", q.boundary_irregular},
          {"angle_deviation_deg",
           {{"median", q.angle_deviation_median},
            {"mean", q.angle_deviation_mean},
            {"p95", q.angle_deviation_p95},
            {"max", q.angle_deviation_max},
            {"histogram_bin_degrees", q.angle_histogram_bin_degrees},
            {"histogram", q.angle_deviation_histogram}}},
          {"scaled_jacobian_min", q.scaled_jacobian_min},
          {"inverted_quads", q.num_inverted_quads},
          {"scaled_jacobian_mean", q.scaled_jacobian_mean},
          {"hausdorff", q.hausdorff},
          {"hausdorff_quad_to_input", q.hausdorff_quad_to_input},
          {"hausdorff_input_to_quad", q.hausdorff_input_to_quad},
          {"mean_distance", q.mean_distance},
          {"vertex_distance_max", q.vertex_distance_max},
          {"distances_relative_to", "input bounding-box diagonal"},
          {"bbox_diagonal", q.bbox_diagonal},
          {"feature_coverage", q.feature_coverage},
          {"feature_length", q.feature_length},
          {"euler_input", q.euler_input},
          {"euler_output", q.euler_output},
          {"boundary_loops_input", q.boundary_loops_input},
          {"boundary_loops_output", q.boundary_loops_output}};
}

Json smooth_report_json(const extract::SmoothReport& r, const extract::SmoothOptions& o) {
  return {{"iterations", o.iterations},
          {"step", o.step},
          {"min_scaled_jacobian", o.min_scaled_jacobian},
          {"fixed_vertices", r.fixed_vertices},
          {"curve_vertices", r.curve_vertices},
          {"free_vertices", r.free_vertices},
          {"feature_curves", r.num_curves},
          {"moves_accepted", r.moves_accepted},
          {"moves_rejected", r.moves_rejected},
          {"max_displacement", r.max_displacement},
          {"max_surface_distance", r.max_surface_distance},
          {"max_curve_distance", r.max_curve_distance}};
}

std::string metrics_path_for(const std::string& output) {
  fs::path p(output);
  return (p.parent_path() / (p.stem().string() + ".metrics.json")).string();
}

void write_quad_mesh_output(const std::string& path, const extract::QuadMesh& mesh) {
  write_output_file(path, [&](const std::string& tmp, const std::string& ext) {
    if (ext == ".obj")
      extract::write_quad_obj(tmp, mesh);
    else
      extract::write_quad_ply(tmp, mesh);
  });
}

ArtifactCodec extract_artifact_codec() {
  ArtifactCodec c;
  c.type = kExtractArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<ExtractArtifact>&>(a).value;
    write_quad_mesh_artifact_file((fs::path(dir) / kFile).string(), typed.mesh);
    write_text_file_atomic((fs::path(dir) / kMetricsFile).string(), typed.metrics.dump(2) + "\n");
    write_text_file_atomic((fs::path(dir) / kExtractReportFile).string(), typed.report_text);
    return std::vector<std::string>{kFile, kMetricsFile, kExtractReportFile};
  };
  c.load = [](const std::string& dir) {
    ExtractArtifact a;
    a.mesh = read_quad_mesh_artifact_file((fs::path(dir) / kFile).string());
    const std::string metrics_path = (fs::path(dir) / kMetricsFile).string();
    a.metrics = parse_json_strict(read_text_file(metrics_path, int(ErrorCode::io)), metrics_path);
    a.report_text = read_text_file((fs::path(dir) / kExtractReportFile).string(), int(ErrorCode::io));
    return make_artifact(std::move(a));
  };
  c.write_output = [](const Artifact& a, const std::string& path) {
    const auto& typed = dynamic_cast<const ArtifactOf<ExtractArtifact>&>(a).value;
    write_quad_mesh_output(path, typed.mesh);
    write_text_file_atomic(metrics_path_for(path), typed.metrics.dump(2) + "\n");
  };
  return c;
}

}  // namespace rsp::pipeline
