#!/usr/bin/env bash
# The 2-thread speed-up of Euler + `uk` monitor (ieee9, one full pass of Q = 1000), next to what
# this machine gives two independent single-thread processes at the same moment.
#   bash bench/speedup.sh [BUILD_DIR] [OUT_DIR] [ROUNDS]
#
# Each round runs, back to back: bench_euler on 1 thread, on 2 threads, and two 1-thread
# bench_euler processes at once, pinned one per CPU ("pair"). The pair's summed rate is the
# machine's ceiling for two threads that share nothing (no scheduler, no shared data, no tail),
# so 2t / pair is the parallel efficiency of the simulator itself, and pair / 1t is the speed-up
# the hardware allows at that moment. The two virtual CPUs of the project's machine change speed
# by the minute (README, "Speed"): a ratio from one round says little, the medians over rounds
# measured in the same minutes say more. Writes OUT_DIR/speedup.json.
set -euo pipefail
build=${1:-build}
out=${2:-bench-out}
rounds=${3:-7}
bench="$build/bin/bench_euler"
mkdir -p "$out"
[ "$(nproc)" -ge 2 ] || { echo "speedup.sh: needs 2 CPUs, this machine has $(nproc)" >&2; exit 1; }
rate() {  # rate FILTER [taskset args…]: scenario-steps/s of the one benchmark FILTER selects
  local filter=$1
  shift
  "$@" "$bench" --benchmark_filter="$filter" --benchmark_min_time=1 --benchmark_format=json 2>/dev/null |
    python3 -c 'import json, sys; print(json.load(sys.stdin)["benchmarks"][0]["scenario_steps_per_s"])'
}
rows=()
for r in $(seq "$rounds"); do
  t1=$(rate 'ieee9/1/0/')
  t2=$(rate 'ieee9/2/0/')
  rate 'ieee9/1/0/' taskset -c 0 > "$out/.pair0" &
  rate 'ieee9/1/0/' taskset -c 1 > "$out/.pair1" &
  wait
  p0=$(cat "$out/.pair0")
  p1=$(cat "$out/.pair1")
  rm -f "$out/.pair0" "$out/.pair1"
  rows+=("$t1 $t2 $p0 $p1")
  echo "round $r: 1t $t1  2t $t2  pair $p0 + $p1"
done
printf '%s\n' "${rows[@]}" | python3 -c '
import json, statistics as st, sys
rows = [list(map(float, l.split())) for l in sys.stdin if l.strip()]
t1 = [r[0] for r in rows]; t2 = [r[1] for r in rows]; pair = [r[2] + r[3] for r in rows]
med = st.median
summary = {
    "benchmark": "BM_EulerUk_ieee9 (Q = 1000, batch 64)",
    "rounds": [{"t1": r[0], "t2": r[1], "pair_cpu0": r[2], "pair_cpu1": r[3]} for r in rows],
    "median_t1": med(t1), "median_t2": med(t2), "median_pair": med(pair),
    "speedup_median": med(t2) / med(t1),
    "speedup_per_round": [b / a for a, b in zip(t1, t2)],
    "hardware_speedup_median": med(pair) / med(t1),
    "parallel_efficiency_median": med([b / p for b, p in zip(t2, pair)]),
}
json.dump(summary, open(sys.argv[1], "w"), indent=2)
print("medians: 1t %.3e  2t %.3e  pair %.3e steps/s" % (med(t1), med(t2), med(pair)))
print("2-thread speed-up (median 2t / median 1t) %.3f; rounds %s" % (summary["speedup_median"], " ".join("%.2f" % s for s in summary["speedup_per_round"])))
print("hardware ceiling (median pair / median 1t) %.3f; parallel efficiency (median of 2t / pair) %.3f" % (summary["hardware_speedup_median"], summary["parallel_efficiency_median"]))
' "$out/speedup.json"
echo "summary: $out/speedup.json"
