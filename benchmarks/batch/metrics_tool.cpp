#include "benchmarks/batch/metrics_tool.h"

#include "core/mesh_io.h"
#include "extract/quad_metrics.h"
#include "pipeline/extract_artifact.h"

namespace rsp::pipeline::bench {

Json polygon_mesh_metrics(const PolygonMesh& poly, const core::Mesh& input, int target_faces) {
  extract::QuadMesh quads_only, all_faces;
  quads_only.vertices = poly.vertices;
  all_faces.vertices = poly.vertices;
  int non_quads = 0;
  for (const auto& f : poly.faces) {
    if (f.size() == 4) {
      quads_only.quads.push_back({f[0], f[1], f[2], f[3]});
      all_faces.quads.push_back({f[0], f[1], f[2], f[3]});
      continue;
    }
    ++non_quads;
    // Fan into quads (0, i, i+1, i+2) and a last triangle as (0, i, i+1, i+1).
    size_t i = 1;
    for (; i + 2 < f.size(); i += 2) all_faces.quads.push_back({f[0], f[i], f[i + 1], f[i + 2]});
    if (i + 1 < f.size()) all_faces.quads.push_back({f[0], f[i], f[i + 1], f[i + 1]});
  }
  extract::MetricsOptions opt;
  opt.target_faces = target_faces;
  const extract::QuadMetrics q = extract::compute_quad_metrics(quads_only, input, {}, opt);
  Json j = quad_metrics_json(q);
  if (non_quads > 0) {
    const extract::QuadMetrics d = extract::compute_quad_metrics(all_faces, input, {}, opt);
    j["hausdorff"] = d.hausdorff;
    j["hausdorff_quad_to_input"] = d.hausdorff_quad_to_input;
    j["hausdorff_input_to_quad"] = d.hausdorff_input_to_quad;
    j["mean_distance"] = d.mean_distance;
  }
  const int total = static_cast<int>(poly.faces.size());
  j["num_faces"] = total;
  j["face_count_ratio"] = target_faces > 0 ? static_cast<double>(total) / target_faces : 0.0;
  j["quad_fraction"] = total > 0 ? q.quad_fraction * q.num_faces / total : 0.0;
  j["non_quad_faces"] = non_quads;
  j["measured_by"] = "rsp-bench metrics (extract/quad_metrics, no input features)";
  return j;
}

Json metrics_for_files(const std::string& input_path, const std::string& quad_obj_path, int target_faces) {
  const core::Mesh input = core::read_mesh(input_path);
  const PolygonMesh poly = read_polygon_obj(quad_obj_path);
  return polygon_mesh_metrics(poly, input, target_faces);
}

}  // namespace rsp::pipeline::bench
