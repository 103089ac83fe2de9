// Quantize census (issue 5): load -> features -> frame_field -> rsp -> cut -> integrate -> quantize
// with default options at several target quad counts; prints a Markdown table (success, quads vs
// target, sqrt(2) scale steps, flips before / after the untangler, time). Usage:
//   rsp_quantize_census [--load DIR] [--save DIR] [--targets 1000,4000,16000] [--run-all] [mesh ...]
//     (paths; default: spot, fandisk, every shared mambo model and mambo_S1_evocube)
//   --load/--save DIR: rsp solution cache DIR/<mesh>.rsp (the format of rsp_param_census);
//   --max-steps N: at most N sqrt(2) scale growth steps (default: the option's default);
//   --diagnose: per mesh only the feature-sector feasibility, the uv angle sums before / after the
//   pre-rounding untangler and its summary (no rounding);
//   --no-local-repair: quantize.local_repair = false (greedy rounding + scale steps only);
//   --no-parity-watch: quantize.parity_watch_translations = false (--no-local-repair --no-parity-watch:
//   the session-4 behaviour); --lr-rings N, --lr-candidates N: local repair options;
//   --set KEY=VALUE: any quantize option of the stage's table (pipeline/quantize_adapter.cpp), e.g.
//   --set keep_feature_order=false (repeatable; JSON values);
//   --parity-class N: quantize.parity_repair_max_class = N;
//   --session5: the session-5 behaviour (options added in session 6 off: parity_repair_translations,
//   retry_locked_cone_faces; max_seconds = 0); --max-seconds S: quantize.max_seconds = S;
//   --max-seconds-per-scale S: quantize.max_seconds_per_scale = S; --no-ordering-reuse:
//   quantize.reuse_solver_ordering = false (every linear solve orders afresh, the session-8 solver);
//   --session6: the session-6 behaviour (options added in session 7 off: retry_near_cone_max_faces = 0,
//   parity_first_retries = 0, pin_cone_feature_offsets = false); --no-pin: pin_cone_feature_offsets = false;
//   --session7: the session-7 behaviour (cone_separation_tied = false);
//   --near-cone N: quantize.retry_near_cone_max_faces = N;
//   --offsets D: quantize.cone_offset_max_distance = D (close cone pairs' offsets rounded first; 0: off);
//   --fold-clusters N: quantize.retry_max_fold_clusters = N (same-scale retries only when the plain
//   attempt leaves at most N clusters of non-positive faces; -1: always retry);
//   --offsets-near-folds: quantize.cone_offset_retry_near_folds = true;
//   --no-guard: untangle without the angle-sum guard (quantize.untangle_angle_guard = false);
//   --run-all: also run rsp on the meshes where it is known not to converge yet (otherwise their
//   rows say "rsp failed" without running it). A stage that throws is reported in its row.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "benchmarks/census_io.h"
#include "benchmarks/census_meshes.h"
#include "core/exact_predicates.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "core/log.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "pipeline/quantize_adapter.h"
#include "quantize/angle_sums.h"
#include "quantize/feature_sectors.h"
#include "quantize/from_integrate.h"
#include "quantize/quantize.h"
#include "stages/cut/cut_graph.h"
#include "stages/features/features.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/integrate/integrate.h"
#include "stages/rsp/rsp_solver.h"

