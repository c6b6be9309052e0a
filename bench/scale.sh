#!/usr/bin/env bash
# Throughput by case size for docs/scale.md: one full pass (every scenario checked once at μ = the
# found μ*_Q, no early stop shortcut beyond the monitor's) is what a bisection costs per pass, so
# this measures `nadir bisect` on one thread and reports scenario-steps per CPU-second.
#
#   bash bench/scale.sh [build/bin/nadir] > bench/scale.json
#
# CPU time (user + system of the nadir process, from /proc via GNU time's %U %S) rather than wall
# time, so that the figure is the cost of the work even on a shared machine; on an idle machine
# the two agree for --threads 1. Each case runs 60 s of simulated time with Q scenarios chosen so
# that a run takes a few seconds.
set -euo pipefail
NADIR=${1:-build/bin/nadir}
DATA=$(dirname "$0")/../tests/data/matpower
run() {  # name, Q, extra args...
  local name=$1 q=$2; shift 2
  local tmp; tmp=$(mktemp -d)
  /usr/bin/time -f '%U %S' -o "$tmp/time" "$NADIR" bisect "$@" --horizon 60 --scenarios "$q" --threads 1 \
    --quiet --json "$tmp/out.json" 2>/dev/null || true
  local cpu; cpu=$(tail -n 1 "$tmp/time" | awk '{print $1 + $2}')
  "$NADIR" case "${@:1:2}" --json "$tmp/case.json" >/dev/null 2>&1 || true
  /usr/bin/python3 - "$name" "$tmp/out.json" "$cpu" "$tmp/case.json" "$@" <<'PY'
import json, sys
name, path, cpu, case = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
j = json.load(open(path))
c = json.load(open(case))
p = j["problem"]
steps = j["scenario_steps"]
print(json.dumps({"case": name, "states": c.get("nx"), "lines": c.get("lines"), "dt": p.get("dt"),
                  "Q": j["Q"], "scenario_steps": steps, "full_pass_steps": j["full_pass_steps"],
                  "passes": round(steps / j["full_pass_steps"], 2), "cpu_seconds": cpu,
                  "scenario_steps_per_cpu_second": round(steps / cpu) if cpu > 0 else None,
                  "args": sys.argv[5:]}))
PY
  rm -rf "$tmp"
}
echo "["
run smib 400000 --case smib; echo ","
run ieee9 300 --case ieee9; echo ","
# The MATPOWER rows measure forward Euler with Lee et al.'s scaling (f_s = 10 Hz, D_G = 2, D_L = 30
# at buses without a generator), stated here since an import's defaults are physical, where
# Euler at 0.5 ms is unstable and the import's "auto" integrator would be CVODE.
lee=(--set f_s=10 --set D_G=2 --set D_L=30 --integrator euler)
run case39 20 --case "$DATA/case39.m" "${lee[@]}" --dt 0.0005 --hold 0.005; echo ","
run case118 4 --case "$DATA/case118.m" "${lee[@]}" --dt 0.0005 --hold 0.005
echo "]"
