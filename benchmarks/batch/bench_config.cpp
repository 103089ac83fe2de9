#include "benchmarks/batch/bench_config.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"

namespace rsp::pipeline::bench {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {
std::string resolve(const std::string& p, const std::string& base) {
  if (p.empty() || fs::path(p).is_absolute() || base.empty()) return p;
  return (fs::path(base) / p).lexically_normal().string();
}
}  // namespace

BenchConfig parse_bench_config(const Json& j, const std::string& base, const std::string& source) {
  if (!j.is_object()) throw Error(ErrorCode::bad_config, source + ": expected a JSON object");
  static const std::set<std::string> known = {"manifest", "output_dir", "rsp_remesh", "rsp_config",
                                              "target_faces", "time_limit_seconds", "peer_time_limit_seconds",
                                              "set", "cache", "peers", "peer_scripts_dir", "run_ours", "gate", "resume",
                                              "description"};
  BenchConfig c;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const std::string where = source + ": " + k;
    if (!known.count(k)) throw Error(ErrorCode::bad_config, where + ": unknown key");
    const Json& v = it.value();
    auto str = [&]() {
      if (!v.is_string()) throw Error(ErrorCode::bad_config, where + ": must be a string, got " + describe_json_value(v));
      return v.get<std::string>();
    };
    auto num = [&](double lo) {
      if (!v.is_number() || v.get<double>() < lo)
        throw Error(ErrorCode::bad_config, where + ": must be a number >= " + std::to_string(lo) + ", got " + describe_json_value(v));
      return v.get<double>();
    };
    auto boolean = [&]() {
      if (!v.is_boolean()) throw Error(ErrorCode::bad_config, where + ": must be true or false, got " + describe_json_value(v));
      return v.get<bool>();
    };
    auto strings = [&]() {
      if (!v.is_array()) throw Error(ErrorCode::bad_config, where + ": must be an array of strings");
      std::vector<std::string> out;
      for (const auto& e : v) {
        if (!e.is_string()) throw Error(ErrorCode::bad_config, where + ": must be an array of strings");
        out.push_back(e.get<std::string>());
      }
      return out;
    };
    if (k == "manifest") c.manifest = resolve(str(), base);
    else if (k == "output_dir") c.output_dir = resolve(str(), base);
    else if (k == "rsp_remesh") c.rsp_remesh = resolve(str(), base);
    else if (k == "rsp_config") c.rsp_config = resolve(str(), base);
    else if (k == "peer_scripts_dir") c.peer_scripts_dir = resolve(str(), base);
    else if (k == "gate") c.gate = resolve(str(), base);
    else if (k == "description") str();
    else if (k == "target_faces") {
      if (!v.is_number_integer() || v.get<long>() < 1)
        throw Error(ErrorCode::bad_config, where + ": must be a positive integer, got " + describe_json_value(v));
      c.target_faces = v.get<int>();
    } else if (k == "time_limit_seconds") c.time_limit_seconds = num(0);
    else if (k == "peer_time_limit_seconds") c.peer_time_limit_seconds = num(0);
    else if (k == "cache") c.cache = boolean();
    else if (k == "run_ours") c.run_ours = boolean();
    else if (k == "resume") c.resume = boolean();
    else if (k == "set") {
      c.set = strings();
      for (const auto& s : c.set)
        if (s.find('=') == std::string::npos) throw Error(ErrorCode::bad_config, where + ": '" + s + "' is not KEY=VALUE");
    } else if (k == "peers") {
      c.peers = strings();
      for (const auto& p : c.peers) make_peer(p);  // validates
    }
  }
  return c;
}

BenchConfig read_bench_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::missing_input, "cannot read benchmark config " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_bench_config(parse_json_strict(ss.str(), path), fs::absolute(path).parent_path().string(), path);
}

std::string default_rsp_remesh() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path cand : {self.parent_path() / "../../pipeline/rsp-remesh", self.parent_path() / "rsp-remesh"}) {
      if (fs::exists(cand, ec)) return fs::weakly_canonical(cand, ec).string();
    }
  }
  return "rsp-remesh";
}

}  // namespace rsp::pipeline::bench
