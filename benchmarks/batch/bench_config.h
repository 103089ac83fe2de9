// Configuration of an rsp-bench run: a strict JSON file (relative paths against its folder) and
// command-line overrides (benchmarks/batch/main.cpp). Keys:
//   manifest, output_dir, rsp_remesh, rsp_config, target_faces, time_limit_seconds,
//   peer_time_limit_seconds, set (array of "KEY=VALUE" for rsp-remesh --set), cache (bool),
//   peers (array of "quadriflow" | "gmsh" | "NAME=COMMAND"), peer_scripts_dir, run_ours (bool), gate, resume (bool).
#pragma once
#include <string>
#include <vector>

#include "benchmarks/batch/peers.h"
#include "pipeline/json_util.h"

namespace rsp::pipeline::bench {

struct BenchConfig {
  std::string manifest;                  // manifest file or folder of meshes
  std::string output_dir = "bench_out";
  std::string rsp_remesh;                // binary (default: default_rsp_remesh())
  std::string rsp_config;                // optional rsp-remesh config (else its built-in default)
  int target_faces = 4000;               // per model unless the manifest says faces=N
  double time_limit_seconds = 600.0;     // per model and tool; <= 0: none
  double peer_time_limit_seconds = 0.0;  // 0: time_limit_seconds
  std::vector<std::string> set;          // passed as --set to rsp-remesh
  bool cache = true;                     // rsp-remesh artifact cache in <output_dir>/cache
  std::vector<std::string> peers;        // peer specs (make_peer)
  std::string peer_scripts_dir;          // default: default_peer_scripts_dir()
  bool run_ours = true;
  std::string gate;                      // thresholds file (gate.h); empty: no gate
  bool resume = false;                   // reuse models/<model>/<tool>/row.json of an earlier run
};

// Throws core::Error(bad_config) naming the key (unknown keys, wrong types, out of range).
BenchConfig parse_bench_config(const Json& j, const std::string& base_dir, const std::string& source);
BenchConfig read_bench_config(const std::string& path);

// rsp-remesh next to this executable's build tree (../../pipeline/rsp-remesh from
// build/benchmarks/batch), else "rsp-remesh" on PATH.
std::string default_rsp_remesh();

}  // namespace rsp::pipeline::bench
