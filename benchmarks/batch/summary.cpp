#include "benchmarks/batch/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "pipeline/json_util.h"

namespace rsp::pipeline::bench {
namespace fs = std::filesystem;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v, int prec = 2) {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}
std::string fmt_g(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}
std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}
std::string md_escape(const std::string& s, size_t max_len = 160) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c == '\n' ? ' ' : c);
  if (out.size() > max_len) out = out.substr(0, max_len) + "...";
  return out;
}
std::vector<std::string> stage_names(const std::vector<Row>& rows) {
  std::vector<std::string> names;
  for (const auto& r : rows)
    for (const auto& [s, t] : r.stage_seconds)
      if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(s);
  return names;
}
double stage_time(const Row& r, const std::string& stage) {
  for (const auto& [s, t] : r.stage_seconds)
    if (s == stage) return t;
  return kNaN;
}
std::string status_cell(const Row& r) {
  if (r.ok())
    return std::string(r.valid_quad_mesh ? "ok" : "ok (not a valid pure quad mesh)") +
           (r.cached_stages > 0 ? " (" + std::to_string(r.cached_stages) + " stages cached)" : "");
  std::string s = r.status;
  if (!r.stage.empty()) s += " in " + r.stage;
  return s;
}
}  // namespace

const Row* Summary::find(const std::string& model, const std::string& tool) const {
  for (const auto& r : rows)
    if (r.model == model && r.tool == tool) return &r;
  return nullptr;
}

ToolAggregate aggregate_tool(const std::vector<Row>& rows, const std::string& tool) {
  ToolAggregate a;
  a.tool = tool;
  double sj_sum = 0, h_sum = 0, ratio_sum = 0, irr_sum = 0;
  for (const auto& r : rows) {
    if (r.tool != tool) continue;
    ++a.models;
    if (r.status == "skipped") {
      ++a.skipped;
      continue;
    }
    a.total_wall_seconds += r.wall_seconds;
    a.max_peak_rss_mb = std::max(a.max_peak_rss_mb, r.peak_rss_mb);
    if (!r.ok()) continue;
    ++a.ok;
    a.mean_of_medians += r.angle("median");
    a.mean_of_means += r.angle("mean");
    a.mean_of_p95 += r.angle("p95");
    if (r.angle("max") >= a.worst_max) {
      a.worst_max = r.angle("max");
      a.worst_max_model = r.model;
    }
    if (r.angle("mean") >= a.worst_mean) {
      a.worst_mean = r.angle("mean");
      a.worst_mean_model = r.model;
    }
    const double sj = r.num("scaled_jacobian_min"), h = r.num("hausdorff");
    sj_sum += sj;
    a.worst_scaled_jacobian_min = std::min(a.worst_scaled_jacobian_min, sj);
    h_sum += h;
    a.worst_hausdorff = std::max(a.worst_hausdorff, h);
    ratio_sum += r.target_faces > 0 ? static_cast<double>(r.faces()) / r.target_faces : 0.0;
    irr_sum += r.irregular();
  }
  const int attempted = a.models - a.skipped;
  a.success_rate = attempted > 0 ? static_cast<double>(a.ok) / attempted : 0.0;
  if (a.ok > 0) {
    a.mean_of_medians /= a.ok;
    a.mean_of_means /= a.ok;
    a.mean_of_p95 /= a.ok;
    a.mean_scaled_jacobian_min = sj_sum / a.ok;
    a.mean_hausdorff = h_sum / a.ok;
    a.mean_face_ratio = ratio_sum / a.ok;
    a.mean_irregular = irr_sum / a.ok;
  } else {
    a.worst_scaled_jacobian_min = 0.0;
  }
  return a;
}

double mean_deviation_ratio(const Row* peer, const Row* ours) {
  if (!peer || !ours || !peer->ok() || !ours->ok()) return kNaN;
  const double o = ours->angle("mean"), p = peer->angle("mean");
  return o > 0 ? p / o : kNaN;
}

PeerRatio peer_ratio(const Summary& s, const std::string& peer) {
  PeerRatio pr;
  pr.peer = peer;
  double sp = 0, so = 0, log_sum = 0;
  for (const auto& m : s.models) {
    const Row *p = s.find(m, peer), *o = s.find(m, kOurs);
    const double r = mean_deviation_ratio(p, o);
    if (std::isnan(r)) continue;
    ++pr.common_models;
    sp += p->angle("mean");
    so += o->angle("mean");
    log_sum += std::log(r);
  }
  if (pr.common_models > 0) {
    pr.ratio_of_mean_of_means = sp / so;
    pr.geometric_mean_ratio = std::exp(log_sum / pr.common_models);
  } else {
    pr.ratio_of_mean_of_means = pr.geometric_mean_ratio = kNaN;
  }
  return pr;
}

