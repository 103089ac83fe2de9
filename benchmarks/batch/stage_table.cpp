#include "benchmarks/batch/stage_table.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "benchmarks/batch/row.h"
#include "core/error.h"
#include "pipeline/product.h"

namespace rsp::pipeline::bench {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {
// Stage names in pipeline order.
const std::vector<std::string>& stage_names() {
  static const std::vector<std::string> names = [] {
    const StageRegistry registry = product_registry();  // kept alive: stages() refers into it
    std::vector<std::string> v;
    for (const auto& s : registry.stages()) v.push_back(s.name);
    return v;
  }();
  return names;
}

bool read_json(const fs::path& p, Json& out) { return read_json_file(p.string(), out) && out.is_object(); }

std::string num(const Json& j, const char* key, int prec = -1) {
  if (!j.is_object()) return "";
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return "";
  char buf[64];
  if (it->is_number_integer()) std::snprintf(buf, sizeof buf, "%lld", it->get<long long>());
  else if (prec < 0) std::snprintf(buf, sizeof buf, "%.2g", it->get<double>());
  else std::snprintf(buf, sizeof buf, "%.*f", prec, it->get<double>());
  return buf;
}

std::string arrow(const std::string& a, const std::string& b) {
  if (a.empty() && b.empty()) return "";
  return a == b ? a : a + " -> " + b;
}

// "kept / dropped" sharp edges and the dropped curves (features summary).
std::string features_cell(const Json& f) {
  if (!f.is_object() || f.empty()) return "";
  std::string s = num(f, "sharp_edges_kept") + " / " + num(f, "sharp_edges_dropped");
  const std::string cusp = num(f, "cusp_edges_dropped");
  if (!cusp.empty() && cusp != "0") s += " (" + cusp + " cusp)";
  return s;
}

std::string cones_cell(const Json& ff) {
  if (!ff.is_object() || !ff.contains("cones") || !ff["cones"].is_array()) return num(ff, "num_cones");
  int neg = 0, pos = 0;
  for (const auto& c : ff["cones"]) (c.value("index", 0.0) < 0 ? neg : pos) += 1;
  return std::to_string(neg + pos) + " (" + std::to_string(neg) + "-/" + std::to_string(pos) + "+)";
}

std::string globalization_cell(const Json& r) {
  if (!r.is_object() || r.empty()) return "";
  if (r.contains("globalization") && r["globalization"].is_string()) return r["globalization"].get<std::string>();
  const long long merit = r.value("merit_steps", 0LL);
  return merit > 0 ? "merit (" + std::to_string(merit) + " steps)" : "authors";
}

std::string max_g_cell(const Json& r) {
  if (!r.is_object() || !r.contains("max_residual") || !r["max_residual"].is_number()) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", r["max_residual"].get<double>());
  return buf;
}

std::string status_cell(const StageTableRow& row) {
  if (row.status == "ok") return "ok";
  if (row.stage.empty()) return row.status;
  return row.status + " (" + row.stage + ")";
}
}  // namespace

std::vector<StageTableRow> read_stage_table(const std::string& run_dir) {
  const fs::path models = fs::path(run_dir) / "models";
  std::error_code ec;
  if (!fs::is_directory(models, ec))
    throw Error(ErrorCode::missing_input, "stages: " + models.string() + " is not a directory (not an rsp-bench run?)");
  std::vector<StageTableRow> rows;
  for (const auto& e : fs::directory_iterator(models)) {
    const fs::path dir = e.path() / kOurs;
    if (!fs::is_directory(dir, ec)) continue;
    StageTableRow r;
    r.model = e.path().filename().string();
    Json row, report;
    if (read_json(dir / "row.json", row)) {
      r.status = row.value("status", "");
      r.stage = row.value("stage", "");
      r.message = row.value("message", "");
      r.wall_seconds = row.value("wall_seconds", 0.0);
    } else {
      r.status = "no row";
    }
    if (read_json(dir / "out.report.json", report) && report.contains("stages") && report["stages"].is_array()) {
      for (const auto& s : report["stages"]) {
        const std::string name = s.value("stage", "");
        if (name.empty()) continue;
        r.summaries[name] = s.value("summary", Json::object());
        // with a failed first attempt's time (rsp.retry_with_sliver_flips): time spent in the stage
        r.stage_seconds.emplace_back(name, s.value("seconds", 0.0) + s.value("failed_attempt_seconds", 0.0));
      }
      // A killed run: the stage after the last finished one was running.
      if (r.stage.empty() && r.status != "ok" && report.value("status", "") == "running") {
        const std::string last = report.value("last_stage", "");
        const auto& names = stage_names();
        for (size_t i = 0; i + 1 < names.size(); ++i)
          if (last == names[i]) r.stage = names[i + 1];
        if (last.empty()) r.stage = names.front();
      }
    }
    rows.push_back(std::move(r));
  }
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.model < b.model; });
  return rows;
}

