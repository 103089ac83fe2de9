// Convergence study like paper Fig. 24 (issue 4): features (none: smooth) -> frame_field -> rsp ->
// cut -> integrate on successive Loop subdivision levels of a shared mesh; prints the error measures
// of paper 6.3 per level and their fitted log-log slopes against the mean edge length.
// Usage: rsp_fig24_census [--midpoint] [mesh first_level last_level] ...
//   default: decimated-knight.off 0 3 and spot.obj 0 2 (../shared/data/meshes).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "core/mesh_io.h"
#include "stages/integrate/refinement_study.h"

int main(int argc, char** argv) {
  using namespace rsp;
  struct Job {
    std::string path;
    int first, last;
  };
  std::vector<Job> jobs;
  stages::RefinementStudyOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--midpoint") {
      opt.scheme = core::SubdivisionScheme::midpoint;
    } else if (i + 2 < argc) {
      jobs.push_back({a, std::stoi(argv[i + 1]), std::stoi(argv[i + 2])});
      i += 2;
    } else {
      std::fprintf(stderr, "usage: rsp_fig24_census [--midpoint] [mesh first_level last_level] ...\n");
      return 64;
    }
  }
  const std::string dir = RSP_SHARED_DATA_DIR;
  if (jobs.empty()) jobs = {{dir + "/decimated-knight.off", 0, 3}, {dir + "/spot.obj", 0, 2}};
  int status = 0;
  for (const Job& job : jobs) {
    std::printf("%s, %s subdivision levels %d..%d\n", job.path.c_str(),
                opt.scheme == core::SubdivisionScheme::loop ? "Loop" : "midpoint", job.first, job.last);
    try {
      opt.first_level = job.first;
      opt.last_level = job.last;
      const auto levels = stages::refinement_study(core::read_mesh(job.path), opt);
      std::printf("%s\n", stages::format_refinement_table(levels).c_str());
    } catch (const std::exception& e) {
      std::printf("FAILED: %s\n\n", e.what());
      status = 1;
    }
    std::fflush(stdout);
  }
  return status;
}
