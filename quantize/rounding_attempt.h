// Internal interface between the greedy rounding of one scale (greedy_rounding.cpp: one attempt =
// round every integer with re-solves, then local repair / untangler / stiffening / validity) and the
// retry schedule (retry_schedule.cpp: which attempts run at a scale and how the scale grows).
// Not part of the stage's public API (quantize.h).
#pragma once
#include <Eigen/Core>
#include <array>
#include <ctime>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/halfedge.h"
#include "quantize/disk_charts.h"
#include "quantize/igm_validity.h"
#include "quantize/integer_grid_map.h"
#include "quantize/quantize.h"
#include "quantize/seamless_map.h"

namespace rsp::quantize::detail {

// The input map glued into disk charts, with the energy data every attempt shares.
struct Problem {
  const SeamlessMap* map = nullptr;
  core::HalfedgeMesh topo;
  DiskCharts charts;
  std::vector<double> weight;     // #H cotan weight of the halfedge
  std::vector<int> feature_axis;  // #E: constant coordinate (0 u, 1 v) in chart(face(h0)); -1 none
  int num_cones = 0;
  std::vector<Eigen::Vector2d> target_uv;  // #H: disk-chart uv at scale 1 the rounding fits (untangled input)
  std::vector<std::array<Eigen::Vector2d, 3>> shape3d;  // #F: 3D triangle in a local frame, scaled to the uv area
  std::vector<std::array<int, 3>> disk_faces;           // #F: disk vertices of the corners
  std::clock_t deadline = std::numeric_limits<std::clock_t>::max();  // process CPU clock (max_seconds)
  std::clock_t scale_deadline = std::numeric_limits<std::clock_t>::max();  // current scale (max_seconds_per_scale)
};

inline const char* const kTimeBudget = "time budget exceeded (quantize.max_seconds)";
inline const char* const kScaleTimeBudget =
    "scale time budget exceeded (quantize.max_seconds_per_scale): next scale";

inline bool out_of_time(const Problem& p) { return std::clock() > std::min(p.deadline, p.scale_deadline); }

struct AttemptResult {
  bool valid = false;
  std::string outcome;
  IntegerGridMap igm;
  IgmValidity validity;
  int solves = 0;
  int num_integer = 0;
  int non_positive_before_stiffening = -1;
  int stiffening_iterations = 0;
  int parity_fixes = 0;
  int non_positive_after_untangle = -1;
  int stuck_faces = 0;
  std::string untangle_log;
  int num_merged_cones = 0;
  int num_cone_offset_pairs = 0;         // close cone pairs whose offsets were rounded first
  int far_roundings = 0;                 // values committed more than one unit from the continuous value
  int local_repair_moves = 0;            // integer rows moved by the local repair
  int non_positive_before_local_repair = -1;
  int non_positive_clusters = 0;         // vertex-connected clusters of the faces left non-positive
  bool near_close_cone_pair = true;      // a face left non-positive is within 2 rings of a cone of a close
                                         // pair (attempt's close_cone_probe_distance; true when not probed)
  std::vector<int> collapsed_cone_ints;  // see the cone separation retry (retry_schedule.cpp)
  std::set<int> parity_first;            // integers of a parity conflict (the value left open and the
                                         // ones it forced off the integers): rounded first in a retry
};

// Disk charts, cotan weights, feature axes and 3D shapes of the map (throws on unaligned features).
Problem make_problem(const SeamlessMap& map);

// The checks and the pre-rounding untangler of quantize_seamless_map before its first scale: fills
// the input fields of rep (cones, flips, angle sums, feature sectors, untangle summary) and returns
// the problem whose target_uv the attempts fit. *max_steps: the growth steps allowed.
// c0: the stage's start (process CPU clock; the max_seconds deadline counts from it).
Problem prepare_quantize(const SeamlessMap& map, const QuantizeOptions& opt, std::clock_t c0, QuantizeReport& rep,
                         int* max_steps);

// Clusters of `faces` (face ids) when two faces sharing a mesh vertex are one cluster.
int count_face_clusters(const core::HalfedgeMesh& topo, const std::vector<int>& faces);

// One rounding of every integer at `scale` with the options' repairs. second_choice: integer
// functionals rounded to their second-nearest integer (cone separation retry). first: integer
// functionals rounded before every class (parity conflict retry: backtracking over the batches that
// fixed their holonomy to a half integer). close_cone_probe_distance > 0: set near_close_cone_pair
// for the cone pairs closer than this in the continuous solution (close_cone_pairs, cone_offsets.h).
AttemptResult attempt(const Problem& p, double scale, const QuantizeOptions& opt, const std::set<int>& second_choice = {},
                      const std::set<int>& first = {}, double close_cone_probe_distance = 0.0);

}  // namespace rsp::quantize::detail
