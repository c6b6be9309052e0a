#!/usr/bin/env bash
# Builds nadir in Release and runs the whole test suite (labels `unit` and `slow`), then the
# sanitizer stages (scripts/sanitize.sh: ASan+UBSan on the unit tests and the fuzz tests, TSan on
# the parallel simulator/engine tests; docs/reliability.md) unless NADIR_SANITIZERS=0.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
# NADIR_PYTHON=ON: the Python module and its pytest suite are required, never silently skipped.
# A new build folder (a clean clone, CI): Ninja and unity batches (scripts/new_build_opts.sh).
source scripts/new_build_opts.sh
mapfile -t opts < <(new_build_opts build)
cmake -S . -B build "${opts[@]}" -DCMAKE_BUILD_TYPE=Release -DNADIR_PYTHON=ON
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
echo "== release build and tests: $(( $(date +%s) - t0 )) s"
# The sanitizer stages (docs/reliability.md, "Timings": this whole script took 2714 s on 2 cores
# from a clean clone at d4b0be9, before Ninja and unity builds; TBD(lead) after); NADIR_SANITIZERS=0
# skips them for a quick local run.
if [ "${NADIR_SANITIZERS:-1}" = "1" ]; then
  bash scripts/sanitize.sh all
fi
echo "== total: $(( $(date +%s) - t0 )) s"