void finalize(Summary& s) {
  s.aggregates.clear();
  s.ratios.clear();
  for (const auto& t : s.tools) s.aggregates.push_back(aggregate_tool(s.rows, t));
  for (const auto& t : s.tools)
    if (t != kOurs) s.ratios.push_back(peer_ratio(s, t));
}

std::string summary_markdown(const Summary& s, const std::string& title) {
  std::ostringstream o;
  o << "# " << title << "\n\n";
  o << "Corner-angle deviation: per quad the max over its corners of |angle - 90 deg|; median / mean / "
       "p95 / max over the quads of a mesh, in degrees. Hausdorff: two-sided, % of the input's "
       "bounding-box diagonal. All tools measured by the same code (extract/quad_metrics).\n\n";
  std::vector<std::string> peers;
  for (const auto& t : s.tools)
    if (t != kOurs) peers.push_back(t);
  // Side by side per model.
  o << "## Per model (mean deviation, deg; ratio = peer / rsp-remesh)\n\n| model | target |";
  for (const auto& t : s.tools) o << " " << t << " |";
  for (const auto& p : peers) o << " " << p << " / ours |";
  o << "\n|---|---|";
  for (size_t i = 0; i < s.tools.size() + peers.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& m : s.models) {
    const Row* ours = s.find(m, kOurs);
    o << "| " << m << " | " << (ours ? std::to_string(ours->target_faces) : "") << " |";
    for (const auto& t : s.tools) {
      const Row* r = s.find(m, t);
      if (!r) o << " |";
      else if (r->ok()) o << " " << fmt(r->angle("mean")) << " (" << r->faces() << " q) |";
      else o << " " << status_cell(*r) << " |";
    }
    for (const auto& p : peers) o << " " << fmt(mean_deviation_ratio(s.find(m, p), ours)) << " |";
    o << "\n";
  }
  // Full rows.
  const auto stages = stage_names(s.rows);
  o << "\n## All rows\n\n| model | tool | status | quads | target | irregular | median | mean | p95 | max "
       "| SJ min | SJ mean | Hausdorff % | wall s | cpu s | peak MB |";
  for (const auto& st : stages) o << " " << st << " s |";
  o << " error |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|";
  for (size_t i = 0; i < stages.size(); ++i) o << "---|";
  o << "---|\n";
  for (const auto& m : s.models)
    for (const auto& t : s.tools) {
      const Row* r = s.find(m, t);
      if (!r) continue;
      const bool ok = r->ok();
      o << "| " << m << " | " << t << " | " << status_cell(*r) << " | " << (ok ? std::to_string(r->faces()) : "")
        << " | " << r->target_faces << " | " << (ok ? std::to_string(r->irregular()) : "") << " | "
        << (ok ? fmt(r->angle("median")) : "") << " | " << (ok ? fmt(r->angle("mean")) : "") << " | "
        << (ok ? fmt(r->angle("p95")) : "") << " | " << (ok ? fmt(r->angle("max")) : "") << " | "
        << (ok ? fmt(r->num("scaled_jacobian_min"), 3) : "") << " | "
        << (ok ? fmt(r->num("scaled_jacobian_mean"), 3) : "") << " | "
        << (ok ? fmt(100 * r->num("hausdorff"), 3) : "") << " | "
        << (r->status == "skipped" ? "" : fmt(r->wall_seconds, 1)) << " | "
        << (r->status == "skipped" ? "" : fmt(r->cpu_seconds, 1)) << " | "
        << (r->status == "skipped" ? "" : fmt(r->peak_rss_mb, 0)) << " |";
      for (const auto& st : stages) o << " " << fmt(stage_time(*r, st)) << " |";
      o << " " << (ok ? "" : md_escape((r->error.empty() ? "" : r->error + ": ") + r->message)) << " |\n";
    }
  // Aggregates.
  o << "\n## Aggregates\n\n| tool | models | ok | success | mean of medians | mean of means | mean of p95 "
       "| worst max (model) | worst mean (model) | quads / target | irregular | SJ min mean / worst "
       "| Hausdorff % mean / worst | total wall s | max peak MB |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& a : s.aggregates) {
    o << "| " << a.tool << " | " << a.models - a.skipped << " | " << a.ok << " | "
      << fmt(100 * a.success_rate, 0) << "% | " << fmt(a.mean_of_medians) << " | " << fmt(a.mean_of_means)
      << " | " << fmt(a.mean_of_p95) << " | " << fmt(a.worst_max) << " (" << a.worst_max_model << ") | "
      << fmt(a.worst_mean) << " (" << a.worst_mean_model << ") | " << fmt(a.mean_face_ratio) << " | "
      << fmt(a.mean_irregular, 1) << " | " << fmt(a.mean_scaled_jacobian_min, 3) << " / "
      << fmt(a.worst_scaled_jacobian_min, 3) << " | " << fmt(100 * a.mean_hausdorff, 3) << " / "
      << fmt(100 * a.worst_hausdorff, 3) << " | " << fmt(a.total_wall_seconds, 1) << " | "
      << fmt(a.max_peak_rss_mb, 0) << " |\n";
  }
  if (!s.ratios.empty()) {
    o << "\n| peer | models where both succeeded | mean of means peer / ours | geometric mean of per-model ratios |\n"
         "|---|---|---|---|\n";
    for (const auto& r : s.ratios)
      o << "| " << r.peer << " | " << r.common_models << " | " << fmt(r.ratio_of_mean_of_means) << " | "
        << fmt(r.geometric_mean_ratio) << " |\n";
  }
  if (!s.notes.empty()) {
    o << "\n## Notes\n\n";
    for (const auto& n : s.notes) o << "- " << n << "\n";
  }
  return o.str();
}

