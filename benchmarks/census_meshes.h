// The default mesh list of the census programs: spot, fandisk and every shared MAMBO model
// (../shared/data/meshes), sorted by path.
#pragma once
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace rsp::bench {

inline std::vector<std::string> default_census_meshes(const std::string& dir) {
  std::vector<std::string> paths = {dir + "/spot.obj", dir + "/fandisk.obj"};
  std::vector<std::string> mambo;
  if (std::filesystem::is_directory(dir + "/mambo"))
    for (const auto& entry : std::filesystem::directory_iterator(dir + "/mambo"))
      if (entry.path().extension() == ".obj") mambo.push_back(entry.path().string());
  std::sort(mambo.begin(), mambo.end());
  paths.insert(paths.end(), mambo.begin(), mambo.end());
  return paths;
}

}  // namespace rsp::bench
