#include "pipeline/frame_field_artifact.h"

#include <filesystem>
#include <vector>

#include "pipeline/binary_io.h"
#include "stages/frame_field/frame_field_stage.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'F', 'F', 'L', 'D', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr const char* kFile = "frame_field.bin";

template <class T>
void expect_length(ByteReader& r, const std::vector<T>& v, std::size_t n, const char* field) {
  if (v.size() != n) r.fail(std::string(field) + " has the wrong length");
}

void expect_flags(ByteReader& r, const std::vector<char>& v, const char* field) {
  for (char c : v) {
    if (c != 0 && c != 1) r.fail(std::string(field) + " holds a value other than 0 or 1");
  }
}

void expect_vertex_list(ByteReader& r, const std::vector<int>& v, std::size_t nv, const char* field) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] < 0 || std::size_t(v[i]) >= nv) r.fail(std::string(field) + " vertex out of range");
    if (i > 0 && v[i] <= v[i - 1]) r.fail(std::string(field) + " not strictly ascending");
  }
}

}  // namespace

void write_frame_field_artifact_file(const std::string& path, const stages::FrameField& f) {
  ByteWriter w;
  w.put_header(kMagic, kFormat);
  w.put_vector<double>(f.face_angle);
  w.put_vector<std::int32_t>(f.edge_jump);
  w.put_vector<double>(f.edge_omega0);
  w.put_vector<std::uint8_t>(f.edge_in_tree);
  w.put_vector<std::int8_t>(f.corner_sign);
  w.put_vector<double>(f.vertex_index);
  w.put_vector<std::uint8_t>(f.vertex_odd_cone);
  w.put_vector<std::int32_t>(f.cones);
  w.put_vector<std::uint8_t>(f.face_fixed);
  w.put_vector<std::int32_t>(f.boundary_cones);
  w.put_vector<double>(f.vertex_curvature_aspect);
  w.put(std::int32_t(f.seed_face));
  w.write_file(path);
}

stages::FrameField read_frame_field_artifact_file(const std::string& path) {
  ByteReader r(path, "frame field artifact");
  r.expect_header(kMagic, kFormat);
  stages::FrameField f;
  f.face_angle = r.get_vector<double, double>("face_angle");
  f.edge_jump = r.get_vector<std::int32_t, int>("edge_jump");
  f.edge_omega0 = r.get_vector<double, double>("edge_omega0");
  f.edge_in_tree = r.get_vector<std::uint8_t, char>("edge_in_tree");
  f.corner_sign = r.get_vector<std::int8_t, signed char>("corner_sign");
  f.vertex_index = r.get_vector<double, double>("vertex_index");
  f.vertex_odd_cone = r.get_vector<std::uint8_t, char>("vertex_odd_cone");
  f.cones = r.get_vector<std::int32_t, int>("cones");
  f.face_fixed = r.get_vector<std::uint8_t, char>("face_fixed");
  f.boundary_cones = r.get_vector<std::int32_t, int>("boundary_cones");
  f.vertex_curvature_aspect = r.get_vector<double, double>("vertex_curvature_aspect");
  f.seed_face = r.get<std::int32_t>("seed_face");
  r.expect_end();

  const std::size_t nf = f.face_angle.size(), ne = f.edge_jump.size(), nv = f.vertex_index.size();
  expect_length(r, f.edge_omega0, ne, "edge_omega0");
  expect_length(r, f.edge_in_tree, ne, "edge_in_tree");
  expect_length(r, f.corner_sign, 3 * nf, "corner_sign");
  expect_length(r, f.vertex_odd_cone, nv, "vertex_odd_cone");
  if (!f.face_fixed.empty()) expect_length(r, f.face_fixed, nf, "face_fixed");
  if (!f.vertex_curvature_aspect.empty()) expect_length(r, f.vertex_curvature_aspect, nv, "vertex_curvature_aspect");
  for (int k : f.edge_jump) {
    if (k < -2 || k > 2) r.fail("edge_jump outside -2..2");
  }
  for (signed char s : f.corner_sign) {
    if (s != 1 && s != -1) r.fail("corner_sign not +1 or -1");
  }
  expect_flags(r, f.edge_in_tree, "edge_in_tree");
  expect_flags(r, f.vertex_odd_cone, "vertex_odd_cone");
  expect_flags(r, f.face_fixed, "face_fixed");
  expect_vertex_list(r, f.cones, nv, "cones");
  expect_vertex_list(r, f.boundary_cones, nv, "boundary_cones");
  if (nf > 0 ? (f.seed_face < 0 || std::size_t(f.seed_face) >= nf) : f.seed_face != 0) {
    r.fail("seed_face out of range");
  }
  return f;
}

ArtifactCodec frame_field_artifact_codec() {
  ArtifactCodec c;
  c.type = kFrameFieldArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<FrameFieldArtifact>&>(a).value;
    write_frame_field_artifact_file((fs::path(dir) / kFile).string(), typed.field);
    std::vector<std::string> files{kFile};
    if (typed.debug_mesh) {
      stages::write_frame_field_obj((fs::path(dir) / kFrameFieldDebugObj).string(), *typed.debug_mesh, typed.field);
      files.push_back(kFrameFieldDebugObj);
    }
    return files;
  };
  c.load = [](const std::string& dir) {
    return make_artifact(FrameFieldArtifact{read_frame_field_artifact_file((fs::path(dir) / kFile).string()), {}});
  };
  // No write_output: a cross field is not a mesh; the runner writes the last stage that has one.
  return c;
}

}  // namespace rsp::pipeline
