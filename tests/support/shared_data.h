// Access to the shared test meshes (../shared/data/meshes; only spot and MAMBO models are in the repo).
// Tests that need one skip, with the path in the message, when the shared folder is not there.
#pragma once
#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace rsp::testing {

inline std::string shared_mesh_path(const std::string& name) { return std::string(RSP_SHARED_DATA_DIR) + "/" + name; }
inline bool shared_mesh_exists(const std::string& name) { return std::ifstream(shared_mesh_path(name)).good(); }

}  // namespace rsp::testing

// Skips the current test unless the shared mesh `name` exists.
#define RSP_REQUIRE_SHARED_MESH(name)                                                          \
  do {                                                                                         \
    if (!::rsp::testing::shared_mesh_exists(name))                                             \
      GTEST_SKIP() << "shared mesh missing: " << ::rsp::testing::shared_mesh_path(name);       \
  } while (0)
