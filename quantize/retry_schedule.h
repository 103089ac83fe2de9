// Retry schedule of the quantize stage (issue 5): which rounding attempts run at one scale (the
// chains: plain, cone offsets, pinned; each with its parity-first, cone separation, cut-node and
// local repair retries) and the growth loop over the scales (quantize_seamless_map, quantize.h).
// An attempt itself is greedy_rounding.cpp (rounding_attempt.h).
#pragma once
#include <ctime>
#include <string>
#include <vector>

#include "quantize/quantize.h"
#include "quantize/rounding_attempt.h"

namespace rsp::quantize::detail {

// What one chain of a scale did (logged per scale; the measurements of issue 5).
struct ChainTrace {
  std::string name;            // "plain", "cone offsets", "pinned"
  int attempts = 0;            // attempt() calls
  int solves = 0;              // linear solves over those attempts
  double cpu_seconds = 0.0;    // process CPU
  int non_positive_left = -1;  // of the chain's result (-1: no map assembled)
  bool valid = false;
  int first_non_positive = -1;  // left by the chain's first attempt (-1: no map)
  int first_clusters = 0;       // ... in this many vertex-connected clusters
  std::string summary() const;
};

struct ScaleTrace {
  double scale = 0.0;
  std::vector<ChainTrace> chains;
};

// Every chain of one scale until one gives a valid map or the scale's retries are exhausted (or its
// time cap, armed from scale_start after the first attempt, is spent). Returns the attempt kept.
AttemptResult run_scale(Problem& prob, double scale, const QuantizeOptions& opt, std::clock_t scale_start,
                        ScaleTrace* trace = nullptr);

}  // namespace rsp::quantize::detail
