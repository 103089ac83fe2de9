// Writes a final output file atomically: the writer fills a temporary file next to the destination,
// which is then renamed into place, so a reader never sees a half-written output.
#pragma once
#include <functional>
#include <string>

namespace rsp::pipeline {

// `write(tmp_path)` writes the file for the output's format; `ext` is the lower-case extension
// of `path` (".obj", ".ply"). Throws Error(bad_config) for other extensions, Error(io) when the
// file cannot be moved into place; the temporary file never stays behind.
void write_output_file(const std::string& path,
                       const std::function<void(const std::string& tmp_path, const std::string& ext)>& write);

}  // namespace rsp::pipeline
