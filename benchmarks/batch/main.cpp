// rsp-bench: batch quality benchmark, peers, quality gate and speed benchmark (issue 7;
// docs/benchmarks.md). Exit: 0 done (gate passed if one was given), 1 gate failed, 64 usage,
// 65 bad input data, 66 missing input, 70 internal, 74 I/O, 78 bad config.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <iostream>
#include <string>
#include <vector>

#include "benchmarks/batch/bench_config.h"
#include "benchmarks/batch/gate.h"
#include "benchmarks/batch/manifest.h"
#include "benchmarks/batch/metrics_tool.h"
#include "benchmarks/batch/runner.h"
#include "benchmarks/batch/speed.h"
#include "benchmarks/batch/stage_table.h"
#include "core/error.h"
#include "core/mesh_io.h"

namespace fs = std::filesystem;
using namespace rsp::pipeline::bench;
using rsp::core::Error;
using rsp::core::ErrorCode;
using rsp::pipeline::Json;

namespace {
const char* kUsage =
    "usage:\n"
    "  rsp-bench run [CONFIG.json] [--manifest FILE|DIR] [--out DIR] [--target N] [--time-limit S]\n"
    "                [--peer-time-limit S] [--set KEY=VALUE]... [--peer quadriflow|gmsh|NAME=CMD]...\n"
    "                [--no-peers] [--no-ours] [--no-cache] [--rsp-remesh PATH] [--rsp-config FILE]\n"
    "                [--gate THRESHOLDS.json] [--resume]\n"
    "      runs every model of the manifest through rsp-remesh and the peers; writes\n"
    "      DIR/summary.{md,csv,json}. Peer CMD templates use {input} {output} {faces}.\n"
    "  rsp-bench metrics INPUT QUADS.obj [--target N] [--out FILE.json]\n"
    "      our quality metrics of any quad mesh against its input (JSON on stdout or FILE)\n"
    "  rsp-bench speed MESH [--sizes 5000,20000,50000,100000] [--out DIR] [--target N]\n"
    "                [--time-limit S] [--set KEY=VALUE]... [--rsp-remesh PATH]\n"
    "      whole-pipeline speed at several triangle counts (DIR/speed.{md,json})\n"
    "  rsp-bench resample MESH OUT.obj --triangles N\n"
    "      the resampled mesh used by `speed`\n"
    "  rsp-bench merge OUT_DIR SUMMARY.json...\n"
    "      one summary from runs over parts of a model set (e.g. run in parallel), or of an ours-only\n"
    "      (--no-peers) and a peers-only (--no-ours) run; a later (model, tool) row replaces an earlier one\n"
    "  rsp-bench stages RUN_DIR [--out FILE.md]\n"
    "      per model of a run: features kept / dropped, cones, Newton iterations, max|G|, flips before /\n"
    "      after, quads and the time of each stage (Markdown on stdout and in FILE)\n"
    "exit: 0 done (and gate passed), 1 gate failed, 64 usage, 65 bad input, 66 missing input,\n"
    "      70 internal, 74 I/O, 78 bad config\n";

struct Args {
  std::vector<std::string> a;
  size_t i = 0;
  bool more() const { return i < a.size(); }
  const std::string& next() { return a[i++]; }
  std::string value(const std::string& flag) {
    if (!more()) throw Error(ErrorCode::usage, flag + " needs a value");
    return next();
  }
};

int to_int(const std::string& s, const std::string& flag) {
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || v <= 0) throw Error(ErrorCode::usage, flag + " needs a positive integer, got '" + s + "'");
  return static_cast<int>(v);
}
double to_seconds(const std::string& s, const std::string& flag) {
  size_t used = 0;
  double v = -1;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || v < 0) throw Error(ErrorCode::usage, flag + " needs a number of seconds >= 0, got '" + s + "'");
  return v;
}

void write_or_print(const std::string& path, const std::string& text) {
  if (path.empty()) {
    std::cout << text;
    return;
  }
  rsp::pipeline::write_text_file_atomic(path, text);
}

