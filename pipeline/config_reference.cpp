#include "pipeline/config_reference.h"

#include <sstream>

#include "pipeline/config.h"

namespace rsp::pipeline {
namespace {

std::string default_text(const OptionSpec& s) {
  return s.default_value.is_null() ? std::string("—") : "`" + s.default_value.dump() + "`";
}

std::string type_text(const OptionSpec& s) {
  std::string t = option_kind_name(s.kind);
  if (s.kind == OptionKind::enumeration) {
    t += ": ";
    for (std::size_t i = 0; i < s.choices.size(); ++i) t += (i ? ", " : "") + ("`\"" + s.choices[i] + "\"`");
  }
  if ((s.kind == OptionKind::integer || s.kind == OptionKind::number || s.kind == OptionKind::integer_pairs) &&
      (s.range.min || s.range.max)) {
    t += ", " + s.range.describe();
  }
  return t;
}

void table(std::ostringstream& os, const OptionSchema& schema, const std::string& prefix) {
  os << "| key | type | default | description |\n|---|---|---|---|\n";
  for (const auto& s : schema.specs()) {
    os << "| `" << prefix << s.key << "` | " << type_text(s) << " | " << default_text(s) << " | " << s.doc
       << " |\n";
  }
  os << "\n";
}

}  // namespace

std::string config_reference_markdown(const StageRegistry& registry) {
  std::ostringstream os;
  os << "# rsp-remesh configuration reference\n\n"
     << "Generated from the option tables by `rsp-remesh --config-reference`; do not edit by hand.\n\n"
     << "A config is a JSON object. Unknown keys, wrong types, out-of-range values and unknown enum\n"
     << "strings are errors (exit status 78) naming the JSON path, with a \"did you mean\" hint for typos.\n"
     << "Relative paths are resolved against the config file's directory; paths given on the command\n"
     << "line (`--input`, `--output`, `--cache-dir`, `--set` of a path) against the current directory.\n"
     << "Any key can be overridden with `--set KEY=VALUE`, e.g. `--set stages.load.normalize=false`.\n"
     << "`rsp-remesh --print-config` prints the fully resolved config (defaults filled in).\n\n"
     << "## Top level\n\n";
  table(os, top_level_schema(), "");
  os << "## target\n\nExactly one of the two keys (default `{\"faces\": " << TargetSpec{}.faces << "}`).\n\n";
  table(os, target_schema(), "target.");
  os << "## cache\n\nArtifacts are cached under `<dir>/<stage>/<key>/` (key = SHA-256 of the stage name,\n"
     << "version, options and input keys). `--no-cache`, `--force STAGE`, `--until STAGE` control it.\n\n";
  table(os, cache_schema(), "cache.");
  os << "## stages\n\n";
  for (const auto& s : registry.stages()) {
    os << "### " << s.name << "\n\n" << s.doc << "\n\n";
    table(os, *s.options, "stages." + s.name + ".");
  }
  return os.str();
}

}  // namespace rsp::pipeline
