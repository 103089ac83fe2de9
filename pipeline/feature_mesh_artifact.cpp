#include "pipeline/feature_mesh_artifact.h"

#include <filesystem>
#include <vector>

#include "pipeline/binary_io.h"
#include "pipeline/mesh_artifact.h"
#include "stages/features/features.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'F', 'E', 'A', 'T', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr const char* kFile = "feature_mesh.bin";

void put_flags(ByteWriter& w, const std::vector<char>& v) { w.put_vector<std::uint8_t>(v); }

std::vector<char> get_flags(ByteReader& r, const char* field, std::size_t expected) {
  auto v = r.get_vector<std::uint8_t, char>(field);
  if (v.size() != expected) r.fail(std::string(field) + " has the wrong length");
  for (char c : v) {
    if (c != 0 && c != 1) r.fail(std::string(field) + " holds a value other than 0 or 1");
  }
  return v;
}

}  // namespace

void write_feature_mesh_artifact_file(const std::string& path, const FeatureMeshArtifact& a) {
  const stages::FeatureMesh& fm = a.features;
  ByteWriter w;
  w.put_header(kMagic, kFormat);
  for (int k = 0; k < 3; ++k) w.put(double(a.transform.translation[k]));
  w.put(double(a.transform.scale));
  w.put(std::int64_t(fm.mesh.vertices.rows()));
  for (Eigen::Index i = 0; i < fm.mesh.vertices.rows(); ++i)
    for (int k = 0; k < 3; ++k) w.put(double(fm.mesh.vertices(i, k)));
  w.put(std::int64_t(fm.mesh.triangles.rows()));
  for (Eigen::Index i = 0; i < fm.mesh.triangles.rows(); ++i)
    for (int k = 0; k < 3; ++k) w.put(std::int32_t(fm.mesh.triangles(i, k)));
  put_flags(w, fm.edge_constrained);
  put_flags(w, fm.edge_boundary);
  w.put_vector<std::int32_t>(fm.edge_curve);
  w.put_vector<std::int32_t>(fm.feature_corners);
  w.put(std::int32_t(fm.num_curves));
  w.put(std::int32_t(fm.num_input_vertices));
  w.write_file(path);
}

FeatureMeshArtifact read_feature_mesh_artifact_file(const std::string& path) {
  ByteReader r(path, "feature mesh artifact");
  r.expect_header(kMagic, kFormat);
  FeatureMeshArtifact a;
  stages::FeatureMesh& fm = a.features;
  for (int k = 0; k < 3; ++k) a.transform.translation[k] = r.get<double>("translation");
  a.transform.scale = r.get<double>("scale");
  const auto nv = r.get<std::int64_t>("vertex count");
  if (nv < 0 || nv > (1LL << 31)) r.fail("bad vertex count");
  fm.mesh.vertices.resize(nv, 3);
  for (std::int64_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) fm.mesh.vertices(i, k) = r.get<double>("vertex positions");
  const auto nf = r.get<std::int64_t>("face count");
  if (nf < 0 || nf > (1LL << 31)) r.fail("bad face count");
  fm.mesh.triangles.resize(nf, 3);
  for (std::int64_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      const auto v = r.get<std::int32_t>("triangles");
      if (v < 0 || v >= nv) r.fail("vertex id out of range");
      fm.mesh.triangles(i, k) = v;
    }
  }
  fm.edge_constrained = r.get_vector<std::uint8_t, char>("edge_constrained");
  for (char c : fm.edge_constrained) {
    if (c != 0 && c != 1) r.fail("edge_constrained holds a value other than 0 or 1");
  }
  const std::size_t ne = fm.edge_constrained.size();
  fm.edge_boundary = get_flags(r, "edge_boundary", ne);
  fm.edge_curve = r.get_vector<std::int32_t, int>("edge_curve");
  if (fm.edge_curve.size() != ne) r.fail("edge_curve has the wrong length");
  fm.feature_corners = r.get_vector<std::int32_t, int>("feature_corners");
  fm.num_curves = r.get<std::int32_t>("num_curves");
  fm.num_input_vertices = r.get<std::int32_t>("num_input_vertices");
  r.expect_end();
  if (fm.num_curves < 0) r.fail("negative curve count");
  for (int c : fm.edge_curve) {
    if (c < -1 || c >= fm.num_curves) r.fail("edge curve id out of range");
  }
  for (int v : fm.feature_corners) {
    if (v < 0 || v >= nv) r.fail("feature corner out of range");
  }
  if (fm.num_input_vertices < 0 || fm.num_input_vertices > nv) r.fail("num_input_vertices out of range");
  return a;
}

stages::FeatureMesh feature_mesh_in_user_units(const FeatureMeshArtifact& a) {
  stages::FeatureMesh user = a.features;
  for (int i = 0; i < user.mesh.num_vertices(); ++i) {
    core::Vec3 x = a.features.mesh.vertices.row(i).transpose();
    user.mesh.vertices.row(i) = a.transform.to_user(x).transpose();
  }
  return user;
}

ArtifactCodec feature_mesh_artifact_codec() {
  ArtifactCodec c;
  c.type = kFeatureMeshArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<FeatureMeshArtifact>&>(a).value;
    write_feature_mesh_artifact_file((fs::path(dir) / kFile).string(), typed);
    std::vector<std::string> files{kFile};
    if (typed.write_debug_obj) {
      stages::write_feature_obj((fs::path(dir) / kFeaturesDebugObj).string(), feature_mesh_in_user_units(typed));
      files.push_back(kFeaturesDebugObj);
    }
    return files;
  };
  c.load = [](const std::string& dir) {
    return make_artifact(read_feature_mesh_artifact_file((fs::path(dir) / kFile).string()));
  };
  c.write_output = [](const Artifact& a, const std::string& path) {
    const auto& typed = dynamic_cast<const ArtifactOf<FeatureMeshArtifact>&>(a).value;
    write_mesh_in_user_units(path, MeshArtifact{typed.features.mesh, typed.transform});
  };
  return c;
}

}  // namespace rsp::pipeline
