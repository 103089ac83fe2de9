// The rsp-remesh command line: argument parsing and the run driver used by main.cpp.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "pipeline/config.h"
#include "pipeline/runner.h"

namespace rsp::pipeline {

struct CliArgs {
  std::optional<std::string> config_path;  // positional CONFIG.json
  ConfigOverrides overrides;               // --input, --output, --set, --cache-dir, --no-cache
  RunOptions run;                          // --force, --until
  bool help = false, version = false, print_config = false, config_reference = false;
  bool default_config = false;
  int verbosity = 1;                       // 0 quiet, 1 info, 2 debug
};

// Throws Error(usage) for unknown flags (with a suggestion), missing values, extra positionals.
CliArgs parse_cli_args(const std::vector<std::string>& args);

std::string cli_usage();
std::string version_string();  // "rsp-remesh 0.1.0"

// Runs rsp-remesh; returns the exit status. Errors are reported on stderr (never thrown).
int run_cli(const std::vector<std::string>& args);

}  // namespace rsp::pipeline