std::string summary_csv(const Summary& s) {
  const auto stages = stage_names(s.rows);
  std::ostringstream o;
  o << "model,tool,status,stage,error,quads,target,quad_fraction,irregular,angle_median,angle_mean,"
       "angle_p95,angle_max,scaled_jacobian_min,scaled_jacobian_mean,hausdorff,valid_quad_mesh,"
       "wall_seconds,cpu_seconds,peak_rss_mb,ratio_mean_to_ours";
  for (const auto& st : stages) o << ",seconds_" << st;
  o << ",message\n";
  for (const auto& m : s.models)
    for (const auto& t : s.tools) {
      const Row* r = s.find(m, t);
      if (!r) continue;
      const bool ok = r->ok();
      o << csv_escape(m) << "," << t << "," << r->status << "," << r->stage << "," << r->error << ","
        << (ok ? std::to_string(r->faces()) : "") << "," << r->target_faces << ","
        << (ok ? fmt_g(r->num("quad_fraction")) : "") << "," << (ok ? std::to_string(r->irregular()) : "") << ","
        << (ok ? fmt_g(r->angle("median")) : "") << "," << (ok ? fmt_g(r->angle("mean")) : "") << ","
        << (ok ? fmt_g(r->angle("p95")) : "") << "," << (ok ? fmt_g(r->angle("max")) : "") << ","
        << (ok ? fmt_g(r->num("scaled_jacobian_min")) : "") << ","
        << (ok ? fmt_g(r->num("scaled_jacobian_mean")) : "") << "," << (ok ? fmt_g(r->num("hausdorff")) : "")
        << "," << (r->valid_quad_mesh ? 1 : 0) << "," << fmt_g(r->wall_seconds) << "," << fmt_g(r->cpu_seconds)
        << "," << fmt_g(r->peak_rss_mb) << ","
        << (t == kOurs ? "" : fmt_g(mean_deviation_ratio(r, s.find(m, kOurs))));
      for (const auto& st : stages) o << "," << fmt_g(stage_time(*r, st));
      o << "," << csv_escape(r->message) << "\n";
    }
  o << "\n# aggregates\ntool,models,ok,success_rate,mean_of_medians,mean_of_means,mean_of_p95,worst_max,"
       "worst_max_model,mean_face_ratio,mean_hausdorff,worst_hausdorff,total_wall_seconds,max_peak_rss_mb\n";
  for (const auto& a : s.aggregates)
    o << a.tool << "," << a.models - a.skipped << "," << a.ok << "," << fmt_g(a.success_rate) << ","
      << fmt_g(a.mean_of_medians) << "," << fmt_g(a.mean_of_means) << "," << fmt_g(a.mean_of_p95) << ","
      << fmt_g(a.worst_max) << "," << a.worst_max_model << "," << fmt_g(a.mean_face_ratio) << ","
      << fmt_g(a.mean_hausdorff) << "," << fmt_g(a.worst_hausdorff) << "," << fmt_g(a.total_wall_seconds)
      << "," << fmt_g(a.max_peak_rss_mb) << "\n";
  return o.str();
}

