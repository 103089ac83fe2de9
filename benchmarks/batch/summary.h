// Aggregates over a benchmark run and its summary files (issue 7): Markdown, CSV, JSON.
#pragma once
#include <string>
#include <vector>

#include "benchmarks/batch/row.h"

namespace rsp::pipeline::bench {

struct ToolAggregate {
  std::string tool;
  int models = 0, ok = 0, skipped = 0;
  double success_rate = 0.0;       // ok / (models - skipped)
  double mean_of_medians = 0.0, mean_of_means = 0.0, mean_of_p95 = 0.0;  // over ok rows, degrees
  double worst_max = 0.0;          // max over ok rows of the per-mesh max deviation
  std::string worst_max_model;
  double worst_mean = 0.0;
  std::string worst_mean_model;
  double mean_face_ratio = 0.0;    // faces / target
  double mean_irregular = 0.0;
  double mean_scaled_jacobian_min = 0.0, worst_scaled_jacobian_min = 1.0;
  double mean_hausdorff = 0.0, worst_hausdorff = 0.0;
  double total_wall_seconds = 0.0, max_peak_rss_mb = 0.0;
};

// Peer mean deviation / ours on the models where both succeeded.
struct PeerRatio {
  std::string peer;
  int common_models = 0;
  double ratio_of_mean_of_means = 0.0;  // mean over common models (peer) / same (ours)
  double geometric_mean_ratio = 0.0;    // geometric mean of the per-model ratios
};

struct Summary {
  std::vector<std::string> models;  // manifest order
  std::vector<std::string> tools;   // rsp-remesh first, then peers
  std::vector<Row> rows;
  std::vector<ToolAggregate> aggregates;
  std::vector<PeerRatio> ratios;
  std::vector<std::string> notes;   // skipped peers, ...
  const Row* find(const std::string& model, const std::string& tool) const;
};

ToolAggregate aggregate_tool(const std::vector<Row>& rows, const std::string& tool);
// Ratio of peer to ours (NaN unless both ok and ours has a positive mean).
double mean_deviation_ratio(const Row* peer, const Row* ours);
PeerRatio peer_ratio(const Summary& s, const std::string& peer);
// Fills aggregates and ratios from rows / models / tools.
void finalize(Summary& s);

std::string summary_markdown(const Summary& s, const std::string& title);
std::string summary_csv(const Summary& s);
Json summary_json(const Summary& s);
// Rows, models, tools and notes of several summary.json files (in order; a model repeated in a
// later file replaces the earlier rows of that model), aggregated again.
Summary merge_summaries(const std::vector<Json>& summaries);

// Writes summary.md, summary.csv and summary.json into dir. Throws Error(io).
void write_summary_files(const Summary& s, const std::string& dir, const std::string& title,
                         const Json& extra = Json::object());

}  // namespace rsp::pipeline::bench
