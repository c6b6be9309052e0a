#!/usr/bin/env bash
# Sanitizer stages of CI (docs/reliability.md), called by scripts/test.sh after the Release suite.
#   asan: AddressSanitizer + UndefinedBehaviorSanitizer (-O1, assertions on) build of the `nadir`
#         binary and the test programs (the product instrumented, the test files plain: see
#         tests/CMakeLists.txt); runs every test labelled `unit` and the fuzz tests.
#   tsan: ThreadSanitizer (-O1) build of nadir_tsan_tests (the thread-safety tests only); runs the
#         thread-safety tests (concurrent callers on shared models, checkers, sources), by name.
# Any sanitizer report fails the stage: reports abort (halt_on_error, no recovery from UBSan),
# leaks change the exit code, and the CLI tests compare exit codes, so a report in a `nadir`
# child process fails its test too.
# Usage: bash scripts/sanitize.sh [asan|tsan|all]   (NADIR_JOBS overrides the parallelism)
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${NADIR_JOBS:-$(nproc)}"
STAGE="${1:-all}"

# Debug build type with -O1 -g1 (line tables for the reports): assertions (Eigen's bounds checks included) stay on, and -O1 keeps
# the sanitized test suite fast enough for CI. No benchmarks.
# No Python module: an instrumented extension would need the sanitizer runtime preloaded into the
# interpreter; the module's code paths are the libraries', which these stages check directly.
common=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DNADIR_BUILD_BENCH=OFF -DNADIR_PYTHON=OFF)
# A new build folder (a clean clone, CI): Ninja and unity batches (scripts/new_build_opts.sh).
source scripts/new_build_opts.sh

stage_time() { echo "== $1: $(( $(date +%s) - $2 )) s"; }

# UBSan without three of its checks, each covered by ASan or the hardware: `null` (a null
# dereference is a SEGV that ASan reports with its stack), `object-size` (ASan checks every access
# against the real bounds of heap, stack and global objects) and `alignment` (x86 performs
# unaligned scalar and unaligned-vector accesses correctly; an aligned vector access at a bad
# address faults and ASan reports it). Together they doubled the compile time of every file
# (26 s → 14.5 s for tests/sim/test_case_io.cpp), which CI's 30 minutes could not afford.
run_asan() {
  local t0; t0=$(date +%s)
  local opts; mapfile -t opts < <(new_build_opts build-asan)
  cmake -S . -B build-asan "${opts[@]}" "${common[@]}" -DNADIR_SANITIZE=address,undefined \
        "-DCMAKE_CXX_FLAGS=-fno-sanitize-recover=all -fno-sanitize=null,alignment,object-size"
  # Every test program with `unit` tests (a program not built leaves only an unlabelled
  # <program>_NOT_BUILT placeholder, which `-L unit` would skip without a word), and the fuzz tests' programs.
  cmake --build build-asan -j"$JOBS" --target nadir nadir_core_tests nadir_stl_tests nadir_sim_tests \
        nadir_engine_tests nadir_plot_tests nadir_report_tests nadir_apps_tests nadir_stl_slow nadir_sim_slow
  stage_time "asan build" "$t0"; t0=$(date +%s)
  # No detect_stack_use_after_return: ASan's fake stack frames are not aligned to 64 bytes
  # (llvm/llvm-project#152819, fixed in 2025, after the libsanitizer of GCC 12), so with
  # -march=native an AVX-512 spill to an over-aligned local faults (seen: a SEGV in
  # ScenarioFiles.ExtremeFiniteValuesRoundTripThroughCsvWhenUnbounded, gone with the option off).
  ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=0" \
  UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
    ctest --test-dir build-asan -L unit --output-on-failure --no-tests=error -j"$JOBS" --timeout 900
  stage_time "asan tests (label unit)" "$t0"; t0=$(date +%s)
  # The fuzz tests of the readers (label slow) under the sanitizers too, with 2·10^4 inputs each
  # (the Release stage runs 10^5): an input costs 10-30x more here, and 10^5 took 301 s of the
  # 45-minute CI budget once the PSS/E readers joined (2026-12-17), against about 60 s now.
  NADIR_FUZZ_INPUTS=20000 \
  ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
    ctest --test-dir build-asan -L slow -R '^Fuzz' --output-on-failure --no-tests=error -j"$JOBS" --timeout 1200
  stage_time "asan fuzz tests" "$t0"
}

# Thread-safety tests whose threads are std::threads (TSan sees their start and join): two
# callers sharing one checker, bisection, trajectory, scenario source or CVODE set-up. oneTBB is
# held to one thread per caller there: Debian's libtbb is not instrumented, so TSan cannot see
# how a task passes from one TBB thread to another and flags even a correct parallel_for as a
# race (docs/reliability.md, "ThreadSanitizer and oneTBB"); tests running on TBB workers are
# therefore not run under TSan, and no suppression is needed.
TSAN_TESTS='^(Concurrency\.|RandomScenarios\.Concurrent|CvodeIntegrator\.RunsAreDeterministic)'

run_tsan() {
  local t0; t0=$(date +%s)
  local opts; mapfile -t opts < <(new_build_opts build-tsan)
  cmake -S . -B build-tsan "${opts[@]}" "${common[@]}" -DNADIR_SANITIZE=thread
  cmake --build build-tsan -j"$JOBS" --target nadir_tsan_tests
  stage_time "tsan build" "$t0"; t0=$(date +%s)
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1" \
    ctest --test-dir build-tsan -R "$TSAN_TESTS" --output-on-failure --no-tests=error -j"$JOBS" --timeout 900
  stage_time "tsan tests" "$t0"
}

case "$STAGE" in
  asan) run_asan ;;
  tsan) run_tsan ;;
  all) run_asan; run_tsan ;;
  *) echo "usage: $0 [asan|tsan|all]" >&2; exit 2 ;;
esac
