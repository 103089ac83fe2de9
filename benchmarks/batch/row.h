// One result row of a benchmark run: one model through one tool (rsp-remesh or a peer), built
// from the subprocess result and the files the tool wrote (report.json, metrics.json).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "benchmarks/batch/subprocess.h"
#include "pipeline/json_util.h"

namespace rsp::pipeline::bench {

constexpr const char* kOurs = "rsp-remesh";

struct Row {
  std::string model, tool;
  std::string status = "failed";  // ok, failed, timeout, crashed, skipped
  std::string stage;              // failing stage (rsp-remesh's report.json, or "peer" / "metrics")
  std::string error;              // error code name (stage_failed, bad_input_data, ...) or "timeout"
  std::string message;
  int exit_code = -1;
  int target_faces = 0;
  Json metrics = Json::object();  // metrics.json (rsp-remesh) or rsp-bench metrics (peers)
  bool valid_quad_mesh = false;   // output re-read and checked (extract::check_polygon_mesh)
  std::string mesh_check;         // its summary line
  std::vector<std::pair<std::string, double>> stage_seconds;  // report.json order
  int cached_stages = 0;          // stages read from the cache (their times are load times)
  // A few numbers from the stage summaries of report.json (rsp-remesh rows): rsp_iterations,
  // rsp_max_residual, integrate_flips, quantize_flips_before, expected_quads, scale_steps.
  Json stage_facts = Json::object();
  double wall_seconds = 0.0, cpu_seconds = 0.0, peak_rss_mb = 0.0;
  std::string output_path;

  bool ok() const { return status == "ok"; }
  // Metric accessors (NaN when absent).
  double num(const char* key) const;
  double angle(const char* key) const;  // angle_deviation_deg.<key>: median, mean, p95, max
  double fact(const char* key) const;   // stage_facts.<key> (NaN when absent)
  int faces() const;
  int irregular() const;                // interior + boundary irregular vertices
  Json to_json() const;
  static Row from_json(const Json& j);  // inverse of to_json (rsp-bench merge)
};

// Row of an rsp-remesh run whose files are OUT.report.json / OUT.metrics.json beside `output`.
Row rsp_row(const std::string& model, int target_faces, const ProcessResult& p, double time_limit,
            const std::string& output, const std::string& log_path);
// Row of a peer run: metrics computed here (rsp-bench metrics) from `output` against `input`.
Row peer_row(const std::string& model, const std::string& tool, int target_faces, const ProcessResult& p,
             double time_limit, const std::string& input, const std::string& output,
             const std::string& log_path);
Row skipped_row(const std::string& model, const std::string& tool, const std::string& note);

// Re-reads an output OBJ and fills valid_quad_mesh / mesh_check. Also invalid: a mesh whose
// two-sided Hausdorff distance to the input (row.metrics "hausdorff", a fraction of the input's
// bounding-box diagonal) is not finite or above kMaxHausdorffFraction.
constexpr double kMaxHausdorffFraction = 0.5;
void check_output_mesh(Row& row);

// Parses a JSON file; false (out untouched) if it is missing or malformed.
bool read_json_file(const std::string& path, Json& out);

// Last non-empty lines of a log file (for failure messages), joined by " | ".
std::string log_tail(const std::string& path, int lines);

}  // namespace rsp::pipeline::bench