namespace {

using namespace rsp;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string g_save, g_load;
bool g_run_all = false;
bool g_diagnose = false;
bool g_local_repair = true;
bool g_parity_watch = true;  // --no-parity-watch: quantize.parity_watch_translations = false
int g_lr_rings = -1, g_lr_candidates = -1;  // --lr-rings N / --lr-candidates N: local repair options  // --no-local-repair: quantize.local_repair = false (the session-4 behaviour)
bool g_guard = true;  // --no-guard: untangler without the angle-sum guard  // --diagnose: only the pre-rounding checks and the untangler, no rounding
int g_max_steps = -1;  // QuantizeOptions::max_scale_steps when >= 0
std::vector<double> g_targets = {1000, 4000, 16000};
std::vector<std::pair<std::string, std::string>> g_sets;
double g_max_seconds = -1.0;  // --max-seconds S: quantize.max_seconds
double g_max_seconds_per_scale = -1.0;  // --max-seconds-per-scale S
bool g_no_ordering_reuse = false;        // --no-ordering-reuse
bool g_old6 = false;  // --session6: the session-6 defaults of the options added in session 7
int g_near_cone = -1;
int g_fold_clusters = -2;  // --fold-clusters N: quantize.retry_max_fold_clusters (-2: the default)
bool g_offsets_near_folds = false;  // --offsets-near-folds
double g_offsets = -1.0;  // --offsets D: quantize.cone_offset_max_distance = D (0: off)
bool g_session7 = false;  // --session7: the options added in session 8 off (cone_separation_tied = false)
bool g_no_pin = false;  // --no-pin: quantize.pin_cone_feature_offsets = false  // --near-cone N: quantize.retry_near_cone_max_faces = N
bool g_old = false;  // --session5: the session-5 defaults of the options added in session 6
int g_parity_class = -2;  // --parity-class N: QuantizeOptions::parity_repair_max_class (3: also translations)  // --set KEY=VALUE (quantize option table)

// Applies the --set options through the stage's option table (validated like a config).
quantize::QuantizeOptions with_sets(const quantize::QuantizeOptions& in) {
  if (g_sets.empty()) return in;
  const auto& table = pipeline::quantize_options_table();
  pipeline::Json j = table.to_json(in);
  for (const auto& [k, v] : g_sets) j[k] = pipeline::Json::parse(v);
  quantize::QuantizeOptions out = table.parse(j, "quantize", ".");
  out.target_faces = in.target_faces;
  out.target_edge_length = in.target_edge_length;
  return out;
}
// rsp does not converge on these yet (issue 8, another helper): skipped unless --run-all.
// rsp fails on these with the default chain (note7.md: M4 / M8 after 51 / 54 its, M5 times out)
// Meshes where rsp is known not to converge with the default config (none since session 9: M4 / M5
// converge through the curve put-back rule, M8 through the midpoint-split remesh trigger).
const std::set<std::string> kKnownRspFailures = {};

using bench::read_vec;
using bench::write_vec;

std::string one_line(std::string s, size_t max_len = 160) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '|', '/');
  if (s.size() > max_len) s = s.substr(0, max_len) + "...";
  return s;
}