Json summary_json(const Summary& s) {
  auto num = [](double v) { return std::isnan(v) ? Json(nullptr) : Json(v); };
  Json rows = Json::array();
  for (const auto& r : s.rows) {
    Json j = r.to_json();
    if (r.tool != kOurs) j["ratio_mean_to_ours"] = num(mean_deviation_ratio(&r, s.find(r.model, kOurs)));
    rows.push_back(j);
  }
  Json aggs = Json::array();
  for (const auto& a : s.aggregates)
    aggs.push_back({{"tool", a.tool},
                    {"models", a.models - a.skipped},
                    {"ok", a.ok},
                    {"skipped", a.skipped},
                    {"success_rate", a.success_rate},
                    {"mean_of_medians", a.mean_of_medians},
                    {"mean_of_means", a.mean_of_means},
                    {"mean_of_p95", a.mean_of_p95},
                    {"worst_max", a.worst_max},
                    {"worst_max_model", a.worst_max_model},
                    {"worst_mean", a.worst_mean},
                    {"worst_mean_model", a.worst_mean_model},
                    {"mean_face_ratio", a.mean_face_ratio},
                    {"mean_irregular", a.mean_irregular},
                    {"mean_scaled_jacobian_min", a.mean_scaled_jacobian_min},
                    {"worst_scaled_jacobian_min", a.worst_scaled_jacobian_min},
                    {"mean_hausdorff", a.mean_hausdorff},
                    {"worst_hausdorff", a.worst_hausdorff},
                    {"total_wall_seconds", a.total_wall_seconds},
                    {"max_peak_rss_mb", a.max_peak_rss_mb}});
  Json ratios = Json::array();
  for (const auto& r : s.ratios)
    ratios.push_back({{"peer", r.peer},
                      {"common_models", r.common_models},
                      {"ratio_of_mean_of_means", num(r.ratio_of_mean_of_means)},
                      {"geometric_mean_ratio", num(r.geometric_mean_ratio)}});
  return {{"models", s.models}, {"tools", s.tools}, {"rows", rows},
          {"aggregates", aggs}, {"ratios", ratios}, {"notes", s.notes}};
}

Summary merge_summaries(const std::vector<Json>& summaries) {
  Summary s;
  for (const auto& j : summaries) {
    for (const auto& t : j.value("tools", std::vector<std::string>{}))
      if (std::find(s.tools.begin(), s.tools.end(), t) == s.tools.end()) s.tools.push_back(t);
    for (const auto& m : j.value("models", std::vector<std::string>{}))
      if (std::find(s.models.begin(), s.models.end(), m) == s.models.end()) s.models.push_back(m);
    // A later part's row for (model, tool) replaces an earlier one; other tools' rows stay, so an
    // ours-only run (--no-peers) and a peers-only run (--no-ours) merge into one side-by-side table.
    for (const auto& rj : j.value("rows", Json::array())) {
      Row r = Row::from_json(rj);
      auto same = std::find_if(s.rows.begin(), s.rows.end(),
                               [&](const Row& q) { return q.model == r.model && q.tool == r.tool; });
      if (same != s.rows.end())
        *same = std::move(r);
      else
        s.rows.push_back(std::move(r));
    }
    for (const auto& n : j.value("notes", std::vector<std::string>{}))
      if (std::find(s.notes.begin(), s.notes.end(), n) == s.notes.end()) s.notes.push_back(n);
  }
  finalize(s);
  return s;
}

void write_summary_files(const Summary& s, const std::string& dir, const std::string& title, const Json& extra) {
  fs::create_directories(dir);
  Json j = summary_json(s);
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  write_text_file_atomic((fs::path(dir) / "summary.json").string(), j.dump(2) + "\n");
  write_text_file_atomic((fs::path(dir) / "summary.csv").string(), summary_csv(s));
  write_text_file_atomic((fs::path(dir) / "summary.md").string(), summary_markdown(s, title));
}

}  // namespace rsp::pipeline::bench
