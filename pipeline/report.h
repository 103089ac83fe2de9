// The run report written next to the output: <output stem>.report.json, with "status": "ok" and the
// stage records, or "status": "failed" with the failing stage, error code and message.
#pragma once
#include <string>

#include "pipeline/config.h"
#include "pipeline/runner.h"

namespace rsp::pipeline {

std::string report_path_for(const std::string& output);  // out/x.obj -> out/x.report.json
Json success_report(const Config& config, const RunResult& result);
Json failure_report(const std::string& stage, core::ErrorCode code, const std::string& message);
// Best effort: returns false (and logs at debug level) if the report cannot be written.
bool write_report(const std::string& path, const Json& report);

}  // namespace rsp::pipeline
