// Quality gate (issue 7): thresholds per model on rsp-remesh's rows; the gate fails when a listed
// model did not succeed, is not a valid pure quad mesh, changed its Euler characteristic, or has a
// corner-angle statistic above its threshold.
// Thresholds file (JSON): {"models": {"NAME": {"median": x, "mean": y, "p95": z, "max": w,
//   "hausdorff": h, "max_rsp_iterations": n, "max_integrate_flips": n, "min_quads": n, "max_quads": n,
//   "min_scaled_jacobian": s}, ...}, ...other keys ignored (documentation)}; every key is optional.
// The counts come from the stage summaries of the run's report.json (Row::stage_facts).
#pragma once
#include <string>
#include <vector>

#include "benchmarks/batch/summary.h"

namespace rsp::pipeline::bench {

struct ModelThresholds {
  std::string model;
  double median = -1, mean = -1, p95 = -1, max = -1, hausdorff = -1;  // < 0: not checked
  double max_rsp_iterations = -1, max_integrate_flips = -1, min_quads = -1, max_quads = -1;  // < 0: not checked
  double min_scaled_jacobian = -2;  // < -1: not checked (a scaled Jacobian is in [-1, 1])
};

struct GateResult {
  bool passed = false;
  std::vector<std::string> failures;  // one line each: model and reason
  int checked_models = 0;
  Json to_json() const;
};

// Throws core::Error(bad_config) naming the key for a malformed file.
std::vector<ModelThresholds> parse_gate_thresholds(const Json& j, const std::string& source);
std::vector<ModelThresholds> read_gate_thresholds(const std::string& path);

GateResult evaluate_gate(const Summary& s, const std::vector<ModelThresholds>& thresholds);

}  // namespace rsp::pipeline::bench
