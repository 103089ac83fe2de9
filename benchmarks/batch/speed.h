// Whole-pipeline speed benchmark (issue 7): one base mesh resampled to several triangle counts
// (Loop subdivision until it is finer than needed, then quadric decimation down to the count), each
// run through rsp-remesh without cache; per-stage times from report.json, peak memory from wait4,
// and the growth exponent b of t ~ a n^b (least squares on log t / log n).
#pragma once
#include <string>
#include <vector>

#include "benchmarks/batch/row.h"
#include "core/mesh.h"

namespace rsp::pipeline::bench {

// Loop-subdivides `base` until it has at least 2 * triangles faces (no subdivision when it already
// has), then decimates (OpenMesh quadric error with normal-flip and aspect-ratio guards) to exactly
// `triangles` faces when the decimater can reach it. Throws core::Error(bad_input_data) when the
// decimater stops more than 1% above the count.
core::Mesh resample_mesh(const core::Mesh& base, int triangles);

// Slope of log(t) against log(n) by least squares over the points with n > 0 and t > 0 (NaN with
// fewer than two).
double growth_exponent(const std::vector<double>& n, const std::vector<double>& t);

struct SpeedPoint {
  int requested = 0, triangles = 0;
  Row row;
};

struct SpeedOptions {
  std::string base_mesh;
  std::vector<int> sizes = {5000, 20000, 50000, 100000};
  std::string output_dir = "speed_out";
  std::string rsp_remesh;             // default_rsp_remesh()
  int target_faces = 4000;
  double time_limit_seconds = 900.0;
  std::vector<std::string> set;
};

std::vector<SpeedPoint> run_speed_benchmark(const SpeedOptions& o);
// Markdown table (one row per size, one column per stage, total, cpu, peak MB) and exponents.
std::string speed_markdown(const std::vector<SpeedPoint>& points, const SpeedOptions& o);
Json speed_json(const std::vector<SpeedPoint>& points);

}  // namespace rsp::pipeline::bench
