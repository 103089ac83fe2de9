#include "pipeline/output_file.h"

#include <unistd.h>

#include <cctype>
#include <filesystem>

#include "core/error.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

void write_output_file(const std::string& path,
                       const std::function<void(const std::string& tmp_path, const std::string& ext)>& write) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".obj" && ext != ".ply")
    throw Error(ErrorCode::bad_config, "output: unsupported extension '" + ext + "' (use .obj or .ply)");
  const std::string tmp = (fs::path(path).parent_path() /
                           (".tmp-" + std::to_string(::getpid()) + "-" + fs::path(path).filename().string()))
                              .string();
  try {
    write(tmp, ext);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(ErrorCode::io, "cannot write output " + path + ": " + ec.message());
  }
}

}  // namespace rsp::pipeline