std::string stage_table_markdown(const std::vector<StageTableRow>& rows) {
  std::ostringstream o;
  o << "| model | status | sharp kept / dropped | curves (dropped) | cones | rsp its | max\\|G\\| | globalization "
       "| integrate flips LS -> reweighted | quantize flips in -> untangled | quads (target) | scale steps ";
  for (const auto& s : stage_names()) o << "| " << s << " s ";
  o << "| total s |\n|---|---|---|---|---|---|---|---|---|---|---|---|";
  for (size_t i = 0; i < stage_names().size(); ++i) o << "---|";
  o << "---|\n";
  int ok = 0;
  for (const auto& r : rows) {
    const Json& f = r.summaries.value("features", Json::object());
    const Json& ff = r.summaries.value("frame_field", Json::object());
    const Json& rsp = r.summaries.value("rsp", Json::object());
    const Json& in = r.summaries.value("integrate", Json::object());
    const Json& q = r.summaries.value("quantize", Json::object());
    const Json& x = r.summaries.value("extract", Json::object());
    const Json& m = x.value("metrics", Json::object());
    ok += r.status == "ok";
    std::string curves = num(f, "curves");
    if (!curves.empty()) curves += " (" + num(f, "dropped_curves") + ")";
    std::string quads = num(m, "num_faces");
    if (quads.empty()) quads = num(q, "expected_quads");
    if (!quads.empty() && !num(q, "target_quads").empty()) quads += " (" + num(q, "target_quads", 0) + ")";
    o << "| " << r.model << " | " << status_cell(r) << " | " << features_cell(f) << " | " << curves << " | "
      << cones_cell(ff) << " | " << num(rsp, "iterations") << " | " << max_g_cell(rsp) << " | "
      << globalization_cell(rsp) << " | " << arrow(num(in, "flips_before_reweighting"), num(in, "flipped_triangles"))
      << " | " << arrow(num(q, "flips_before"), num(q, "flips_after_untangle")) << " | " << quads << " | "
      << num(q, "scale_steps") << " |";
    double total = 0.0;
    for (const auto& s : stage_names()) {
      auto it = std::find_if(r.stage_seconds.begin(), r.stage_seconds.end(), [&](const auto& p) { return p.first == s; });
      if (it == r.stage_seconds.end()) {
        o << " |";
        continue;
      }
      total += it->second;
      char buf[32];
      std::snprintf(buf, sizeof buf, " %.2f |", it->second);
      o << buf;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.1f |\n", r.status == "ok" ? total : r.wall_seconds);
    o << buf;
  }
  o << "\n" << ok << " of " << rows.size() << " models ok. Total is the sum of the stage times (ok rows) or the "
       "process wall time (other rows).\n";
  bool header = false;
  for (const auto& r : rows) {
    if (r.status == "ok") continue;
    if (!header) o << "\nNot ok:\n";
    header = true;
    std::string msg = r.message.size() > 300 ? r.message.substr(0, 300) + "..." : r.message;
    o << "- " << r.model << ": " << status_cell(r) << (msg.empty() ? "" : ": " + msg) << "\n";
  }
  return o.str();
}

}  // namespace rsp::pipeline::bench
