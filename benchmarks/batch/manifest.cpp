#include "benchmarks/batch/manifest.h"

#include <algorithm>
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
bool is_mesh_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl";
}
}  // namespace

std::vector<ManifestEntry> parse_manifest(const std::string& text, const std::string& base_dir,
                                          const std::string& source_name) {
  std::vector<ManifestEntry> out;
  std::set<std::string> names;
  std::istringstream lines(text);
  std::string line;
  int line_no = 0;
  while (std::getline(lines, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream tokens(line);
    std::string tok;
    ManifestEntry e;
    bool first = true;
    const std::string where = source_name + ":" + std::to_string(line_no) + ": ";
    while (tokens >> tok) {
      if (first) {
        fs::path p(tok);
        e.path = (p.is_absolute() || base_dir.empty() ? p : fs::path(base_dir) / p).lexically_normal().string();
        e.name = p.stem().string();
        first = false;
        continue;
      }
      const auto eq = tok.find('=');
      if (eq == std::string::npos)
        throw Error(ErrorCode::bad_config, where + "expected key=value after the path, got '" + tok + "'");
      const std::string key = tok.substr(0, eq), value = tok.substr(eq + 1);
      if (key == "name") {
        if (value.empty()) throw Error(ErrorCode::bad_config, where + "empty name");
        e.name = value;
      } else if (key == "faces") {
        size_t used = 0;
        long v = 0;
        try {
          v = std::stol(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != value.size() || v <= 0 || v > 100000000)
          throw Error(ErrorCode::bad_config, where + "faces must be a positive integer, got '" + value + "'");
        e.target_faces = static_cast<int>(v);
      } else {
        throw Error(ErrorCode::bad_config, where + "unknown key '" + key + "' (known: name, faces)");
      }
    }
    if (first) continue;  // blank or comment line
    if (!names.insert(e.name).second)
      throw Error(ErrorCode::bad_config, where + "model name '" + e.name + "' appears twice (use name=...)");
    out.push_back(e);
  }
  return out;
}

std::vector<ManifestEntry> manifest_from_folder(const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& de : fs::directory_iterator(dir))
    if (de.is_regular_file() && is_mesh_file(de.path())) files.push_back(de.path());
  std::sort(files.begin(), files.end());
  std::vector<ManifestEntry> out;
  std::set<std::string> names;
  for (const auto& f : files) {
    ManifestEntry e;
    e.path = fs::absolute(f).lexically_normal().string();
    e.name = f.stem().string();
    if (!names.insert(e.name).second) e.name = f.filename().string();  // a.obj and a.off
    out.push_back(e);
  }
  if (out.empty()) throw Error(ErrorCode::bad_input_data, "folder " + dir + " holds no .obj/.off/.ply/.stl mesh");
  return out;
}

std::vector<ManifestEntry> read_manifest(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCode::missing_input, "manifest " + path + " does not exist");
  if (fs::is_directory(path, ec)) return manifest_from_folder(path);
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::io, "cannot read manifest " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string base = fs::absolute(path).parent_path().string();
  auto entries = parse_manifest(ss.str(), base, path);
  if (entries.empty()) throw Error(ErrorCode::bad_config, "manifest " + path + " lists no model");
  return entries;
}

}  // namespace rsp::pipeline::bench
