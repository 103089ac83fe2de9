#include "stages/integrate/refinement_study.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/geometry.h"
#include "core/halfedge.h"
#include "stages/cut/cut_graph.h"
#include "stages/frame_field/frame_field_stage.h"
#include "stages/rsp/rsp_solver.h"

namespace rsp::stages {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

std::vector<RefinementLevel> refinement_study(const core::Mesh& base, const RefinementStudyOptions& options) {
  if (options.first_level < 0 || options.last_level < options.first_level)
    throw core::Error(core::ErrorCode::bad_config, "refinement_study: levels " + std::to_string(options.first_level) +
                                                       ".." + std::to_string(options.last_level));
  std::vector<RefinementLevel> out;
  core::Mesh mesh = core::subdivide(base, options.first_level, options.scheme);
  for (int level = options.first_level; level <= options.last_level; ++level) {
    if (level > options.first_level) mesh = core::subdivide(mesh, options.scheme);
    core::Mesh normalized = mesh;
    core::normalize_area(normalized);
    RefinementLevel row;
    row.level = level;
    const FeatureMesh fm = detect_features(normalized, options.features);
    const FrameField field = compute_frame_field(fm);
    const core::HalfedgeMesh topo(fm.mesh.triangles, fm.mesh.num_vertices());
    const core::Geometry geom = core::compute_geometry(fm.mesh, topo);
    row.faces = topo.num_faces();
    row.cones = static_cast<int>(field.cones.size() + field.boundary_cones.size());
    double hs = 0;
    for (double l : geom.halfedge_length) hs += l;
    row.mean_edge_length = hs / static_cast<double>(geom.halfedge_length.size());
    auto t0 = Clock::now();
    const RspSolution sol = solve_rsp(topo, geom, field, fm.edge_constrained, options.rsp);
    row.seconds_rsp = since(t0);
    row.rsp_converged = sol.converged;
    row.rsp_iterations = sol.iterations;
    t0 = Clock::now();
    const CutGraph cut = build_cut_graph(topo, field);
    row.seconds_cut = since(t0);
    t0 = Clock::now();
    const Parameterization p = integrate_parameterization(topo, geom, field, fm.edge_constrained, cut, sol.u, sol.v,
                                                          sol.theta, options.integrate);
    row.seconds_integrate = since(t0);
    row.report = compute_param_report(topo, geom, field, p, sol.u, sol.v, sol.theta);
    out.push_back(row);
  }
  return out;
}

const std::vector<std::string>& fig24_metric_names() {
  static const std::vector<std::string> names = {"nonorthogonality_l2_deg", "integration_error_l2",
                                                 "angle_deviation_l2_deg",  "scale_deviation_l2",
                                                 "stretch_deviation_l2",    "nonorthogonality_mean_deg",
                                                 "edge_vector_error"};
  return names;
}

double level_metric(const RefinementLevel& level, const std::string& name) {
  const ParamReport& r = level.report;
  if (name == "nonorthogonality_l2_deg") return r.nonorthogonality_l2_deg;
  if (name == "nonorthogonality_mean_deg") return r.nonorthogonality_mean_deg;
  if (name == "integration_error_l2") return r.integration_error_l2;
  if (name == "angle_deviation_l2_deg") return r.angle_deviation_l2_deg;
  if (name == "scale_deviation_l2") return r.scale_deviation_l2;
  if (name == "stretch_deviation_l2") return r.stretch_deviation_l2;
  if (name == "edge_vector_error") return r.edge_vector_error;
  throw core::Error(core::ErrorCode::bad_config, "level_metric: unknown metric '" + name + "'");
}

double fitted_slope(const std::vector<RefinementLevel>& levels, const std::string& metric) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (const RefinementLevel& l : levels) {
    const double value = level_metric(l, metric);
    if (!(value > 0) || !(l.mean_edge_length > 0)) continue;
    const double x = std::log(l.mean_edge_length), y = std::log(value);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
    ++m;
  }
  if (m < 2) return std::numeric_limits<double>::quiet_NaN();
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

std::string format_refinement_table(const std::vector<RefinementLevel>& levels) {
  std::string s;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%5s %7s %5s %8s %5s %6s %9s %9s %9s %9s %9s %9s %9s %7s %7s\n", "level", "faces",
                "cones", "h", "flips", "its", "orth_l2", "orth_mean", "int_err", "angle_dev", "scale_dev",
                "strch_dev", "edge_err", "t_rsp", "t_c+i");
  s += buf;
  for (const RefinementLevel& l : levels) {
    const ParamReport& r = l.report;
    std::snprintf(buf, sizeof buf,
                  "%5d %7d %5d %8.5f %5d %5d%c %9.4f %9.4f %9.3e %9.4f %9.3e %9.3e %9.3e %7.2f %7.3f\n", l.level,
                  l.faces, l.cones, l.mean_edge_length, r.flipped_triangles, l.rsp_iterations,
                  l.rsp_converged ? ' ' : '!', r.nonorthogonality_l2_deg, r.nonorthogonality_mean_deg,
                  r.integration_error_l2, r.angle_deviation_l2_deg, r.scale_deviation_l2, r.stretch_deviation_l2,
                  r.edge_vector_error, l.seconds_rsp, l.seconds_cut + l.seconds_integrate);
    s += buf;
  }
  s += "fitted log-log slopes against h:";
  for (const std::string& name : fig24_metric_names()) {
    std::snprintf(buf, sizeof buf, " %s %.2f", name.c_str(), fitted_slope(levels, name));
    s += buf;
  }
  s += "\n";
  return s;
}

}  // namespace rsp::stages
