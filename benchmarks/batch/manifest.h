// The list of models of a benchmark run: a manifest file or a folder of meshes (issue 7).
// Manifest: one model per line, "PATH [name=NAME] [faces=N]"; '#' starts a comment; PATH relative
// to the manifest's folder. Folder: every .obj/.off/.ply/.stl in it (not recursive), sorted by name.
#pragma once
#include <string>
#include <vector>

namespace rsp::pipeline::bench {

struct ManifestEntry {
  std::string name;      // unique within the manifest (default: file stem)
  std::string path;      // absolute (or as given when the manifest path was relative)
  int target_faces = 0;  // 0: the run's target
};

// Throws core::Error(bad_config) naming file and line for a malformed line, an unknown key, a bad
// faces value or a repeated name; Error(missing_input) when `path` does not exist. A listed mesh
// that does not exist is not an error here: its run fails and becomes a row.
std::vector<ManifestEntry> read_manifest(const std::string& path);
std::vector<ManifestEntry> parse_manifest(const std::string& text, const std::string& base_dir,
                                          const std::string& source_name);
std::vector<ManifestEntry> manifest_from_folder(const std::string& dir);

}  // namespace rsp::pipeline::bench
