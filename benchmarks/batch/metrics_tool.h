// `rsp-bench metrics`: our quality metrics (extract/quad_metrics.h) for any quad mesh against its
// input triangle mesh, so peers are measured by the same code as rsp-remesh.
#pragma once
#include <string>

#include "benchmarks/batch/polygon_obj.h"
#include "pipeline/json_util.h"

namespace rsp::pipeline::bench {

// The metrics.json object of rsp-remesh (pipeline::quad_metrics_json) plus, for meshes that are
// not pure quads, "non_quad_faces" and "polygon_faces". Quads give the angle, Jacobian and
// irregular-vertex statistics; the distances use every face (a triangle is passed as a quad with a
// repeated vertex; n-gons are fanned), so holes left by excluded faces do not shrink Hausdorff.
// num_faces counts all faces; quad_fraction = quads / faces.
Json polygon_mesh_metrics(const PolygonMesh& quads, const core::Mesh& input, int target_faces);

// Reads both files (input: any format of core::read_mesh) and returns polygon_mesh_metrics.
Json metrics_for_files(const std::string& input_path, const std::string& quad_obj_path, int target_faces);

}  // namespace rsp::pipeline::bench