int cmd_run(Args& args) {
  BenchConfig c;
  std::vector<std::string> peers_cli, set_cli;
  bool no_peers = false, peers_given = false;
  // A leading non-flag argument is the config file.
  if (args.more() && args.a[args.i].rfind("--", 0) != 0) c = read_bench_config(args.next());
  while (args.more()) {
    const std::string f = args.next();
    if (f == "--manifest") c.manifest = args.value(f);
    else if (f == "--out") c.output_dir = args.value(f);
    else if (f == "--target") c.target_faces = to_int(args.value(f), f);
    else if (f == "--time-limit") c.time_limit_seconds = to_seconds(args.value(f), f);
    else if (f == "--peer-time-limit") c.peer_time_limit_seconds = to_seconds(args.value(f), f);
    else if (f == "--set") {
      const std::string kv = args.value(f);
      if (kv.find('=') == std::string::npos) throw Error(ErrorCode::usage, "--set needs KEY=VALUE, got '" + kv + "'");
      set_cli.push_back(kv);
    } else if (f == "--peer") {
      peers_cli.push_back(args.value(f));
      peers_given = true;
    } else if (f == "--no-peers") no_peers = true;
    else if (f == "--no-ours") c.run_ours = false;
    else if (f == "--no-cache") c.cache = false;
    else if (f == "--resume") c.resume = true;
    else if (f == "--rsp-remesh") c.rsp_remesh = args.value(f);
    else if (f == "--rsp-config") c.rsp_config = args.value(f);
    else if (f == "--gate") c.gate = args.value(f);
    else throw Error(ErrorCode::usage, "run: unknown argument '" + f + "'");
  }
  c.set.insert(c.set.end(), set_cli.begin(), set_cli.end());
  if (peers_given) c.peers = peers_cli;
  if (no_peers) c.peers.clear();
  for (const auto& p : c.peers) make_peer(p);
  if (c.manifest.empty()) throw Error(ErrorCode::usage, "run: no manifest (--manifest FILE|DIR or \"manifest\" in the config)");
  if (!c.run_ours && c.peers.empty()) throw Error(ErrorCode::usage, "run: nothing to run (--no-ours and no peers)");
  std::vector<ModelThresholds> gate;
  if (!c.gate.empty()) gate = read_gate_thresholds(c.gate);
  const auto entries = read_manifest(c.manifest);
  if (c.rsp_remesh.empty()) c.rsp_remesh = default_rsp_remesh();
  std::fprintf(stderr, "rsp-bench: %zu models, target %d faces, time limit %g s, rsp-remesh %s, peers:%s\n",
               entries.size(), c.target_faces, c.time_limit_seconds, c.rsp_remesh.c_str(),
               c.peers.empty() ? " none" : "");
  for (const auto& p : c.peers) std::fprintf(stderr, "  %s\n", p.c_str());
  fs::create_directories(c.output_dir);
  Summary s = run_benchmark(c, entries);
  Json extra = {{"target_faces", c.target_faces},
                {"time_limit_seconds", c.time_limit_seconds},
                {"rsp_remesh", c.rsp_remesh},
                {"set", c.set},
                {"manifest", c.manifest}};
  int code = 0;
  if (!gate.empty()) {
    const GateResult g = evaluate_gate(s, gate);
    extra["gate"] = g.to_json();
    extra["gate"]["thresholds"] = c.gate;
    s.notes.push_back(std::string("quality gate (") + c.gate + "): " + (g.passed ? "PASSED" : "FAILED"));
    for (const auto& f : g.failures) s.notes.push_back("gate: " + f);
    code = g.passed ? 0 : 1;
  }
  write_summary_files(s, c.output_dir, "rsp-bench: " + c.manifest, extra);
  std::fprintf(stderr, "rsp-bench: summary in %s/summary.{md,csv,json}\n", c.output_dir.c_str());
  for (const auto& a : s.aggregates)
    std::fprintf(stderr, "rsp-bench: %s: %d/%d ok, mean of mean deviations %.2f deg, worst max %.1f deg (%s)\n",
                 a.tool.c_str(), a.ok, a.models - a.skipped, a.mean_of_means, a.worst_max, a.worst_max_model.c_str());
  if (!gate.empty()) {
    for (const auto& n : s.notes)
      if (n.rfind("gate: ", 0) == 0) std::fprintf(stderr, "rsp-bench: %s\n", n.c_str());
    std::fprintf(stderr, "rsp-bench: quality gate %s\n", code == 0 ? "PASSED" : "FAILED");
  }
  return code;
}

int cmd_metrics(Args& args) {
  std::vector<std::string> pos;
  int target = 0;
  std::string out;
  while (args.more()) {
    const std::string f = args.next();
    if (f == "--target") target = to_int(args.value(f), f);
    else if (f == "--out") out = args.value(f);
    else if (f.rfind("--", 0) == 0) throw Error(ErrorCode::usage, "metrics: unknown flag '" + f + "'");
    else pos.push_back(f);
  }
  if (pos.size() != 2) throw Error(ErrorCode::usage, "metrics: expected INPUT and QUADS.obj");
  write_or_print(out, metrics_for_files(pos[0], pos[1], target).dump(2) + "\n");
  return 0;
}

