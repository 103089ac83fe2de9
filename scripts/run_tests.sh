#!/usr/bin/env bash
# Quick start (2): installs the Debian dependencies, builds everything (Release) in build/, and runs
# the whole test suite with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2
