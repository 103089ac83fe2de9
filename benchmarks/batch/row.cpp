#include "benchmarks/batch/row.h"

#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "benchmarks/batch/metrics_tool.h"
#include "benchmarks/batch/polygon_obj.h"
#include "core/error.h"
#include "extract/quad_mesh.h"
#include "pipeline/extract_artifact.h"
#include "pipeline/report.h"

namespace rsp::pipeline::bench {
namespace fs = std::filesystem;

bool read_json_file(const std::string& path, Json& out) {
  std::ifstream in(path);
  if (!in) return false;
  try {
    out = Json::parse(in);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void fill_process(Row& r, const ProcessResult& p, double time_limit) {
  r.exit_code = p.exit_code;
  r.wall_seconds = p.wall_seconds;
  r.cpu_seconds = p.cpu_seconds;
  r.peak_rss_mb = p.peak_rss_mb;
  if (!p.started) {
    r.status = "failed";
    r.error = "not_started";
    r.message = describe(p, time_limit);
  } else if (p.timed_out) {
    r.status = "timeout";
    r.error = "timeout";
    r.message = describe(p, time_limit);
  } else if (p.signaled) {
    r.status = "crashed";
    r.error = "signal";
    r.message = describe(p, time_limit);
  }
}
}  // namespace

double Row::num(const char* key) const {
  auto it = metrics.find(key);
  return it != metrics.end() && it->is_number() ? it->get<double>() : kNaN;
}

double Row::angle(const char* key) const {
  auto a = metrics.find("angle_deviation_deg");
  if (a == metrics.end() || !a->is_object()) return kNaN;
  auto it = a->find(key);
  return it != a->end() && it->is_number() ? it->get<double>() : kNaN;
}

double Row::fact(const char* key) const {
  auto it = stage_facts.find(key);
  return it != stage_facts.end() && it->is_number() ? it->get<double>() : kNaN;
}

int Row::faces() const {
  const double f = num("num_faces");
  return std::isnan(f) ? 0 : static_cast<int>(f);
}

int Row::irregular() const {
  const double a = num("interior_irregular"), b = num("boundary_irregular");
  return std::isnan(a) ? 0 : static_cast<int>(a + (std::isnan(b) ? 0 : b));
}

Json Row::to_json() const {
  Json st = Json::array();
  for (const auto& [s, t] : stage_seconds) st.push_back({{"stage", s}, {"seconds", t}});
  Json j = {{"model", model},         {"tool", tool},
            {"status", status},       {"exit_code", exit_code},
            {"target_faces", target_faces},
            {"valid_quad_mesh", valid_quad_mesh},
            {"wall_seconds", wall_seconds}, {"cpu_seconds", cpu_seconds},
            {"peak_rss_mb", peak_rss_mb},   {"stage_seconds", st},
            {"cached_stages", cached_stages},
            {"stage_facts", stage_facts},
            {"metrics", metrics}};
  if (!stage.empty()) j["stage"] = stage;
  if (!error.empty()) j["error"] = error;
  if (!message.empty()) j["message"] = message;
  if (!mesh_check.empty()) j["mesh_check"] = mesh_check;
  if (!output_path.empty()) j["output"] = output_path;
  return j;
}

Row Row::from_json(const Json& j) {
  Row r;
  r.model = j.value("model", "");
  r.tool = j.value("tool", "");
  r.status = j.value("status", "failed");
  r.stage = j.value("stage", "");
  r.error = j.value("error", "");
  r.message = j.value("message", "");
  r.exit_code = j.value("exit_code", -1);
  r.target_faces = j.value("target_faces", 0);
  r.metrics = j.value("metrics", Json::object());
  r.valid_quad_mesh = j.value("valid_quad_mesh", false);
  r.mesh_check = j.value("mesh_check", "");
  if (auto st = j.find("stage_seconds"); st != j.end() && st->is_array())
    for (const auto& s : *st) r.stage_seconds.emplace_back(s.value("stage", ""), s.value("seconds", 0.0));
  r.wall_seconds = j.value("wall_seconds", 0.0);
  r.cpu_seconds = j.value("cpu_seconds", 0.0);
  r.peak_rss_mb = j.value("peak_rss_mb", 0.0);
  r.cached_stages = j.value("cached_stages", 0);
  r.stage_facts = j.value("stage_facts", Json::object());
  r.output_path = j.value("output", "");
  return r;
}

std::string log_tail(const std::string& path, int lines) {
  std::ifstream in(path);
  std::deque<std::string> last;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += (out.empty() ? "" : " | ") + l;
  return out;
}

void check_output_mesh(Row& row) {
  try {
    const PolygonMesh m = read_polygon_obj(row.output_path);
    const extract::QuadMeshCheck c = extract::check_polygon_mesh(static_cast<int>(m.vertices.rows()), m.faces);
    row.valid_quad_mesh = c.is_valid_quad_mesh() && c.num_faces > 0;
    row.mesh_check = c.summary();
  } catch (const std::exception& e) {
    row.valid_quad_mesh = false;
    row.mesh_check = e.what();
    return;
  }
  // Geometry: a topologically valid mesh whose vertices are far off the input is not a remesh of it
  // (gmsh writes unplaced nodes at (1e21, 1e21, 1e21), which faces then use).
  const double h = row.metrics.is_object() ? row.metrics.value("hausdorff", 0.0) : 0.0;
  if (!std::isfinite(h) || h > kMaxHausdorffFraction) {
    row.valid_quad_mesh = false;
    row.mesh_check += "; vertices far off the input (Hausdorff distance " + std::to_string(h) +
                      " of the bounding-box diagonal, limit " + std::to_string(kMaxHausdorffFraction) + ")";
  }
}

Row rsp_row(const std::string& model, int target_faces, const ProcessResult& p, double time_limit,
            const std::string& output, const std::string& log_path) {
  Row r;
  r.model = model;
  r.tool = kOurs;
  r.target_faces = target_faces;
  r.output_path = output;
  fill_process(r, p, time_limit);
  Json report;
  const bool have_report = read_json_file(report_path_for(output), report);
  if (have_report && report.is_object()) {
    if (auto st = report.find("stages"); st != report.end() && st->is_array())
      for (const auto& s : *st)
        if (s.contains("stage") && s.contains("seconds")) {
          // a failed first attempt (rsp.retry_with_sliver_flips) is time spent in the stage too
          r.stage_seconds.emplace_back(s["stage"].get<std::string>(),
                                       s["seconds"].get<double>() + s.value("failed_attempt_seconds", 0.0));
          r.cached_stages += s.value("cached", false) ? 1 : 0;
          const Json sum = s.value("summary", Json::object());
          auto copy = [&](const char* from, const char* to) {
            if (sum.is_object() && sum.contains(from) && sum[from].is_number()) r.stage_facts[to] = sum[from];
          };
          const std::string name = s["stage"].get<std::string>();
          if (name == "rsp") {
            copy("iterations", "rsp_iterations");
            copy("max_residual", "rsp_max_residual");
          } else if (name == "integrate") {
            copy("flipped_triangles", "integrate_flips");
          } else if (name == "quantize") {
            copy("flips_before", "quantize_flips_before");
            copy("expected_quads", "expected_quads");
            copy("scale_steps", "scale_steps");
          }
        }
  }
  if (!p.started || p.timed_out || p.signaled) {
    // rsp-remesh rewrites its report after every stage: the killed run was in the stage after the last one.
    if (have_report && report.value("status", "") == "running") {
      const std::string last = report.value("last_stage", "");
      r.message += "; finished stages up to " + (last.empty() ? std::string("none") : last);
    }
    const std::string tail = log_tail(log_path, 1);
    if (!tail.empty()) r.message += "; last log line: " + tail;
    return r;
  }
  if (p.exit_code == 0) {
    if (!have_report || report.value("status", "") != "ok") {
      r.message = "exit 0 but no ok report.json";
      r.stage = "report";
      return r;
    }
    if (!read_json_file(metrics_path_for(output), r.metrics)) {
      r.message = "exit 0 but no metrics.json";
      r.stage = "metrics";
      return r;
    }
    // Several components: metrics.json is {components, total} (pipeline/components.h), without the
    // whole-mesh statistics of one quad_metrics_json; the row measures the merged OBJ against the
    // input with the code the peers are measured by, and keeps rsp-remesh's totals beside it.
    if (r.metrics.contains("components") && r.metrics.contains("total") && !r.metrics.contains("num_faces")) {
      const std::string input = report.value("config", Json::object()).value("input", std::string());
      Json totals = r.metrics["total"];
      try {
        r.metrics = metrics_for_files(input, output, target_faces);
        r.metrics["components_total"] = totals;
      } catch (const std::exception& e) {
        r.message = std::string("exit 0 but the merged output could not be measured: ") + e.what();
        r.stage = "metrics";
        return r;
      }
    }
    r.status = "ok";
    check_output_mesh(r);
    return r;
  }
  r.status = "failed";
  if (have_report && report.value("status", "") == "failed") {
    r.stage = report.value("stage", "");
    r.error = report.value("error", "");
    r.message = report.value("message", "");
  } else {
    r.error = "exit_" + std::to_string(p.exit_code);
    r.message = "exit " + std::to_string(p.exit_code) + " without a failure report; " + log_tail(log_path, 2);
  }
  return r;
}

Row peer_row(const std::string& model, const std::string& tool, int target_faces, const ProcessResult& p,
             double time_limit, const std::string& input, const std::string& output,
             const std::string& log_path) {
  Row r;
  r.model = model;
  r.tool = tool;
  r.target_faces = target_faces;
  r.output_path = output;
  fill_process(r, p, time_limit);
  if (!p.started || p.timed_out || p.signaled) {
    r.stage = "peer";
    return r;
  }
  std::error_code ec;
  if (p.exit_code != 0 || !fs::exists(output, ec)) {
    r.stage = "peer";
    r.error = "exit_" + std::to_string(p.exit_code);
    r.message = (p.exit_code != 0 ? "exit " + std::to_string(p.exit_code) : std::string("no output file")) +
                "; " + log_tail(log_path, 2);
    return r;
  }
  try {
    r.metrics = metrics_for_files(input, output, target_faces);
  } catch (const std::exception& e) {
    r.stage = "metrics";
    r.error = "metrics";
    r.message = e.what();
    return r;
  }
  r.status = "ok";
  check_output_mesh(r);
  return r;
}

Row skipped_row(const std::string& model, const std::string& tool, const std::string& note) {
  Row r;
  r.model = model;
  r.tool = tool;
  r.status = "skipped";
  r.message = note;
  return r;
}

}  // namespace rsp::pipeline::bench
