#!/usr/bin/env bash
# Installs rsp-remesh's build dependencies from Debian packages (Debian 12).
# Idempotent: packages already installed are skipped; uses sudo when not root.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev          # Eigen 3.4
  libcgal-dev            # CGAL 5.5 (header-only; pulls GMP, MPFR, Boost)
  libopenmesh-dev        # OpenMesh 9
  nlohmann-json3-dev     # nlohmann_json 3.11
  libgtest-dev           # GoogleTest
  libbenchmark-dev       # Google Benchmark
  libsuitesparse-dev     # CHOLMOD, UMFPACK
  libopenblas0-pthread libopenblas-pthread-dev  # BLAS for CHOLMOD supernodal (rsp KKT Schur path, 5x at 50k)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present" >&2
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q >&2
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
