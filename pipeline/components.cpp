#include "pipeline/components.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "core/error.h"
#include "core/hash.h"
#include "core/mesh_repair.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/goals.h"
#include "pipeline/output_file.h"

namespace rsp::pipeline {
using core::Error;
using core::ErrorCode;

std::vector<ComponentPiece> split_components(const MeshArtifact& whole, const TargetSpec& target) {
  const core::Mesh& m = whole.mesh;
  int C = 0;
  const std::vector<int> comp = core::face_components(m, &C);
  std::vector<ComponentPiece> pieces(static_cast<size_t>(C));
  std::vector<int> local(static_cast<size_t>(m.num_vertices()), -1), owner(static_cast<size_t>(m.num_vertices()), -1);
  for (int c = 0; c < C; ++c) pieces[c].index = c;
  for (int f = 0; f < m.num_faces(); ++f) pieces[comp[f]].face_ids.push_back(f);
  const double s = whole.transform.scale;
  double total_user = 0.0;
  for (auto& p : pieces) {
    core::Mesh sub;
    sub.triangles.resize(static_cast<Eigen::Index>(p.face_ids.size()), 3);
    for (size_t i = 0; i < p.face_ids.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int v = m.triangles(p.face_ids[i], k);
        if (owner[v] != p.index) {
          owner[v] = p.index;
          local[v] = static_cast<int>(p.vertex_ids.size());
          p.vertex_ids.push_back(v);
        }
        sub.triangles(static_cast<Eigen::Index>(i), k) = local[v];
      }
    sub.vertices.resize(static_cast<Eigen::Index>(p.vertex_ids.size()), 3);
    for (size_t i = 0; i < p.vertex_ids.size(); ++i) sub.vertices.row(static_cast<Eigen::Index>(i)) = m.vertices.row(p.vertex_ids[i]);
    p.area_user = core::surface_area(sub) / (s * s);
    total_user += p.area_user;
    // Normalize the piece on its own when the load normalized: x_c = s_c (x_n - t_c) composed with
    // x_n = s (x_u - t) gives scale s * s_c and translation t + t_c / s (no round trip to user units).
    const bool normalized = whole.transform.scale != 1.0 || whole.transform.translation != core::Vec3::Zero();
    p.artifact.transform = whole.transform;
    if (normalized) {
      const core::NormalizeTransform tc = core::normalize_area(sub);
      p.artifact.transform.scale = s * tc.scale;
      p.artifact.transform.translation = whole.transform.translation + tc.translation / s;
    }
    p.artifact.mesh = std::move(sub);
  }
  const DerivedGoals goals = derive_goals(target, total_user);
  for (auto& p : pieces) {
    p.area_share = p.area_user / total_user;
    p.artifact.area_share = p.area_share;
    p.expected_quads = p.area_user / (goals.edge_length * goals.edge_length);
    p.too_small = p.expected_quads < 1.0;
    p.target = target;
    if (target.kind == TargetSpec::Kind::faces)
      p.target.faces = std::max<std::int64_t>(1, std::llround(p.expected_quads));
  }
  return pieces;
}

std::string component_seed_key(const std::string& load_key, int index) {
  const Json material = {{"component_seed_format", 1}, {"load", load_key}, {"component", index}};
  return core::sha256_hex(canonical_dump(material));
}

Json total_metrics(const std::vector<Json>& per, int kept_triangles) {
  long long faces = 0, target = 0, verts = 0, ii = 0, bi = 0, in_loops = 0, out_loops = 0, chi_in = 0, chi_out = 0;
  double sj_min = 1e300, ang_max = 0, haus = 0, mean_w = 0, sj_mean_w = 0, feat_len = 0, feat_cov_w = 0;
  for (const Json& m : per) {
    const long long q = m.value("num_faces", 0LL);
    faces += q;
    target += m.value("target_faces", 0LL);
    verts += m.value("num_vertices", 0LL);
    ii += m.value("interior_irregular", 0LL);
    bi += m.value("boundary_irregular", 0LL);
    in_loops += m.value("boundary_loops_input", 0LL);
    out_loops += m.value("boundary_loops_output", 0LL);
    chi_in += m.value("euler_input", 0LL);
    chi_out += m.value("euler_output", 0LL);
    sj_min = std::min(sj_min, m.value("scaled_jacobian_min", 1e300));
    const Json a = m.value("angle_deviation_deg", Json::object());
    ang_max = std::max(ang_max, a.value("max", 0.0));
    mean_w += double(q) * a.value("mean", 0.0);
    sj_mean_w += double(q) * m.value("scaled_jacobian_mean", 0.0);
    haus = std::max(haus, m.value("hausdorff", 0.0) * m.value("bbox_diagonal", 0.0));  // absolute, user units
    const double fl = m.value("feature_length", 0.0);
    feat_len += fl;
    feat_cov_w += fl * m.value("feature_coverage", 0.0);
  }
  Json t = {{"components_remeshed", per.size()},
            {"num_quads", faces},
            {"kept_triangles", kept_triangles},
            {"pure_quad", kept_triangles == 0},
            {"target_faces", target},
            {"face_count_ratio", target > 0 ? double(faces) / double(target) : 0.0},
            {"num_vertices", verts},
            {"interior_irregular", ii},
            {"boundary_irregular", bi},
            {"angle_deviation_max_deg", ang_max},
            {"angle_deviation_mean_deg", faces > 0 ? mean_w / double(faces) : 0.0},
            {"scaled_jacobian_min", per.empty() ? 0.0 : sj_min},
            {"scaled_jacobian_mean", faces > 0 ? sj_mean_w / double(faces) : 0.0},
            {"hausdorff_max_user_units", haus},
            {"feature_length", feat_len},
            {"feature_coverage", feat_len > 0 ? feat_cov_w / feat_len : 1.0},
            {"euler_input", chi_in},
            {"euler_output", chi_out},
            {"boundary_loops_input", in_loops},
            {"boundary_loops_output", out_loops}};
  return t;
}

namespace {

struct Merged {
  core::MatX3d vertices;
  std::vector<std::vector<int>> faces;
  std::vector<std::array<int, 2>> lines;
};

void write_merged_obj(const std::string& path, const Merged& m) {
  FILE* fp = std::fopen(path.c_str(), "w");
  if (!fp) throw Error(ErrorCode::io, "cannot write " + path);
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    std::fprintf(fp, "v %.17g %.17g %.17g\n", m.vertices(i, 0), m.vertices(i, 1), m.vertices(i, 2));
  for (const auto& f : m.faces) {
    std::fputc('f', fp);
    for (int v : f) std::fprintf(fp, " %d", v + 1);
    std::fputc('\n', fp);
  }
  for (const auto& e : m.lines) std::fprintf(fp, "l %d %d\n", e[0] + 1, e[1] + 1);
  if (std::fclose(fp) != 0) throw Error(ErrorCode::io, "cannot write " + path);
}

void write_merged_ply(const std::string& path, const Merged& m) {
  FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp) throw Error(ErrorCode::io, "cannot write " + path);
  std::fprintf(fp,
               "ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
               "property double z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n",
               int(m.vertices.rows()), int(m.faces.size()));
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) {
    const double xyz[3] = {m.vertices(i, 0), m.vertices(i, 1), m.vertices(i, 2)};
    std::fwrite(xyz, sizeof(double), 3, fp);  // little endian hosts (as extract/quad_mesh.cpp)
  }
  for (const auto& f : m.faces) {
    const unsigned char n = static_cast<unsigned char>(f.size());
    std::fwrite(&n, 1, 1, fp);
    for (int v : f) {
      const std::int32_t i = v;
      std::fwrite(&i, sizeof i, 1, fp);
    }
  }
  if (std::fclose(fp) != 0) throw Error(ErrorCode::io, "cannot write " + path);
}

}  // namespace

