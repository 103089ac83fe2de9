#include "pipeline/cli.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/log.h"
#include "pipeline/config_reference.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/goals.h"
#include "pipeline/product.h"
#include "pipeline/report.h"
#include "pipeline/suggest.h"

#ifndef RSP_VERSION
#define RSP_VERSION "0.0.0"
#endif

namespace rsp::pipeline {
using core::Error;
using core::ErrorCode;

namespace {

const std::vector<std::string> kFlags = {
    "--help", "--version", "--input", "--output", "--set", "--cache-dir", "--no-cache", "--force",
    "--until", "--print-config", "--default-config", "--config-reference", "--quiet", "--verbose"};

std::string format_value(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

void print_parameters(const Config& cfg) {
  using core::log_info;
  log_info(version_string());
  log_info("config    " + cfg.source);
  log_info("input     " + cfg.input);
  log_info("output    " + (cfg.output.empty() ? std::string("(none)") : cfg.output));
  log_info("target    " + (cfg.target.kind == TargetSpec::Kind::faces
                              ? std::to_string(cfg.target.faces) + " quads"
                              : "edge length " + Json(cfg.target.edge_length).dump()));
  log_info("cache     " + cfg.cache.dir + (cfg.cache.enabled ? "" : " (disabled)"));
  for (auto it = cfg.stages.begin(); it != cfg.stages.end(); ++it) {
    std::string line = "stages." + it.key() + ":";
    for (auto o = it.value().begin(); o != it.value().end(); ++o) line += " " + o.key() + "=" + format_value(o.value());
    log_info(line);
  }
}

std::string summary_text(const std::string& stage, const Json& s) {
  if (stage == "load" && s.contains("faces")) {
    std::ostringstream os;
    os << s.value("vertices", 0) << " vertices, " << s.value("faces", 0) << " triangles, genus "
       << s.value("genus", 0) << ", " << s.value("components", 0) << " component(s), "
       << s.value("boundary_loops", 0) << " boundary loop(s)";
    return os.str();
  }
  return "";
}

void print_stage(const StageRecord& r, const StageDef* def) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%-12s %9.3f s  %s", r.stage.c_str(), r.seconds, r.cached ? "(cached)" : "(computed)");
  std::string line = buf;
  if (r.failed_attempt_seconds > 0.0) {  // rsp.retry_with_sliver_flips: the failed first attempt's time
    std::snprintf(buf, sizeof buf, " (+%.3f s in the failed first attempt)", r.failed_attempt_seconds);
    line += buf;
  }
  if (r.component >= 0)  // one connected component's run (pipeline/components.h)
    line = "[component " + std::to_string(r.component) + "/" + std::to_string(r.num_components) + "] " + line;
  std::string extra = summary_text(r.stage, r.summary);
  if (extra.empty() && def && def->describe) extra = def->describe(r.summary);
  if (!extra.empty()) line += "  " + extra;
  core::log_info(line);
  if (!r.note.empty()) core::log_info("             note: " + r.note);
  // Debug files a stage stored in its cache entry (e.g. features.obj with the curves as l lines).
  auto debug = r.summary.find("debug_obj");
  if (debug != r.summary.end() && debug->is_string() && !r.cache_dir.empty()) {
    core::log_info("             debug OBJ: " + r.cache_dir + "/" + debug->get<std::string>());
  }
}

}  // namespace

std::string version_string() { return std::string("rsp-remesh ") + RSP_VERSION; }

std::string cli_usage() {
  return "usage: rsp-remesh CONFIG.json [flags]\n"
         "       rsp-remesh --input MESH --output OUT.obj [flags]   (built-in default config)\n"
         "\n"
         "Quad remeshing by Rectangular Surface Parameterization. Runs the stages of the pipeline\n"
         "with an on-disk artifact cache, then writes the result to the configured output.\n"
         "\n"
         "flags:\n"
         "  --input PATH          input mesh (OBJ, OFF, PLY, STL); overrides the config's \"input\"\n"
         "  --output PATH         output mesh (.obj or .ply); overrides the config's \"output\"\n"
         "  --set KEY=VALUE       override one config value, e.g. --set stages.load.normalize=false\n"
         "                        or --set target.faces=2000 (repeatable)\n"
         "  --cache-dir DIR       artifact cache directory (default: cache.dir of the config)\n"
         "  --no-cache            neither read nor write cached artifacts\n"
         "  --force STAGE         recompute STAGE even if cached (repeatable; 'all' for every stage)\n"
         "  --until STAGE         stop after STAGE (the output file is written only by a full run)\n"
         "  --print-config        print the fully resolved config as JSON and exit\n"
         "  --default-config      print the built-in default config (configs/default.json) and exit\n"
         "  --config-reference    print the configuration reference (Markdown) and exit\n"
         "  -q, --quiet           only warnings and errors on stderr\n"
         "  -v, --verbose         debug logging\n"
         "  -h, --help            this help\n"
         "  --version             print the version\n"
         "\n"
         "exit status: 0 ok, 1 a stage failed, 64 usage, 65 bad input data, 66 missing input,\n"
         "             70 internal error, 74 I/O error, 78 bad config\n";
}

CliArgs parse_cli_args(const std::vector<std::string>& args) {
  CliArgs a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string arg = args[i];
    std::optional<std::string> inline_value;
    if (arg.rfind("--", 0) == 0) {
      auto eq = arg.find('=');
      if (eq != std::string::npos) {
        inline_value = arg.substr(eq + 1);
        arg = arg.substr(0, eq);
      }
    }
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= args.size()) throw Error(ErrorCode::usage, arg + " needs a value");
      return args[++i];
    };
    auto no_value = [&] {
      if (inline_value) throw Error(ErrorCode::usage, arg + " takes no value");
    };
    if (arg == "-h" || arg == "--help") { no_value(); a.help = true; }
    else if (arg == "--version") { no_value(); a.version = true; }
    else if (arg == "--input") a.overrides.input = value();
    else if (arg == "--output") a.overrides.output = value();
    else if (arg == "--set") a.overrides.set.push_back(value());
    else if (arg == "--cache-dir") a.overrides.cache_dir = value();
    else if (arg == "--no-cache") { no_value(); a.overrides.no_cache = true; }
    else if (arg == "--force") a.run.force.push_back(value());
    else if (arg == "--until") a.run.until = value();
    else if (arg == "--print-config") { no_value(); a.print_config = true; }
    else if (arg == "--config-reference") { no_value(); a.config_reference = true; }
    else if (arg == "--default-config") { no_value(); a.default_config = true; }
    else if (arg == "-q" || arg == "--quiet") { no_value(); a.verbosity = 0; }
    else if (arg == "-v" || arg == "--verbose") { no_value(); a.verbosity = 2; }
    else if (!arg.empty() && arg[0] == '-' && arg != "-") {
      std::string msg = "unknown option " + arg;
      std::string best = closest_match(arg, kFlags);
      if (!best.empty()) msg += " (did you mean " + best + "?)";
      throw Error(ErrorCode::usage, msg);
    } else {
      if (a.config_path) {
        throw Error(ErrorCode::usage, "more than one config file given: " + *a.config_path + " and " + arg);
      }
      a.config_path = arg;
    }
  }
  for (const auto& e : {a.overrides.input, a.overrides.output, a.overrides.cache_dir}) {
    if (e && e->empty()) throw Error(ErrorCode::usage, "empty path argument");
  }
  return a;
}

