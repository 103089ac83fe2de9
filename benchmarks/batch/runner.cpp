#include "benchmarks/batch/runner.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/mesh_io.h"

namespace rsp::pipeline::bench {
namespace fs = std::filesystem;

namespace {
void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e;
}

void progress(const std::string& line) {
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

// Every finished row is stored beside its outputs, so an interrupted run can be resumed.
void store_row(const Row& r, const fs::path& dir) {
  try {
    write_text_file_atomic((dir / "row.json").string(), r.to_json().dump(2) + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rsp-bench: cannot store %s: %s\n", (dir / "row.json").string().c_str(), e.what());
  }
}

bool resume_row(const BenchConfig& c, const fs::path& dir, int target, Summary& s) {
  if (!c.resume) return false;
  std::ifstream in(dir / "row.json");
  if (!in) return false;
  try {
    Row r = Row::from_json(Json::parse(in));
    if (r.target_faces != target) return false;
    s.rows.push_back(r);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::string row_line(const Row& r) {
  char buf[256];
  if (r.ok())
    std::snprintf(buf, sizeof buf, "ok, %d faces (target %d), angle deviation median %.2f / mean %.2f / max %.1f deg, %.1f s, %.0f MB",
                  r.faces(), r.target_faces, r.angle("median"), r.angle("mean"), r.angle("max"), r.wall_seconds, r.peak_rss_mb);
  else
    std::snprintf(buf, sizeof buf, "%s%s%s: %.160s (%.1f s)", r.status.c_str(), r.stage.empty() ? "" : " in ",
                  r.stage.c_str(), r.message.c_str(), r.wall_seconds);
  return buf;
}
}  // namespace

std::vector<std::string> rsp_command(const BenchConfig& c, const ManifestEntry& e, int target,
                                     const std::string& output) {
  std::vector<std::string> argv = {c.rsp_remesh.empty() ? default_rsp_remesh() : c.rsp_remesh};
  if (!c.rsp_config.empty()) argv.push_back(c.rsp_config);
  argv.insert(argv.end(), {"--input", e.path, "--output", output, "--set", "target.faces=" + std::to_string(target)});
  for (const auto& s : c.set) argv.insert(argv.end(), {"--set", s});
  if (c.cache) argv.insert(argv.end(), {"--cache-dir", (fs::path(c.output_dir) / "cache").string()});
  else argv.push_back("--no-cache");
  return argv;
}

Summary run_benchmark(const BenchConfig& c, const std::vector<ManifestEntry>& entries) {
  Summary s;
  std::vector<Peer> peers;
  for (const auto& spec : c.peers) peers.push_back(make_peer(spec));
  if (c.run_ours) s.tools.push_back(kOurs);
  std::vector<std::string> missing(peers.size());
  for (size_t i = 0; i < peers.size(); ++i) {
    s.tools.push_back(peers[i].name);
    missing[i] = peer_missing_note(peers[i]);
    if (!missing[i].empty()) {
      s.notes.push_back(peers[i].name + " " + missing[i]);
      progress("rsp-bench: peer " + peers[i].name + " " + missing[i]);
    }
  }
  const std::string scripts = c.peer_scripts_dir.empty() ? default_peer_scripts_dir() : c.peer_scripts_dir;
  const double peer_limit = c.peer_time_limit_seconds > 0 ? c.peer_time_limit_seconds : c.time_limit_seconds;
  const int n = static_cast<int>(entries.size());
  for (int i = 0; i < n; ++i) {
    const ManifestEntry& e = entries[i];
    s.models.push_back(e.name);
    const int target = e.target_faces > 0 ? e.target_faces : c.target_faces;
    const fs::path model_dir = fs::path(c.output_dir) / "models" / e.name;
    const std::string tag = "[" + std::to_string(i + 1) + "/" + std::to_string(n) + "] " + e.name + " ";
    const fs::path ours_dir = model_dir / kOurs;
    if (c.run_ours && resume_row(c, ours_dir, target, s)) {
      progress(tag + kOurs + " (resumed): " + row_line(s.rows.back()));
    } else if (c.run_ours) {
      const fs::path& dir = ours_dir;
      fs::create_directories(dir);
      const std::string out = (dir / "out.obj").string();
      for (const char* f : {"out.obj", "out.report.json", "out.metrics.json"}) remove_quietly(dir / f);
      progress(tag + kOurs + " ...");
      const std::string log = (dir / "log.txt").string();
      const ProcessResult p = run_process(rsp_command(c, e, target, out), c.time_limit_seconds, log);
      s.rows.push_back(rsp_row(e.name, target, p, c.time_limit_seconds, out, log));
      store_row(s.rows.back(), dir);
      progress(tag + kOurs + ": " + row_line(s.rows.back()));
    }
    std::string peer_input = e.path;
    for (size_t k = 0; k < peers.size(); ++k) {
      const Peer& peer = peers[k];
      if (!missing[k].empty()) {
        s.rows.push_back(skipped_row(e.name, peer.name, missing[k]));
        continue;
      }
      const fs::path dir = model_dir / peer.name;
      fs::create_directories(dir);
      const std::string out = (dir / "out.obj").string(), log = (dir / "log.txt").string();
      if (resume_row(c, dir, target, s)) {
        progress(tag + peer.name + " (resumed): " + row_line(s.rows.back()));
        continue;
      }
      remove_quietly(out);
      if (lower_ext(peer_input) != ".obj") {  // peers read OBJ: convert once per model
        const std::string conv = (model_dir / "input.obj").string();
        try {
          core::write_obj(conv, core::read_mesh(e.path));
          peer_input = conv;
        } catch (const std::exception& ex) {
          Row r = skipped_row(e.name, peer.name, "");
          r.status = "failed";
          r.stage = "convert";
          r.message = std::string("cannot convert the input to OBJ: ") + ex.what();
          s.rows.push_back(r);
          progress(tag + peer.name + ": " + row_line(r));
          continue;
        }
      }
      progress(tag + peer.name + " ...");
      const std::string cmd = expand_command(peer.command, peer_input, out, target, scripts);
      const ProcessResult p = run_process({"/bin/sh", "-c", cmd}, peer_limit, log);
      s.rows.push_back(peer_row(e.name, peer.name, target, p, peer_limit, e.path, out, log));
      store_row(s.rows.back(), dir);
      progress(tag + peer.name + ": " + row_line(s.rows.back()));
    }
  }
  finalize(s);
  return s;
}

}  // namespace rsp::pipeline::bench
