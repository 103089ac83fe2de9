#include "benchmarks/batch/peers.h"

#include <cstdlib>
#include <sstream>

#include "benchmarks/batch/subprocess.h"
#include "core/error.h"

namespace rsp::pipeline::bench {
using core::Error;
using core::ErrorCode;

std::vector<std::string> builtin_peer_names() { return {"quadriflow", "gmsh"}; }

Peer generic_peer(const std::string& name, const std::string& command_template) {
  if (name.empty()) throw Error(ErrorCode::bad_config, "peer: empty name in '" + name + "=" + command_template + "'");
  if (command_template.find("{output}") == std::string::npos)
    throw Error(ErrorCode::bad_config, "peer " + name + ": the command template has no {output}: " + command_template);
  Peer p;
  p.name = name;
  p.command = command_template;
  std::istringstream s(command_template);
  std::string first;
  s >> first;
  if (!first.empty() && first.find('{') == std::string::npos) p.requires_programs.push_back(first);
  return p;
}

Peer make_peer(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq != std::string::npos) return generic_peer(spec.substr(0, eq), spec.substr(eq + 1));
  Peer p;
  p.name = spec;
  if (spec == "quadriflow") {
    p.command = "blender -b --factory-startup --python {scripts}/blender_quadriflow.py -- {input} {output} {faces}";
    p.requires_programs = {"blender"};
    p.install_hint = "scripts/install_peers.sh (Debian package blender)";
  } else if (spec == "gmsh") {
    p.command = "python3 {scripts}/gmsh_quads.py {input} {output} {faces}";
    p.requires_programs = {"gmsh", "python3"};
    p.install_hint = "scripts/install_peers.sh (Debian package gmsh)";
  } else {
    throw Error(ErrorCode::bad_config, "unknown peer '" + spec + "' (built in: quadriflow, gmsh; or NAME=COMMAND with {input} {output} {faces})");
  }
  return p;
}

std::string peer_missing_note(const Peer& peer) {
  for (const auto& prog : peer.requires_programs)
    if (!executable_available(prog))
      return "skipped: " + prog + " not found" + (peer.install_hint.empty() ? "" : "; install with " + peer.install_hint);
  return "";
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string expand_command(const std::string& t, const std::string& input, const std::string& output,
                           int faces, const std::string& scripts_dir) {
  std::string out;
  for (size_t i = 0; i < t.size();) {
    auto try_token = [&](const char* tok, const std::string& value) {
      const size_t n = std::char_traits<char>::length(tok);
      if (t.compare(i, n, tok) != 0) return false;
      out += value;
      i += n;
      return true;
    };
    if (try_token("{input}", shell_quote(input)) || try_token("{output}", shell_quote(output)) ||
        try_token("{faces}", std::to_string(faces)) || try_token("{scripts}", shell_quote(scripts_dir)))
      continue;
    out += t[i++];
  }
  return out;
}

std::string default_peer_scripts_dir() {
  if (const char* env = std::getenv("RSP_PEER_SCRIPTS"); env && *env) return env;
  return std::string(RSP_SOURCE_DIR) + "/scripts/peers";
}

}  // namespace rsp::pipeline::bench