void census(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  if (!g_run_all && kKnownRspFailures.count(name)) {
    std::printf("| %s | | | all | rsp failed (known, not run) | | | | | | | | |\n", name.c_str());
    std::fflush(stdout);
    return;
  }
  std::string stage = "load";
  try {
    core::Mesh mesh = core::read_mesh(path);
    core::normalize_area(mesh);
    stage = "features";
    const stages::FeatureMesh fm = stages::detect_features(mesh);
    stage = "frame_field";
    const stages::FrameField field = stages::compute_frame_field(fm);
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
    stage = "rsp";
    stages::RspSolution sol;
    std::ifstream cached(g_load.empty() ? std::string() : g_load + "/" + name + ".rsp", std::ios::binary);
    if (cached && read_vec(cached, sol.u, topo.num_vertices()) && read_vec(cached, sol.v, topo.num_vertices()) &&
        read_vec(cached, sol.theta, topo.num_faces())) {
      sol.converged = true;  // as saved
    } else {
      sol = stages::solve_rsp(topo, geom, field, fm.edge_constrained, stages::RspOptions{});
      if (!sol.converged) {
        std::printf("| %s | %d | | all | rsp failed (%d its) | | | | | | | | |\n", name.c_str(), topo.num_faces(),
                    sol.iterations);
        std::fflush(stdout);
        return;
      }
      if (!g_save.empty()) {
        std::ofstream out(g_save + "/" + name + ".rsp", std::ios::binary);
        write_vec(out, sol.u);
        write_vec(out, sol.v);
        write_vec(out, sol.theta);
      }
    }
    stage = "cut";
    const stages::CutGraph cut = stages::build_cut_graph(topo, field);
    stage = "integrate";
    const stages::Parameterization p = stages::integrate_parameterization(topo, geom, field, fm.edge_constrained, cut,
                                                                          sol.u, sol.v, sol.theta, {});
    const quantize::SeamlessMap map = quantize::seamless_map_from_integrate(fm.mesh, p, fm.edge_constrained, field);
    if (g_diagnose) {
      const quantize::FeatureSectorReport fs = quantize::analyze_feature_sectors(map);
      const quantize::AngleSumCensus a0 = quantize::angle_sum_census(topo, map.corner_uv, map.vertex_index_quarters);
      quantize::SeamlessMap un = map;
      const std::clock_t c0 = std::clock();
      const quantize::UntangleReport ur = quantize::untangle_seamless_map(un, g_guard);
      const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
      const quantize::AngleSumCensus a1 = quantize::angle_sum_census(topo, un.corner_uv, un.vertex_index_quarters);
      std::printf("| %s | %d | folds %d -> %d | bad angle sums %zu (%d away from folds) -> %zu | infeasible feature "
                  "vertices %zu, collapsed sectors %d | %.2f s CPU |\n",
                  name.c_str(), topo.num_faces(), ur.flips_before, ur.flips_after, a0.bad_vertices.size(),
                  a0.bad_away_from_folds, a1.bad_vertices.size(), fs.infeasible.size(), fs.num_collapsed_sectors, cpu);
      for (const auto& m : fs.messages) std::printf("    %s\n", m.c_str());
      std::printf("    %s\n", ur.summary().c_str());
      for (size_t i = 0; i < a1.bad_vertices.size() && i < 10; ++i) {
        const int v = a1.bad_vertices[i];
        const auto it = std::find(a0.bad_vertices.begin(), a0.bad_vertices.end(), v);
        int folds = 0, on_feature = 0;
        for (const int c : topo.vertex_corners(v)) {
          const int f = core::HalfedgeMesh::face(c);
          folds += core::orient2d_sign(map.corner_uv[3 * f], map.corner_uv[3 * f + 1], map.corner_uv[3 * f + 2]) <= 0;
          on_feature += fm.edge_constrained[topo.edge(c)] != 0;
        }
        std::printf("    after untangle: v%d q=%d %+d turn (input: %+d turn, %d folded faces, %d feature edges)\n", v,
                    map.vertex_index_quarters[v], a1.deviation_turns[i],
                    it == a0.bad_vertices.end() ? 0 : a0.deviation_turns[it - a0.bad_vertices.begin()], folds,
                    on_feature);
      }
      for (size_t i = 0; i < a0.bad_vertices.size() && i < 40; ++i)
        std::printf("%s v%d q=%d %+d", i ? "," : "    input:", a0.bad_vertices[i],
                    map.vertex_index_quarters[a0.bad_vertices[i]], a0.deviation_turns[i]);
      std::printf("\n");
      std::fflush(stdout);
      return;
    }
    for (const double target : g_targets) {
      quantize::QuantizeOptions opt;
      opt.target_faces = target;
      if (g_max_steps >= 0) opt.max_scale_steps = g_max_steps;
      opt.untangle_angle_guard = g_guard;
      opt.local_repair = g_local_repair;
      opt.parity_watch_translations = g_parity_watch;
      if (g_lr_rings >= 0) opt.local_repair_rings = g_lr_rings;
      if (g_lr_candidates >= 0) opt.local_repair_max_candidates = g_lr_candidates;
      opt = with_sets(opt);
      if (g_parity_class >= -1) opt.parity_repair_max_class = g_parity_class;
      if (g_old) opt.parity_repair_translations = false, opt.retry_locked_cone_faces = false, opt.max_seconds = 0.0;
      if (g_max_seconds >= 0.0) opt.max_seconds = g_max_seconds;
      if (g_max_seconds_per_scale >= 0.0) opt.max_seconds_per_scale = g_max_seconds_per_scale;
      if (g_no_ordering_reuse) opt.reuse_solver_ordering = false;
      if (g_old6) opt.retry_near_cone_max_faces = 0, opt.parity_first_retries = 0, opt.pin_cone_feature_offsets = false;
      if (g_no_pin) opt.pin_cone_feature_offsets = false;
      if (g_session7) opt.cone_separation_tied = false;
      if (g_near_cone >= 0) opt.retry_near_cone_max_faces = g_near_cone;
      if (g_offsets >= 0.0) opt.cone_offset_max_distance = g_offsets;
      if (g_offsets_near_folds) opt.cone_offset_retry_near_folds = true;
      if (g_fold_clusters >= -1) opt.retry_max_fold_clusters = g_fold_clusters;
      const auto t0 = Clock::now();
      const std::clock_t c0 = std::clock();
      auto cpu = [&]() { return double(std::clock() - c0) / CLOCKS_PER_SEC; };
      try {
        const quantize::QuantizeResult r = quantize::quantize_seamless_map(map, opt);
        const auto& q = r.report;
        const auto& a0 = q.attempts.front();
        // independent check of the returned map (the stage checks it too)
        const quantize::IgmValidity iv = quantize::check_integer_grid_map(r.igm, 1e-6, opt.accept_collinear_faces);
        int lr_moves = 0;
        for (const auto& at : q.attempts) lr_moves += at.num_local_repair_moves;
        std::printf("| %s | %d | %d | %.0f | %s | %lld (%+.1f%%) | %d (%d/%d lr) | %d | %d | %d / %d | %d | %.2f | %.2f |\n",
                    name.c_str(), topo.num_faces(), q.num_cones, target, iv.valid ? "yes (igm valid)" : "yes (IGM INVALID)",
                    q.expected_quads, 100.0 * (double(q.expected_quads) / target - 1.0), q.scale_steps,
                    q.num_local_repair_moves,
                    lr_moves, q.flips_before,
                    q.flips_after_untangle, a0.num_non_positive_before_stiffening,
                    a0.num_non_positive_after_untangle, q.flips_after, since(t0), cpu());
      } catch (const std::exception& ex) {
        std::printf("| %s | %d | | %.0f | no: %s | | | | | | | %.2f | %.2f |\n", name.c_str(), topo.num_faces(),
                    target, one_line(ex.what()).c_str(), since(t0), cpu());
      }
      std::fflush(stdout);
    }
  } catch (const std::exception& ex) {
    std::printf("| %s | | | all | %s failed: %s | | | | | | | | |\n", name.c_str(), stage.c_str(),
                one_line(ex.what()).c_str());
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--save" || a == "--load") && i + 1 < argc) {
      (a == "--save" ? g_save : g_load) = argv[++i];
    } else if (a == "--targets" && i + 1 < argc) {
      g_targets.clear();
      std::stringstream ss(argv[++i]);
      for (std::string tok; std::getline(ss, tok, ',');) g_targets.push_back(std::stod(tok));
    } else if (a == "--max-steps" && i + 1 < argc) {
      g_max_steps = std::stoi(argv[++i]);
    } else if (a == "--set" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "--set needs KEY=VALUE, got %s\n", kv.c_str());
        return 2;
      }
      g_sets.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
    } else if (a == "--max-seconds" && i + 1 < argc) {
      g_max_seconds = std::stod(argv[++i]);
    } else if (a == "--max-seconds-per-scale" && i + 1 < argc) {
      g_max_seconds_per_scale = std::stod(argv[++i]);
    } else if (a == "--no-ordering-reuse") {
      g_no_ordering_reuse = true;
    } else if (a == "--session7") {
      g_session7 = true;
    } else if (a == "--no-pin") {
      g_no_pin = true;
    } else if (a == "--session6") {
      g_old6 = true;
    } else if (a == "--offsets" && i + 1 < argc) {
      g_offsets = std::stod(argv[++i]);
    } else if (a == "--offsets-near-folds") {
      g_offsets_near_folds = true;
    } else if (a == "--fold-clusters" && i + 1 < argc) {
      g_fold_clusters = std::stoi(argv[++i]);
    } else if (a == "--near-cone" && i + 1 < argc) {
      g_near_cone = std::stoi(argv[++i]);
    } else if (a == "--session5") {
      g_old = true;
    } else if (a == "--parity-class" && i + 1 < argc) {
      g_parity_class = std::stoi(argv[++i]);
    } else if (a == "--no-guard") {
      g_guard = false;
    } else if ((a == "--lr-rings" || a == "--lr-candidates") && i + 1 < argc) {
      (a == "--lr-rings" ? g_lr_rings : g_lr_candidates) = std::stoi(argv[++i]);
    } else if (a == "--no-parity-watch") {
      g_parity_watch = false;
    } else if (a == "--no-local-repair") {
      g_local_repair = false;
    } else if (a == "--diagnose") {
      g_diagnose = true;
    } else if (a == "--run-all") {
      g_run_all = true;
    } else {
      paths.push_back(a);
    }
  }
  if (paths.empty()) {
    const std::string dir = RSP_SHARED_DATA_DIR;
    paths = rsp::bench::default_census_meshes(dir);
    paths.push_back(dir + "/mambo_S1_evocube.obj");
  }
  std::printf("| mesh | faces | cones | target | success | quads (vs target) | scale steps (local repair moves final/all) | flips in | "
              "after untangle | after rounding / untangle | final | quantize s | quantize CPU s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& p : paths) census(p);
  return 0;
}
