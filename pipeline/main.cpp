// rsp-remesh: command-line entry point (see pipeline/cli.h). Never crashes: every exception maps to
// an exit status (sysexits.h style, design/ARCHITECTURE.md "Conventions").
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "pipeline/cli.h"

int main(int argc, char** argv) {
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    return rsp::pipeline::run_cli(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "error: internal error (unknown exception)\n");
  }
  return 70;
}
