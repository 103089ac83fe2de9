// Several connected components (issue #9): the loaded mesh is split into one MeshArtifact per
// component, each normalized on its own (area 1), remeshed by the stages after `load` with the
// same target density (target.faces split by area share; target.edge_length unchanged), and the
// outputs are merged. A component too small for one quad at the target size is kept as its input
// triangles or dropped (load.small_components), and reported either way.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/artifact.h"
#include "pipeline/config.h"
#include "pipeline/json_util.h"
#include "pipeline/mesh_artifact.h"

namespace rsp::pipeline {

struct ComponentPiece {
  int index = 0;                // component id (numbered by lowest face id of the loaded mesh)
  MeshArtifact artifact;        // the component alone, normalized to area 1 when the load was
  std::vector<int> vertex_ids;  // piece vertex -> vertex of the loaded mesh
  std::vector<int> face_ids;    // piece face -> face of the loaded mesh
  double area_user = 0.0;       // surface area in the user's units
  double area_share = 0.0;      // area_user / total
  double expected_quads = 0.0;  // area_user / (target edge length)^2
  bool too_small = false;       // expected_quads < 1
  TargetSpec target;            // the component's own target (faces scaled by area share)
};

// Splits the loaded mesh into its connected components (over shared edges) and derives each
// component's target from the run's target. A single-component mesh gives one piece.
std::vector<ComponentPiece> split_components(const MeshArtifact& whole, const TargetSpec& target);

// Cache key of a component's seed artifact: follows the load key and the component index.
std::string component_seed_key(const std::string& load_key, int index);

// Result of one component's run for the merge and the report.
struct ComponentOutcome {
  int index = 0;
  std::string status;           // "remeshed", "kept" (too small: input triangles), "dropped",
                                // "failed_kept" (a stage failed; input triangles kept)
  ArtifactPtr output;           // artifact of the output stage ("remeshed" only)
  Json metrics;                 // that artifact's metrics (QuadMesh), or null
};

// Writes the merged output (OBJ or PLY by extension): the quad meshes of the remeshed
// components, plus the input triangles of the kept ones (then the file is not pure quad), and
// <stem>.metrics.json with per-component metrics and totals. Returns the metrics document.
// Throws Error(internal) if the output artifacts are not QuadMesh, Error(io/bad_config) on write.
Json write_merged_output(const std::string& path, const std::vector<ComponentPiece>& pieces,
                         const std::vector<ComponentOutcome>& outcomes);

// Totals over per-component metrics documents (quad_metrics_json): counts summed, worst values
// (max distances, max angle deviation, min scaled Jacobian) and quad-weighted means.
Json total_metrics(const std::vector<Json>& per_component, int kept_triangles);

}  // namespace rsp::pipeline
