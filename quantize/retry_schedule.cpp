// Retry schedule of the quantize stage (retry_schedule.h): the chains of one scale and the growth loop.
#include "quantize/retry_schedule.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "core/error.h"
#include "core/log.h"

namespace rsp::quantize {

using namespace detail;

namespace {
double cpu_since(std::clock_t c) { return static_cast<double>(std::clock() - c) / CLOCKS_PER_SEC; }
}  // namespace

std::string ChainTrace::summary() const {
  std::ostringstream os;
  os << name << ": " << attempts << " attempt(s), " << solves << " solves, " << cpu_seconds << " s CPU, "
     << (valid ? "valid" : non_positive_left < 0 ? "no map" : std::to_string(non_positive_left) + " non-positive left")
     << " (first attempt: " << first_non_positive << " in " << first_clusters << " cluster(s))";
  return os.str();
}


AttemptResult detail::run_scale(Problem& prob, double scale, const QuantizeOptions& opt_in, std::clock_t scale_start,
                                ScaleTrace* trace) {
  const QuantizeOptions& opt = opt_in;  // retry_max_fold_clusters, cone_offset_retry_near_folds: not config keys yet
  ScaleTrace local;
  ScaleTrace& tr = trace ? *trace : local;
  tr.scale = scale;
  // max_seconds_per_scale (issue 5: bunny / armadillo 4k ran 16 attempts at one scale): counted from the
  // scale's start, armed after its plain attempt (which always completes); retries stop at it.
  auto arm_scale_deadline = [&]() {
    if (opt.max_seconds_per_scale > 0.0)
      prob.scale_deadline =
          scale_start + static_cast<std::clock_t>(std::min(opt.max_seconds_per_scale * CLOCKS_PER_SEC, 1e15));
  };
  // cone_offset_retry_near_folds: the plain chain's attempts report whether they fail near a close cone pair
  const bool probe_close_cones = opt.cone_offset_retry_near_folds && opt.cone_offset_max_distance > 0.0;
  ChainTrace* chain = nullptr;  // the chain being run (counts its attempts and solves)
  auto run_attempt = [&](const QuantizeOptions& o, const std::set<int>& second_choice = {},
                         const std::set<int>& first = {}) {
    const std::clock_t c = std::clock();
    const double probe = probe_close_cones && o.cone_offset_max_distance == 0.0 ? opt.cone_offset_max_distance : 0.0;
    AttemptResult r = attempt(prob, scale, o, second_choice, first, probe);
    ++chain->attempts;
    chain->solves += r.solves;
    const int left = r.igm.corner_uv.empty() ? -1 : r.validity.num_non_positive_faces;
    if (chain->attempts == 1) chain->first_non_positive = left, chain->first_clusters = r.non_positive_clusters;
    std::ostringstream os;
    os << "quantize: scale " << scale << " chain " << chain->name << " attempt " << chain->attempts << ": "
       << (r.valid ? "valid" : left < 0 ? "no map" : std::to_string(left) + " non-positive in " +
                                                         std::to_string(r.non_positive_clusters) + " cluster(s)")
       << ", " << r.solves << " solves, " << cpu_since(c) << " s CPU";
    core::log_info(os.str());
    return r;
  };
  bool skip_retries = false;  // retry_max_fold_clusters: the plain attempt left too many fold clusters
  // Plain attempts first; the local repair reruns a failed one (a repaired rounding can be harder
  // for the untangler than the plain one: M2 1k step 1 untangles 7 -> 0 plain, 7 -> 1 -> 1 repaired).
  // The whole same-scale chain (plain attempt, parity / separation retries, local repair), first
  // without and then with the cone-feature pins (pin_cone_feature_offsets: M9 4k needs them, S5 / S22
  // 4k fail with them at the first scale, so they are a retry, not the default rounding).
  auto run_chain_body = [&](bool pin, bool offsets) {
    QuantizeOptions plain = opt;
    plain.local_repair = false;
    plain.pin_cone_feature_offsets = pin;
    plain.cone_offset_max_distance = offsets ? opt.cone_offset_max_distance : 0.0;
    QuantizeOptions ar_opt = plain;
    std::set<int> ar_second, ar_first;
    AttemptResult ar = run_attempt(plain);
    arm_scale_deadline();
    if (!pin && !offsets && opt.retry_max_fold_clusters >= 0 && !ar.valid && !ar.igm.corner_uv.empty() &&
        ar.non_positive_clusters > opt.retry_max_fold_clusters) {
      skip_retries = true;  // issue 5: no same-scale retry repaired that many separate folds
      ar.outcome += "; same-scale retries skipped (" + std::to_string(ar.non_positive_clusters) +
                    " clusters of non-positive faces > quantize.retry_max_fold_clusters = " +
                    std::to_string(opt.retry_max_fold_clusters) + ")";
      return ar;
    }
    // Parity conflict (M2 1k, S26 16k: a cone pair whose holonomy the earlier batches fixed to a half
    // integer): retry the same scale with the integers of the conflict rounded before all others.
    for (int retry = 0; retry < opt.parity_first_retries && !ar.valid && ar.outcome.rfind("integer conflict", 0) == 0 &&
                        !ar.parity_first.empty() && !out_of_time(prob);
         ++retry) {
      const size_t before = ar_first.size();
      ar_first.insert(ar.parity_first.begin(), ar.parity_first.end());
      if (ar_first.size() == before) break;
      core::log_info("quantize: scale " + std::to_string(scale) + ": " + ar.outcome + "; retrying with " +
                     std::to_string(ar_first.size()) + " integer(s) of the conflict rounded first");
      ar = run_attempt(plain, {}, ar_first);
      core::log_info("quantize: scale " + std::to_string(scale) + " parity-first retry: " + ar.outcome);
    }
    // Cone separation (IGM 2013, 3.2): two adjacent cones rounded onto one grid point; retry the same
    // scale with one coordinate of one of them rounded to its other neighbouring integer.
    // Also for faces at a cone locked by the integers (retry_locked_cone_faces).
    auto separation_retries = [&](AttemptResult& cur, const QuantizeOptions& o, std::set<int> second_choice) {
      for (int retry = 0; retry < opt.cone_separation_retries && !cur.valid && !cur.collapsed_cone_ints.empty();
           ++retry) {
        if (out_of_time(prob)) break;
        const size_t before = second_choice.size();
        second_choice.insert(cur.collapsed_cone_ints.begin(), cur.collapsed_cone_ints.end());
        if (second_choice.size() == before) break;
        core::log_info("quantize: scale " + std::to_string(scale) + ": " + std::to_string(cur.collapsed_cone_ints.size()) +
                       " cone(s) rounded onto another cone or locked in a face; retrying with " +
                       std::to_string(second_choice.size()) + " cone coordinate(s) on their other neighbouring integer" +
                       (o.local_repair ? " (local repair on)" : ""));
        AttemptResult again = run_attempt(o, second_choice, ar_first);
        core::log_info("quantize: scale " + std::to_string(scale) + " separation retry: " + again.outcome);
        const bool better = again.valid || cur.igm.corner_uv.empty() ||
                            (!again.igm.corner_uv.empty() &&
                             again.validity.num_non_positive_faces < cur.validity.num_non_positive_faces);
        const std::vector<int> next = again.collapsed_cone_ints;
        if (better) cur = std::move(again), ar_second = second_choice;
        cur.collapsed_cone_ints = next;  // the next retry adds the pairs the last one collapsed
      }
    };
    separation_retries(ar, plain, {});
    if (!ar.valid && !opt.round_cut_nodes && ar.outcome.rfind("integer conflict", 0) == 0 && !out_of_time(prob)) {
      // Parity conflict (a cone or feature forced to a half integer by earlier roundings): retry the
      // same scale with the cut nodes on integer points before growing the scale (3.2, 4.3).
      core::log_info("quantize: scale " + std::to_string(scale) + ": " + ar.outcome +
                     "; retrying with the cut nodes rounded first");
      QuantizeOptions retry = plain;
      retry.round_cut_nodes = true;
      ar = run_attempt(retry);
      ar.outcome += " (cut nodes rounded)";
      ar_opt = retry;
      ar_second.clear();
      ar_first.clear();  // integer ids differ with the cut nodes
    }
    if (!ar.valid && opt.local_repair && ar.non_positive_before_stiffening > 0 && !out_of_time(prob)) {
      // Local repair (issue 5): the same rounding, then joint +-1 / +-2 moves of the integer rows
      // around the non-positive faces (local_repair.h), then the usual untangler / stiffening.
      QuantizeOptions lro = ar_opt;
      lro.local_repair = true;
      AttemptResult again = run_attempt(lro, ar_second, ar_first);
      core::log_info("quantize: scale " + std::to_string(scale) + " local repair retry: " + again.outcome + "; " +
                     again.untangle_log);
      const bool better =
          again.valid || ar.igm.corner_uv.empty() ||
          (!again.igm.corner_uv.empty() && again.validity.num_non_positive_faces < ar.validity.num_non_positive_faces);
      if (!again.valid && !again.collapsed_cone_ints.empty() &&
          (opt.retry_locked_cone_faces || opt.retry_near_cone_max_faces > 0)) {
        // the repaired rounding left cones on other cones or locked faces: separation retries with the repair
        const std::set<int> start = ar_second;
        separation_retries(again, lro, start);
      }
      if (again.valid || better ||
          (!again.igm.corner_uv.empty() && !ar.igm.corner_uv.empty() &&
           again.validity.num_non_positive_faces < ar.validity.num_non_positive_faces))
        ar = std::move(again);
    }
    return ar;
  };
  auto run_chain = [&](const char* name, bool pin, bool offsets) {
    tr.chains.push_back(ChainTrace{});
    chain = &tr.chains.back();
    chain->name = name;
    const std::clock_t c = std::clock();
    AttemptResult ar = run_chain_body(pin, offsets);
    chain = &tr.chains.back();
    chain->cpu_seconds = cpu_since(c);
    chain->valid = ar.valid;
    chain->non_positive_left = ar.igm.corner_uv.empty() ? -1 : ar.validity.num_non_positive_faces;
    core::log_info("quantize: scale " + std::to_string(scale) + " chain " + chain->summary());
    return ar;
  };
  AttemptResult ar = run_chain("plain", false, false);
  const bool offsets_pointless = probe_close_cones && !ar.valid && !ar.igm.corner_uv.empty() &&
                                 !ar.near_close_cone_pair && ar.validity.num_bad_angle_sums == 0;
  if (offsets_pointless)
    core::log_info("quantize: scale " + std::to_string(scale) +
                   ": cone offset retry skipped (no face left non-positive near a close cone pair; "
                   "quantize.cone_offset_retry_near_folds)");
  if (!ar.valid && !skip_retries && !offsets_pointless && opt.cone_offset_max_distance > 0.0 && !out_of_time(prob)) {
    // Close cone pairs' offsets rounded first (cone_offsets.h; spot 1k: valid at the first scale
    // instead of 2 steps). A retry, not the default: fandisk 4k fails at its first scale with it.
    core::log_info("quantize: scale " + std::to_string(scale) + ": " + ar.outcome +
                   "; retrying with the offsets of close cone pairs rounded first");
    AttemptResult offs = run_chain("cone offsets", false, true);
    core::log_info("quantize: scale " + std::to_string(scale) + " cone offset retry: " + offs.outcome);
    if (offs.valid) ar = std::move(offs);
  }
  if (!ar.valid && !skip_retries && opt.pin_cone_feature_offsets && !out_of_time(prob)) {
    core::log_info("quantize: scale " + std::to_string(scale) + ": " + ar.outcome +
                   "; retrying with the cones pinned one unit off their faces' feature lines");
    AttemptResult pinned = run_chain("pinned", true, false);
    core::log_info("quantize: scale " + std::to_string(scale) + " pinned retry: " + pinned.outcome);
    if (pinned.valid) ar = std::move(pinned);
  }
  if (!ar.valid && std::clock() > prob.scale_deadline && ar.outcome != kScaleTimeBudget)
    ar.outcome += std::string("; ") + kScaleTimeBudget;
  return ar;
}

QuantizeResult quantize_seamless_map(const SeamlessMap& map, const QuantizeOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  if (opt.max_scale_steps < 0 || !(opt.scale_growth > 1.0) || !(opt.multiple_rounding_threshold >= 0.0) || !(opt.integer_tolerance > 0.0))
    throw core::Error(core::ErrorCode::bad_config, "quantize: invalid options (negative steps or tolerances)");
  QuantizeResult out;
  QuantizeReport& rep = out.report;
  rep.initial_scale = uv_scale_for_target(map, opt, &rep.target_quads);
  int max_steps = opt.max_scale_steps;
  Problem prob = prepare_quantize(map, opt, c0, rep, &max_steps);
  bool timed_out = false;
  for (int step = 0; step <= max_steps; ++step) {
    prob.scale_deadline = std::numeric_limits<std::clock_t>::max();
    if (out_of_time(prob)) {
      timed_out = true;
      break;
    }
    const std::clock_t scale_start = std::clock();
    const double scale = rep.initial_scale * std::pow(opt.scale_growth, step);
    const auto ta = std::chrono::steady_clock::now();
    ScaleTrace trace;
    AttemptResult ar = run_scale(prob, scale, opt, scale_start, &trace);
    QuantizeAttempt qa;
    qa.scale = scale;
    qa.valid = ar.valid;
    qa.outcome = ar.outcome;
    qa.num_non_positive_faces = ar.igm.corner_uv.empty() ? -1 : ar.validity.num_non_positive_faces;
    qa.expected_quads = ar.validity.expected_quads;
    qa.num_non_positive_before_stiffening = ar.non_positive_before_stiffening;
    qa.num_non_positive_after_untangle = ar.non_positive_after_untangle;
    qa.num_stuck_faces = ar.stuck_faces;
    qa.num_non_positive_before_local_repair = ar.non_positive_before_local_repair;
    qa.num_local_repair_moves = ar.local_repair_moves;
    if (!trace.chains.empty() && trace.chains[0].first_non_positive >= 0) {
      qa.num_first_non_positive = trace.chains[0].first_non_positive;
      qa.num_first_clusters = trace.chains[0].first_clusters;
    }
    qa.cpu_seconds = cpu_since(scale_start);
    rep.attempts.push_back(qa);
    {
      std::ostringstream os;
      os << "quantize: scale " << scale << " (step " << step << "): " << ar.outcome << ", "
         << ar.validity.expected_quads << " quads, " << ar.solves << " solves (" << ar.stiffening_iterations
         << " stiffening, " << ar.non_positive_before_stiffening << " non-positive before, " << ar.parity_fixes
         << " parity re-roundings)" << (ar.untangle_log.empty() ? "" : "; " + ar.untangle_log) << ", "
         << std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count() << " s, "
         << cpu_since(scale_start) << " s CPU";
      core::log_info(os.str());
    }
    if (ar.valid) {
      out.igm = std::move(ar.igm);
      out.validity = ar.validity;
      rep.final_scale = scale;
      rep.scale_steps = step;
      rep.expected_quads = ar.validity.expected_quads;
      rep.num_integer_variables = ar.num_integer;
      rep.num_rounding_solves = ar.solves;
      rep.num_stiffening_iterations = ar.stiffening_iterations;
      rep.num_merged_cones = ar.num_merged_cones;
      rep.num_cone_offset_pairs = ar.num_cone_offset_pairs;
      rep.num_local_repair_moves = ar.local_repair_moves;
      rep.flips_after = ar.validity.num_non_positive_faces - (opt.accept_collinear_faces ? ar.validity.num_collinear_faces : 0);
      rep.num_collinear_faces = ar.validity.num_collinear_faces;
      rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
  }
  std::ostringstream os;
  timed_out = timed_out || (!rep.attempts.empty() && rep.attempts.back().outcome == kTimeBudget);
  if (timed_out)
    os << "quantize: time budget of " << opt.max_seconds << " s CPU (quantize.max_seconds) exceeded after "
       << rep.attempts.size() << " scale(s) without a valid integer-grid map (target " << rep.target_quads << " quads):";
  else
    os << "quantize: no valid integer-grid map after " << max_steps + 1 << " scales (target " << rep.target_quads
       << " quads):";
  for (const auto& a : rep.attempts) os << " [scale " << a.scale << ": " << a.outcome << "]";
  throw core::Error(core::ErrorCode::stage_failed, os.str());
}

}  // namespace rsp::quantize
