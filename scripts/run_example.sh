#!/usr/bin/env bash
# Quick start (1): installs the Debian dependencies, builds rsp-remesh (Release) in build/, and runs it
# on the bundled example (examples/spot.obj with examples/spot.json). Prints where the output went.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target rsp-remesh
build/pipeline/rsp-remesh examples/spot.json
echo "run_example: output in $(pwd)/out/spot_out.obj (report: out/spot_out.report.json)"
