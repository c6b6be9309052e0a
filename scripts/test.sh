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
# The sanitizer stages are opt-in (NADIR_SANITIZERS=1): they are clean, but from a clean clone they
# take ~17 minutes on 2 cores (ASan+UBSan build 741 s, its tests 184–200 s + fuzz 73–96 s, TSan 128 s) on top
# of the ~9.5 minutes above, which leaves too little of CI's 30 minutes (docs/reliability.md).
if [ "${NADIR_SANITIZERS:-0}" = "1" ]; then
  bash scripts/sanitize.sh all
fi
echo "== total: $(( $(date +%s) - t0 )) s"
