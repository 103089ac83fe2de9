#include "pipeline/quantize_artifact.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include "pipeline/binary_io_extra.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'I', 'G', 'M', 'P', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr const char* kFile = "integer_grid_map.bin";

}  // namespace

void write_igm_artifact_file(const std::string& path, const QuantizeArtifact& a) {
  const quantize::IntegerGridMap& g = a.igm;
  ByteWriter w;
  w.put_header(kMagic, kFormat);
  for (int k = 0; k < 3; ++k) w.put(double(a.transform.translation[k]));
  w.put(double(a.transform.scale));
  w.put(std::int64_t(g.mesh.vertices.rows()));
  for (Eigen::Index i = 0; i < g.mesh.vertices.rows(); ++i)
    for (int k = 0; k < 3; ++k) w.put(double(g.mesh.vertices(i, k)));
  w.put(std::int64_t(g.mesh.triangles.rows()));
  for (Eigen::Index i = 0; i < g.mesh.triangles.rows(); ++i)
    for (int k = 0; k < 3; ++k) w.put(std::int32_t(g.mesh.triangles(i, k)));
  put_points2(w, g.corner_uv);
  w.put(std::int64_t(g.edge_transition.size()));
  for (const auto& t : g.edge_transition) {
    w.put(std::int8_t(t.rotation));
    w.put(std::int64_t(t.tu));
    w.put(std::int64_t(t.tv));
  }
  w.put_vector<std::uint8_t>(g.edge_feature);
  w.put_vector<std::int32_t>(g.vertex_index_quarters);
  w.write_file(path);
}

QuantizeArtifact read_igm_artifact_file(const std::string& path) {
  ByteReader r(path, "integer-grid map artifact");
  r.expect_header(kMagic, kFormat);
  QuantizeArtifact a;
  quantize::IntegerGridMap& g = a.igm;
  for (int k = 0; k < 3; ++k) a.transform.translation[k] = r.get<double>("translation");
  a.transform.scale = r.get<double>("scale");
  const auto nv = r.get<std::int64_t>("vertex count");
  if (nv < 0 || nv > (1LL << 31)) r.fail("bad vertex count");
  g.mesh.vertices.resize(nv, 3);
  for (std::int64_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) g.mesh.vertices(i, k) = r.get<double>("vertex positions");
  const auto nf = r.get<std::int64_t>("face count");
  if (nf < 0 || nf > (1LL << 31)) r.fail("bad face count");
  g.mesh.triangles.resize(nf, 3);
  for (std::int64_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      const auto v = r.get<std::int32_t>("triangles");
      if (v < 0 || v >= nv) r.fail("vertex id out of range");
      g.mesh.triangles(i, k) = v;
    }
  }
  g.corner_uv = get_points2(r, "corner_uv");
  const auto ne = r.get<std::int64_t>("edge count");
  if (ne < 0 || ne > (1LL << 31)) r.fail("bad edge count");
  g.edge_transition.resize(static_cast<std::size_t>(ne));
  for (auto& t : g.edge_transition) {
    t.rotation = r.get<std::int8_t>("edge_transition rotation");
    t.tu = r.get<std::int64_t>("edge_transition tu");
    t.tv = r.get<std::int64_t>("edge_transition tv");
    if (t.rotation < 0 || t.rotation > 3) r.fail("edge_transition rotation outside 0..3");
  }
  g.edge_feature = get_flags(r, "edge_feature");
  g.vertex_index_quarters = r.get_vector<std::int32_t, int>("vertex_index_quarters");
  r.expect_end();
  expect_size(r, g.corner_uv, std::size_t(3 * nf), "corner_uv");
  expect_size(r, g.edge_feature, std::size_t(ne), "edge_feature");
  expect_size(r, g.vertex_index_quarters, std::size_t(nv), "vertex_index_quarters");
  for (const auto& p : g.corner_uv) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) r.fail("corner_uv holds a non-finite value");
  }
  if (!(a.transform.scale > 0) || !std::isfinite(a.transform.scale)) r.fail("scale is not positive");
  return a;
}

Json quantize_report_json(const quantize::QuantizeReport& q, const quantize::IgmValidity& v) {
  Json attempts = Json::array();
  for (const auto& t : q.attempts) {
    attempts.push_back({{"scale", t.scale},
                        {"valid", t.valid},
                        {"outcome", t.outcome},
                        {"num_non_positive_faces", t.num_non_positive_faces},
                        {"num_non_positive_before_stiffening", t.num_non_positive_before_stiffening},
                        {"num_non_positive_after_untangle", t.num_non_positive_after_untangle},
                        {"num_stuck_faces", t.num_stuck_faces},
                        {"num_non_positive_before_local_repair", t.num_non_positive_before_local_repair},
                        {"num_local_repair_moves", t.num_local_repair_moves},
                        {"expected_quads", t.expected_quads}});
  }
  Json validity = {{"valid", v.valid},
                   {"num_inexact_transitions", v.num_inexact_transitions},
                   {"num_bad_rotations", v.num_bad_rotations},
                   {"num_non_integer_cones", v.num_non_integer_cones},
                   {"num_unaligned_features", v.num_unaligned_features},
                   {"num_non_integer_features", v.num_non_integer_features},
                   {"num_non_positive_faces", v.num_non_positive_faces},
                   {"num_negative_faces", v.num_negative_faces},
                   {"num_bad_angle_sums", v.num_bad_angle_sums},
                   {"uv_area", v.uv_area},
                   {"uv_area_deviation", v.uv_area_deviation},
                   {"expected_quads", v.expected_quads},
                   {"messages", v.messages}};
  return {{"method", q.method},
          {"target_quads", q.target_quads},
          {"initial_scale", q.initial_scale},
          {"final_scale", q.final_scale},
          {"scale_steps", q.scale_steps},
          {"expected_quads", q.expected_quads},
          {"num_cones", q.num_cones},
          {"num_cut_edges", q.num_cut_edges},
          {"num_integer_variables", q.num_integer_variables},
          {"num_rounding_solves", q.num_rounding_solves},
          {"num_stiffening_iterations", q.num_stiffening_iterations},
          {"flips_before", q.flips_before},
          {"flips_after_untangle", q.flips_after_untangle},
          {"untangle_summary", q.untangle_summary},
          {"untangle_seconds", q.untangle_seconds},
          {"flips_after", q.flips_after},
          {"num_collinear_faces", q.num_collinear_faces},
          {"num_local_repair_moves", q.num_local_repair_moves},
          {"num_cone_offset_pairs", q.num_cone_offset_pairs},
          {"input_seam_residual", q.input_seam_residual},
          {"seconds", q.seconds},
          {"attempts", attempts},
          {"validity", validity}};
}

ArtifactCodec quantize_artifact_codec() {
  ArtifactCodec c;
  c.type = kQuantizeArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<QuantizeArtifact>&>(a).value;
    write_igm_artifact_file((fs::path(dir) / kFile).string(), typed);
    write_text_file_atomic((fs::path(dir) / kQuantizeReportFile).string(), typed.report.dump(2) + "\n");
    return std::vector<std::string>{kFile, kQuantizeReportFile};
  };
  c.load = [](const std::string& dir) {
    QuantizeArtifact a = read_igm_artifact_file((fs::path(dir) / kFile).string());
    const std::string report_path = (fs::path(dir) / kQuantizeReportFile).string();
    a.report = parse_json_strict(read_text_file(report_path, int(core::ErrorCode::io)), report_path);
    return make_artifact(std::move(a));
  };
  return c;
}

}  // namespace rsp::pipeline
