// The run report written next to the output: <output stem>.report.json, rewritten after every stage
// ("status": "running"), and at the end with "status": "ok" and the
// stage records, or "status": "failed" with the failing stage, error code and message and the records of
// the stages that finished before it (so a failed run still says what features, cones, iterations it saw).
#pragma once
#include <string>
#include <vector>

#include "pipeline/config.h"
#include "pipeline/runner.h"

namespace rsp::pipeline {

std::string report_path_for(const std::string& output);  // out/x.obj -> out/x.report.json
Json success_report(const Config& config, const RunResult& result);
// While the pipeline runs: "status": "running" with the records of the stages finished so far.
Json running_report(const Config& config, const std::vector<StageRecord>& finished);
Json failure_report(const std::string& stage, core::ErrorCode code, const std::string& message,
                    const std::vector<StageRecord>& finished = {});
// Best effort: returns false (and logs at debug level) if the report cannot be written.
bool write_report(const std::string& path, const Json& report);

}  // namespace rsp::pipeline
