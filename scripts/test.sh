#!/usr/bin/env bash
# Builds nadir in Release and runs the whole test suite (labels `unit` and `slow`).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
