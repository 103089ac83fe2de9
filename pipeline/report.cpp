#include "pipeline/report.h"

#include <filesystem>

#include "core/log.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;

std::string report_path_for(const std::string& output) {
  fs::path p(output);
  return (p.parent_path() / (p.stem().string() + ".report.json")).string();
}

namespace {
Json stage_records_json(const std::vector<StageRecord>& records) {
  Json stages = Json::array();
  for (const auto& r : records) {
    Json s = {{"stage", r.stage}, {"key", r.key}, {"cached", r.cached}, {"seconds", r.seconds},
              {"summary", r.summary}};
    if (r.failed_attempt_seconds > 0.0) s["failed_attempt_seconds"] = r.failed_attempt_seconds;
    if (!r.note.empty()) s["note"] = r.note;
    stages.push_back(s);
  }
  return stages;
}

// The records of the whole mesh (per-component runs are summarized elsewhere).
std::vector<StageRecord> whole_mesh_records(const std::vector<StageRecord>& records) {
  std::vector<StageRecord> out;
  for (const auto& r : records)
    if (r.component < 0) out.push_back(r);
  return out;
}
}  // namespace

Json success_report(const Config& config, const RunResult& result) {
  Json stages = stage_records_json(result.stages);
  Json j = {{"status", "ok"}, {"last_stage", result.last_stage}, {"stages", stages},
            {"config", config.to_json()}};
  if (!result.components.empty()) {  // several connected components (pipeline/components.h)
    Json comps = Json::array();
    for (const auto& c : result.components) {
      Json cs = Json::array();
      for (const auto& r : c.stages) {
        cs.push_back({{"stage", r.stage}, {"key", r.key}, {"cached", r.cached}, {"seconds", r.seconds},
                      {"summary", r.summary}});
        if (r.failed_attempt_seconds > 0.0) cs.back()["failed_attempt_seconds"] = r.failed_attempt_seconds;
      }
      Json one = {{"component", c.index},
                       {"status", c.status},
                       {"faces", c.faces},
                       {"area", c.area},
                       {"area_share", c.area_share},
                       {"expected_quads", c.expected_quads},
                       {"target", c.target},
                       {"stages", cs}};
      if (!c.error.is_null()) one["error"] = c.error;
      comps.push_back(one);
    }
    j["components"] = comps;
    if (result.merged_metrics.is_object()) j["total"] = result.merged_metrics.value("total", Json::object());
  }
  if (result.output_written) {
    j["output"] = result.output_path;
    j["output_stage"] = result.output_stage;
  }
  return j;
}

Json running_report(const Config& config, const std::vector<StageRecord>& finished) {
  const std::vector<StageRecord> whole_mesh = whole_mesh_records(finished);
  return {{"status", "running"},
          {"last_stage", whole_mesh.empty() ? std::string() : whole_mesh.back().stage},
          {"stages", stage_records_json(whole_mesh)},
          {"config", config.to_json()}};
}

Json failure_report(const std::string& stage, core::ErrorCode code, const std::string& message,
                    const std::vector<StageRecord>& finished) {
  Json j = {{"status", "failed"},
            {"stage", stage},
            {"error", core::error_code_name(code)},
            {"exit_code", core::exit_status(code)},
            {"message", message}};
  j["stages"] = stage_records_json(whole_mesh_records(finished));  // components: in the failure message
  return j;
}

bool write_report(const std::string& path, const Json& report) {
  try {
    std::error_code ec;
    fs::path parent = fs::path(path).parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    write_text_file_atomic(path, report.dump(2) + "\n");
    return true;
  } catch (const std::exception& e) {
    core::log_debug(std::string("could not write report ") + path + ": " + e.what());
    return false;
  }
}

}  // namespace rsp::pipeline
