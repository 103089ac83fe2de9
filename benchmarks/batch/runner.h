// rsp-bench's batch loop: every model through rsp-remesh and every peer, each as a subprocess with a
// time limit; a failure becomes a row and the loop goes on. Progress lines on stderr.
// Layout of output_dir: models/<model>/<tool>/{out.obj, out.report.json, out.metrics.json, log.txt},
// cache/ (rsp-remesh artifacts), summary.{md,csv,json}.
#pragma once
#include <string>
#include <vector>

#include "benchmarks/batch/bench_config.h"
#include "benchmarks/batch/manifest.h"
#include "benchmarks/batch/summary.h"

namespace rsp::pipeline::bench {

// The rsp-remesh command line for one model (exposed for tests and the printed commands).
std::vector<std::string> rsp_command(const BenchConfig& c, const ManifestEntry& e, int target,
                                     const std::string& output);

Summary run_benchmark(const BenchConfig& config, const std::vector<ManifestEntry>& entries);

}  // namespace rsp::pipeline::bench
