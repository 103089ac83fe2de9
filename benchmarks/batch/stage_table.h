// `rsp-bench stages RUN_DIR`: what each stage of rsp-remesh did on every model of a `run` (issue 8's
// table): features kept / dropped, cones, Newton iterations, max|G| and the globalization used, flips
// before / after integrate's reweighting and quantize's untangler, quads, and each stage's time. Read
// from RUN_DIR/models/<model>/rsp-remesh/{row.json, out.report.json}; a failed or killed run's report
// holds the stages it finished (pipeline/report.h).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "pipeline/json_util.h"

namespace rsp::pipeline::bench {

struct StageTableRow {
  std::string model;
  std::string status;   // row.json: ok, failed, timeout, crashed (or "no row")
  std::string stage;    // failing stage, or the stage that was running when the run was killed
  std::string message;  // failure message
  Json summaries = Json::object();                            // stage name -> its summary
  std::vector<std::pair<std::string, double>> stage_seconds;  // finished stages, pipeline order
  double wall_seconds = 0.0;
};

// Rows of every model directory under RUN_DIR/models (sorted by name). Throws Error(missing_input)
// if RUN_DIR/models does not exist.
std::vector<StageTableRow> read_stage_table(const std::string& run_dir);
std::string stage_table_markdown(const std::vector<StageTableRow>& rows);

}  // namespace rsp::pipeline::bench
