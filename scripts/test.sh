#!/usr/bin/env bash
# Builds nadir in Release and runs the whole test suite (labels `unit` and `slow`), then the
# sanitizer stages (scripts/sanitize.sh: ASan+UBSan on the unit tests and the fuzz tests, TSan on
# the parallel simulator/engine tests; docs/reliability.md). NADIR_SKIP_SANITIZERS=1 skips those.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
echo "== release build and tests: $(( $(date +%s) - t0 )) s"
if [ "${NADIR_SKIP_SANITIZERS:-0}" != "1" ]; then
  bash scripts/sanitize.sh all
fi
