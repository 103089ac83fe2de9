// Peer remeshers for rsp-bench (issue 7): a peer is a shell command template with the placeholders
// {input} {output} {faces} (and {scripts}, the folder of scripts/peers). Built in: "quadriflow"
// (Blender's QuadriFlow, scripts/peers/blender_quadriflow.py) and "gmsh" (gmsh recombination,
// scripts/peers/gmsh_quads.py). A peer whose programs are not installed is skipped with a note.
#pragma once
#include <string>
#include <vector>

namespace rsp::pipeline::bench {

struct Peer {
  std::string name;
  std::string command;                // template
  std::vector<std::string> requires_programs;  // checked with executable_available
  std::string install_hint;           // shown in the skip note
};

// "quadriflow", "gmsh", or NAME=TEMPLATE (generic; requires the template's first word).
// Throws core::Error(bad_config) for an unknown built-in name or a template without {output}.
Peer make_peer(const std::string& spec);
Peer generic_peer(const std::string& name, const std::string& command_template);
std::vector<std::string> builtin_peer_names();

// Empty when every required program is found, else a note naming the missing one.
std::string peer_missing_note(const Peer& peer);

// The command with placeholders replaced by shell-quoted values (for /bin/sh -c).
std::string expand_command(const std::string& command_template, const std::string& input,
                           const std::string& output, int faces, const std::string& scripts_dir);
std::string shell_quote(const std::string& s);

// Folder holding blender_quadriflow.py and gmsh_quads.py: $RSP_PEER_SCRIPTS, else the source
// tree's scripts/peers.
std::string default_peer_scripts_dir();

}  // namespace rsp::pipeline::bench
