#!/usr/bin/env bash
# Builds nadir in Release and runs the whole test suite (labels `unit` and `slow`), then the
# sanitizer stages (scripts/sanitize.sh: ASan+UBSan on the unit tests and the fuzz tests, TSan on
# the parallel simulator/engine tests; docs/reliability.md) when NADIR_SANITIZERS=1.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
echo "== release build and tests: $(( $(date +%s) - t0 )) s"
# The sanitizer stages are opt-in until they have been run clean end to end on the CI machine
# within its 30-minute budget (docs/reliability.md): NADIR_SANITIZERS=1 bash scripts/test.sh.
if [ "${NADIR_SANITIZERS:-0}" = "1" ]; then
  bash scripts/sanitize.sh all
fi
