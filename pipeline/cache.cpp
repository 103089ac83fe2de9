#include "pipeline/cache.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>

#include "core/error.h"
#include "core/hash.h"
#include "core/log.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {
std::atomic<unsigned> g_counter{0};

// Temporary / trash folders older than this were left by a killed process and are removed.
constexpr auto kStaleAge = std::chrono::hours(1);

void remove_stale_siblings(const fs::path& stage_dir) {
  std::error_code ec;
  auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(stage_dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::string name = it->path().filename().string();
    if (name.rfind(".tmp-", 0) != 0 && name.rfind(".trash-", 0) != 0) continue;
    std::error_code tec;
    auto t = fs::last_write_time(it->path(), tec);
    if (!tec && now - t > kStaleAge) {
      core::log_debug("cache: removing stale " + it->path().string());
      fs::remove_all(it->path(), tec);
    }
  }
}
}  // namespace

ArtifactCache::ArtifactCache(std::string root) : root_(std::move(root)) {}

std::string ArtifactCache::entry_dir(const std::string& stage, const std::string& key) const {
  return (fs::path(root_) / stage / key).string();
}

std::string ArtifactCache::unique_sibling(const std::string& stage, const std::string& tag,
                                          const std::string& key) const {
  auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  std::string name = "." + tag + "-" + key.substr(0, 16) + "-" + std::to_string(::getpid()) + "-" +
                     std::to_string(g_counter++) + "-" + std::to_string(ticks % 1000000007);
  return (fs::path(root_) / stage / name).string();
}

ArtifactCache::Probe ArtifactCache::probe(const std::string& stage, const std::string& key) const {
  Probe p;
  fs::path dir = entry_dir(stage, key);
  std::error_code ec;
  if (!fs::exists(dir, ec)) return p;
  p.state = State::corrupt;
  fs::path manifest_path = dir / "manifest.json";
  if (!fs::is_regular_file(manifest_path, ec)) {
    p.reason = "manifest.json missing";
    return p;
  }
  Json m;
  try {
    m = Json::parse(read_text_file(manifest_path.string(), int(ErrorCode::io)));
  } catch (const std::exception& e) {
    p.reason = std::string("manifest.json unreadable: ") + e.what();
    return p;
  }
  if (!m.is_object() || m.value("format", "") != kManifestFormat || m.value("stage", "") != stage ||
      m.value("key", "") != key || !m.contains("files") || !m["files"].is_object()) {
    p.reason = "manifest.json does not describe this entry";
    return p;
  }
  for (auto it = m["files"].begin(); it != m["files"].end(); ++it) {
    fs::path f = dir / it.key();
    if (!fs::is_regular_file(f, ec)) {
      p.reason = "file " + it.key() + " missing";
      return p;
    }
    const Json& info = it.value();
    if (!info.is_object() || !info.contains("bytes") || !info.contains("sha256")) {
      p.reason = "manifest entry for " + it.key() + " malformed";
      return p;
    }
    auto size = fs::file_size(f, ec);
    if (ec || !info["bytes"].is_number_unsigned() || size != info["bytes"].get<std::uint64_t>()) {
      p.reason = "file " + it.key() + " has the wrong size";
      return p;
    }
    try {
      if (core::sha256_file_hex(f.string()) != info["sha256"].get<std::string>()) {
        p.reason = "file " + it.key() + " does not match its SHA-256";
        return p;
      }
    } catch (const std::exception& e) {
      p.reason = std::string("file ") + it.key() + " unreadable: " + e.what();
      return p;
    }
  }
  p.state = State::valid;
  p.manifest = std::move(m);
  return p;
}

void ArtifactCache::discard(const std::string& stage, const std::string& key) {
  std::error_code ec;
  fs::path dir = entry_dir(stage, key);
  if (!fs::exists(dir, ec)) return;
  std::string trash = unique_sibling(stage, "trash", key);
  fs::rename(dir, trash, ec);
  if (ec) return;  // someone else moved it already
  fs::remove_all(trash, ec);
}

Json ArtifactCache::store(const std::string& stage, const std::string& key, Json manifest,
                          const std::function<std::vector<std::string>(const std::string&)>& write_files,
                          bool replace) {
  std::error_code ec;
  fs::path stage_dir = fs::path(root_) / stage;
  fs::create_directories(stage_dir, ec);
  if (ec) throw Error(ErrorCode::io, "cannot create cache directory " + stage_dir.string() + ": " + ec.message());
  remove_stale_siblings(stage_dir);
  fs::path tmp = unique_sibling(stage, "tmp", key);
  fs::create_directory(tmp, ec);
  if (ec) throw Error(ErrorCode::io, "cannot create " + tmp.string() + ": " + ec.message());
  try {
    std::vector<std::string> files = write_files(tmp.string());
    Json file_info = Json::object();
    for (const auto& name : files) {
      fs::path f = tmp / name;
      file_info[name] = {{"bytes", static_cast<std::uint64_t>(fs::file_size(f))},
                         {"sha256", core::sha256_file_hex(f.string())}};
    }
    manifest["format"] = kManifestFormat;
    manifest["stage"] = stage;
    manifest["key"] = key;
    manifest["files"] = file_info;
    write_text_file_atomic((tmp / "manifest.json").string(), manifest.dump(2) + "\n");
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  fs::path dest = entry_dir(stage, key);
  if (replace) discard(stage, key);
  // rename(2) of a directory fails if the destination is a non-empty directory: first writer wins.
  for (int attempt = 0; attempt < 3; ++attempt) {
    fs::rename(tmp, dest, ec);
    if (!ec) return manifest;
    Probe existing = probe(stage, key);
    if (existing.state == State::valid) {
      core::log_debug("cache: " + stage + "/" + key.substr(0, 12) + " written concurrently; keeping the existing entry");
      fs::remove_all(tmp, ec);
      return existing.manifest;
    }
    if (existing.state == State::corrupt) discard(stage, key);
  }
  fs::remove_all(tmp, ec);
  throw Error(ErrorCode::io, "cannot install cache entry " + dest.string());
}

}  // namespace rsp::pipeline