int run_cli(const std::vector<std::string>& args) {
  std::string failed_stage;
  std::string output_for_report;
  std::vector<StageRecord> finished;  // for the failure report
  try {
    CliArgs a = parse_cli_args(args);
    core::set_log_level(static_cast<core::LogLevel>(a.verbosity));
    if (a.help) {
      std::cout << cli_usage();
      return 0;
    }
    if (a.version) {
      std::cout << version_string() << "\n";
      return 0;
    }
    StageRegistry registry = product_registry();
    validate_run_options(registry, a.run);
    if (a.config_reference) {
      std::cout << config_reference_markdown(registry);
      return 0;
    }
    if (a.default_config) {
      std::cout << builtin_default_json(registry).dump(2) << "\n";
      return 0;
    }
    if (!a.config_path && !a.overrides.input && !a.print_config) {
      throw Error(ErrorCode::usage, "no config file and no --input given (see rsp-remesh --help)");
    }
    Config cfg = a.config_path ? load_config(*a.config_path, registry, a.overrides)
                               : builtin_default_config(registry, a.overrides);
    if (a.print_config) {
      std::cout << cfg.to_json().dump(2) << "\n";
      return 0;
    }
    if (cfg.input.empty()) {
      throw Error(a.config_path ? ErrorCode::bad_config : ErrorCode::usage,
                  (a.config_path ? *a.config_path + ": " : std::string()) +
                      "no input mesh: set \"input\" in the config or pass --input");
    }
    if (cfg.output.empty()) {
      throw Error(a.config_path ? ErrorCode::bad_config : ErrorCode::usage,
                  (a.config_path ? *a.config_path + ": " : std::string()) +
                      "no output: set \"output\" in the config or pass --output");
    }
    output_for_report = cfg.output;
    print_parameters(cfg);

    const std::string report = report_path_for(cfg.output);
    RunResult result = run_pipeline(cfg, registry, a.run, [&](const StageRecord& r) {
      // A retry (rsp.retry_with_sliver_flips) runs stages again: its record replaces the first one.
      auto same = std::find_if(finished.begin(), finished.end(), [&](const StageRecord& f) {
        return f.stage == r.stage && f.component == r.component;
      });
      if (same != finished.end()) {
        *same = r;
      } else {
        finished.push_back(r);
      }
      // A run that is killed (time limit) still leaves a report of the stages it finished.
      if (r.component < 0) write_report(report, running_report(cfg, finished));
      print_stage(r, registry.find_stage(r.stage));
      if (r.stage == "load" && r.summary.contains("surface_area")) {
        double area = r.summary["surface_area"].get<double>();
        if (area > 0) core::log_info("goals     " + describe_goals(derive_goals(cfg.target, area)));
        for (const auto& w : r.summary.value("warnings", Json::array())) {
          if (r.cached) core::log_warn("load: " + w.get<std::string>());
        }
        const int comps = r.summary.value("components", 1);
        if (comps > 1 && a.run.until != "load")
          core::log_info("components " + std::to_string(comps) +
                         ": each is remeshed on its own with the same target density (target.faces split by area)");
      }
    });
    if (result.output_written) {
      Json report_json = success_report(cfg, result);
      const bool has_metrics = result.output_stage == "extract";  // extract writes <stem>.metrics.json
      if (has_metrics) report_json["metrics"] = metrics_path_for(result.output_path);
      write_report(report, report_json);
      core::log_info("output    written to " + result.output_path + " (mesh of stage " + result.output_stage + ")");
      if (has_metrics) core::log_info("metrics   " + metrics_path_for(result.output_path));
      if (!result.components.empty()) {
        int remeshed = 0, kept = 0, dropped = 0, failed = 0;
        for (const auto& c : result.components) {
          remeshed += c.status == "remeshed";
          kept += c.status == "kept";
          dropped += c.status == "dropped";
          failed += c.status == "failed_kept";
        }
        const Json total = result.merged_metrics.value("total", Json::object());
        core::log_info("components " + std::to_string(result.components.size()) + ": " + std::to_string(remeshed) +
                       " remeshed, " + std::to_string(kept) + " kept as triangles (too small), " +
                       std::to_string(dropped) + " dropped (too small), " + std::to_string(failed) +
                       " failed and kept as triangles; " +
                       std::to_string(total.value("num_quads", 0LL)) + " quads, " +
                       std::to_string(total.value("kept_triangles", 0LL)) + " triangles" +
                       (total.value("pure_quad", true) ? " (pure quad)" : " (not pure quad)"));
      }
      core::log_info("report    " + report);
    } else {
      write_report(report, success_report(cfg, result));
      core::log_info("stopped after " + result.last_stage + " (--until); no output written");
      const StageRecord& last = result.stages.back();
      if (!last.cache_dir.empty()) core::log_info("artifact  " + last.cache_dir);
    }
    return 0;
  } catch (const StageError& e) {
    core::log_error("stage " + e.stage() + " failed: " + e.what());
    if (!output_for_report.empty()) {
      std::string report = report_path_for(output_for_report);
      if (write_report(report, failure_report(e.stage(), e.code(), e.what(), finished))) {
        core::log_info("report    " + report);
      }
    }
    return core::exit_status(e.code());
  } catch (const Error& e) {
    core::log_error(e.what());
    return core::exit_status(e.code());
  } catch (const std::bad_alloc&) {
    core::log_error("out of memory");
    return core::exit_status(ErrorCode::internal);
  } catch (const std::exception& e) {
    core::log_error(std::string("internal error: ") + e.what());
    return core::exit_status(ErrorCode::internal);
  }
}

}  // namespace rsp::pipeline
