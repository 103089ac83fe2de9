#!/usr/bin/env bash
# Installs the peer remeshers that rsp-bench compares against (docs/benchmarks.md), from Debian
# packages: blender (QuadriFlow, bpy.ops.object.quadriflow_remesh; Blender 3.4 on Debian 12) and
# gmsh (4.8; surface reparametrization + recombination). Not part of CI (scripts/install_deps.sh):
# rsp-bench skips a peer that is not installed, with a note in the summary.
# Idempotent; uses sudo when not root.
set -euo pipefail

PACKAGES=(blender gmsh python3)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "install_peers: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q >&2
  $SUDO apt-get install -y -q "${missing[@]}" >&2
else
  echo "install_peers: all ${#PACKAGES[@]} packages present" >&2
fi

blender --version 2>/dev/null | head -1 >&2 || true
gmsh --version 2>&1 | head -1 | sed 's/^/gmsh /' >&2 || true
