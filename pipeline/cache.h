// On-disk artifact cache: <root>/<stage>/<key>/ holding the artifact's files and manifest.json
// (stage, key, options, inputs, file hashes, timing). Entries are written to a temporary folder and
// renamed into place, so readers only ever see complete entries; an entry whose manifest is missing
// or whose files do not match their recorded SHA-256 is reported corrupt and recomputed.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "pipeline/json_util.h"

namespace rsp::pipeline {

constexpr const char* kManifestFormat = "rsp-cache-entry/1";

class ArtifactCache {
 public:
  explicit ArtifactCache(std::string root);

  const std::string& root() const { return root_; }
  std::string entry_dir(const std::string& stage, const std::string& key) const;

  enum class State { missing, valid, corrupt };
  struct Probe {
    State state = State::missing;
    std::string reason;  // why an entry is corrupt
    Json manifest;       // the manifest of a valid entry
  };
  // Checks an entry: manifest present and well-formed, stage/key match, every file present with
  // the recorded size and SHA-256.
  Probe probe(const std::string& stage, const std::string& key) const;

  // Writes a new entry: `write_files(tmp_dir)` creates the artifact files and returns their names;
  // the manifest (`manifest` plus "format", "stage", "key", "files") is written last, then the
  // folder is renamed into place. If a valid entry appeared meanwhile (another process), it is kept
  // and this one discarded. With `replace`, an existing entry is moved aside first (--force, corrupt).
  // Returns the manifest of the entry now in place. Throws Error(io) if the cache is unwritable.
  // Temporary folders older than an hour (left by killed processes) are removed on the way.
  Json store(const std::string& stage, const std::string& key, Json manifest,
             const std::function<std::vector<std::string>(const std::string& dir)>& write_files,
             bool replace);

  // Removes an entry (moved aside atomically first, so a concurrent reader never sees half of it).
  void discard(const std::string& stage, const std::string& key);

 private:
  std::string unique_sibling(const std::string& stage, const std::string& tag, const std::string& key) const;
  std::string root_;
};

}  // namespace rsp::pipeline