int cmd_speed(Args& args) {
  SpeedOptions o;
  while (args.more()) {
    const std::string f = args.next();
    if (f == "--sizes") {
      o.sizes.clear();
      std::string list = args.value(f), tok;
      for (size_t p = 0; p <= list.size(); ++p) {
        if (p == list.size() || list[p] == ',') {
          o.sizes.push_back(to_int(tok, f));
          tok.clear();
        } else {
          tok += list[p];
        }
      }
    } else if (f == "--out") o.output_dir = args.value(f);
    else if (f == "--target") o.target_faces = to_int(args.value(f), f);
    else if (f == "--time-limit") o.time_limit_seconds = to_seconds(args.value(f), f);
    else if (f == "--set") o.set.push_back(args.value(f));
    else if (f == "--rsp-remesh") o.rsp_remesh = args.value(f);
    else if (f.rfind("--", 0) == 0) throw Error(ErrorCode::usage, "speed: unknown flag '" + f + "'");
    else if (o.base_mesh.empty()) o.base_mesh = f;
    else throw Error(ErrorCode::usage, "speed: one base mesh expected, got also '" + f + "'");
  }
  if (o.base_mesh.empty()) throw Error(ErrorCode::usage, "speed: no base mesh");
  if (o.rsp_remesh.empty()) o.rsp_remesh = default_rsp_remesh();
  const auto pts = run_speed_benchmark(o);
  const std::string md = speed_markdown(pts, o);
  rsp::pipeline::write_text_file_atomic((fs::path(o.output_dir) / "speed.md").string(), md);
  rsp::pipeline::write_text_file_atomic((fs::path(o.output_dir) / "speed.json").string(), speed_json(pts).dump(2) + "\n");
  std::cout << md;
  return 0;
}

int cmd_resample(Args& args) {
  std::vector<std::string> pos;
  int n = 0;
  while (args.more()) {
    const std::string f = args.next();
    if (f == "--triangles") n = to_int(args.value(f), f);
    else pos.push_back(f);
  }
  if (pos.size() != 2 || n <= 0) throw Error(ErrorCode::usage, "resample: expected MESH OUT.obj --triangles N");
  const auto m = resample_mesh(rsp::core::read_mesh(pos[0]), n);
  rsp::core::write_obj(pos[1], m);
  std::fprintf(stderr, "rsp-bench resample: %d triangles, %d vertices -> %s\n", m.num_faces(), m.num_vertices(), pos[1].c_str());
  return 0;
}
int cmd_merge(Args& args) {
  if (args.a.size() - args.i < 2) throw Error(ErrorCode::usage, "merge: expected OUT_DIR and at least one summary.json");
  const std::string out = args.next();
  std::vector<Json> parts;
  Json extra = {{"merged_from", Json::array()}};
  while (args.more()) {
    const std::string p = args.next();
    std::ifstream in(p);
    if (!in) throw Error(ErrorCode::missing_input, "merge: cannot read " + p);
    std::stringstream ss;
    ss << in.rdbuf();
    parts.push_back(rsp::pipeline::parse_json_strict(ss.str(), p));
    extra["merged_from"].push_back(p);
    for (const char* k : {"target_faces", "time_limit_seconds", "rsp_remesh", "set"})
      if (parts.back().contains(k)) extra[k] = parts.back()[k];
  }
  const Summary s = merge_summaries(parts);
  write_summary_files(s, out, "rsp-bench: merged summary", extra);
  std::fprintf(stderr, "rsp-bench: %zu models, %zu rows -> %s/summary.{md,csv,json}\n", s.models.size(), s.rows.size(), out.c_str());
  return 0;
}
int cmd_stages(Args& args) {
  std::string run_dir, out;
  while (args.more()) {
    const std::string f = args.next();
    if (f == "--out") out = args.value(f);
    else if (f.rfind("--", 0) == 0) throw Error(ErrorCode::usage, "stages: unknown flag '" + f + "'");
    else if (run_dir.empty()) run_dir = f;
    else throw Error(ErrorCode::usage, "stages: one run directory expected, got also '" + f + "'");
  }
  if (run_dir.empty()) throw Error(ErrorCode::usage, "stages: no run directory");
  const std::string md = stage_table_markdown(read_stage_table(run_dir));
  if (!out.empty()) rsp::pipeline::write_text_file_atomic(out, md);
  std::cout << md;
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  Args args{std::vector<std::string>(argv + 1, argv + argc)};
  try {
    if (!args.more() || args.a[0] == "--help" || args.a[0] == "-h") {
      std::fputs(kUsage, args.more() ? stdout : stderr);
      return args.more() ? 0 : 64;
    }
    const std::string cmd = args.next();
    if (cmd == "run") return cmd_run(args);
    if (cmd == "metrics") return cmd_metrics(args);
    if (cmd == "speed") return cmd_speed(args);
    if (cmd == "resample") return cmd_resample(args);
    if (cmd == "merge") return cmd_merge(args);
    if (cmd == "stages") return cmd_stages(args);
    throw Error(ErrorCode::usage, "unknown command '" + cmd + "' (run, metrics, speed, resample, merge)");
  } catch (const Error& e) {
    std::fprintf(stderr, "rsp-bench: error: %s\n", e.what());
    if (e.code() == ErrorCode::usage) std::fputs(kUsage, stderr);
    return rsp::core::exit_status(e.code());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rsp-bench: internal error: %s\n", e.what());
    return 70;
  }
}
