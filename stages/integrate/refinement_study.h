// Convergence of the parameterization under mesh refinement (paper 6.3 / Fig. 24): the chain
// features -> frame_field -> rsp -> cut -> integrate runs on successive subdivision levels of one
// mesh, and the Fig. 24 error measures of each level (ParamReport) are fitted against the mean edge
// length h in log-log (slope 1 = linear convergence).
#pragma once
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/subdivision.h"
#include "stages/features/features.h"
#include "stages/integrate/integrate.h"
#include "stages/integrate/param_report.h"
#include "stages/rsp/rsp_options.h"

namespace rsp::stages {

struct RefinementStudyOptions {
  int first_level = 0;              // subdivision levels first_level .. last_level of the base mesh
  int last_level = 2;
  core::SubdivisionScheme scheme = core::SubdivisionScheme::loop;
  FeaturesOptions features;         // default here: no sharp edges (smooth limit surface)
  RspOptions rsp;
  IntegrateOptions integrate;
  RefinementStudyOptions() { features.sharp_angle_deg = 180.0; }
};

struct RefinementLevel {
  int level = 0;
  int faces = 0;
  int cones = 0;                    // interior + boundary cones of the frame field
  double mean_edge_length = 0;      // h, after normalizing the level to total area 1
  bool rsp_converged = false;
  int rsp_iterations = 0;
  ParamReport report;
  double seconds_rsp = 0, seconds_cut = 0, seconds_integrate = 0;
};

// Throws what the stages throw (core::Error).
std::vector<RefinementLevel> refinement_study(const core::Mesh& base, const RefinementStudyOptions& options = {});

// The Fig. 24 measures by name ("nonorthogonality_l2_deg", "integration_error_l2",
// "angle_deviation_l2_deg", "scale_deviation_l2", "stretch_deviation_l2", "nonorthogonality_mean_deg",
// "edge_vector_error"); throws Error(bad_config) on an unknown name.
double level_metric(const RefinementLevel& level, const std::string& name);
const std::vector<std::string>& fig24_metric_names();

// Least-squares slope of log(metric) against log(h) over the levels; levels where the metric is <= 0
// are skipped (NaN when fewer than two remain).
double fitted_slope(const std::vector<RefinementLevel>& levels, const std::string& metric);

// Text table: one row per level, then the fitted slopes.
std::string format_refinement_table(const std::vector<RefinementLevel>& levels);

}  // namespace rsp::stages