Json write_merged_output(const std::string& path, const std::vector<ComponentPiece>& pieces,
                         const std::vector<ComponentOutcome>& outcomes) {
  RSP_ASSERT(pieces.size() == outcomes.size(), "components: " << pieces.size() << " pieces, " << outcomes.size()
                                                              << " outcomes");
  std::vector<core::Vec3> X;
  Merged m;
  std::vector<Json> per;
  Json comps = Json::array();
  int kept_triangles = 0;
  for (size_t i = 0; i < pieces.size(); ++i) {
    const ComponentPiece& p = pieces[i];
    const ComponentOutcome& o = outcomes[i];
    const int base = static_cast<int>(X.size());
    Json c = {{"component", p.index},
              {"status", o.status},
              {"input_faces", p.artifact.mesh.num_faces()},
              {"input_vertices", p.artifact.mesh.num_vertices()},
              {"area", p.area_user},
              {"area_share", p.area_share},
              {"expected_quads", p.expected_quads},
              {"target", p.target.to_json()}};
    if (o.status == "remeshed") {
      const auto& ea = artifact_value<ExtractArtifact>(o.output, "extract (component output)");
      for (int v = 0; v < ea.mesh.num_vertices(); ++v) X.push_back(ea.mesh.vertices.row(v).transpose());
      for (const auto& q : ea.mesh.quads) m.faces.push_back({q[0] + base, q[1] + base, q[2] + base, q[3] + base});
      for (const auto& e : ea.mesh.feature_edges) m.lines.push_back({e[0] + base, e[1] + base});
      c["output_quads"] = ea.mesh.num_quads();
      c["output_vertices"] = ea.mesh.num_vertices();
      c["metrics"] = ea.metrics;
      per.push_back(ea.metrics);
    } else if (o.status == "kept" || o.status == "failed_kept") {
      const core::Mesh& t = p.artifact.mesh;
      for (int v = 0; v < t.num_vertices(); ++v) X.push_back(p.artifact.transform.to_user(t.vertices.row(v).transpose()));
      for (int f = 0; f < t.num_faces(); ++f)
        m.faces.push_back({t.triangles(f, 0) + base, t.triangles(f, 1) + base, t.triangles(f, 2) + base});
      kept_triangles += t.num_faces();
      c["output_triangles"] = t.num_faces();
    }
    comps.push_back(c);
  }
  m.vertices.resize(static_cast<Eigen::Index>(X.size()), 3);
  for (size_t i = 0; i < X.size(); ++i) m.vertices.row(static_cast<Eigen::Index>(i)) = X[i].transpose();
  Json metrics = {{"components", comps}, {"total", total_metrics(per, kept_triangles)}};
  write_output_file(path, [&](const std::string& tmp, const std::string& ext) {
    if (ext == ".obj")
      write_merged_obj(tmp, m);
    else
      write_merged_ply(tmp, m);
  });
  write_text_file_atomic(metrics_path_for(path), metrics.dump(2) + "\n");
  return metrics;
}

}  // namespace rsp::pipeline
