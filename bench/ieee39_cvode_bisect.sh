#!/usr/bin/env bash
# CVODE's own μ*_Q on issue 26's ieee39 study (docs/model.md "Which integrator"): the same 1000
# random scenarios (seed 1, hold = Δt = 5 ms, horizon 60 s) bisected with `--integrator cvode`,
# next to exp-euler's answer from the same build. One JSON object on standard output.
#
#   bash bench/ieee39_cvode_bisect.sh [build/bin/nadir] [WORKDIR] > ieee39-cvode-bisect.json
#
# A CVODE run of one 60 s ieee39 scenario costs ≈ 10 s of CPU (about 200 BDF steps per 5 ms hold
# interval, docs/cvode.md "Cost on ieee39"), so the bisection is a few CPU-hours. It is run as
# SHARDS shards of `nadir bisect --shard I/SHARDS` (scenarios i ≡ I mod SHARDS; docs/scale.md), SLOTS
# at a time with one thread each, then `nadir merge`, which gives exactly the unsharded answer. The
# shard files stay in WORKDIR: a shard whose file is there (and not interrupted) is not run again,
# so an interrupted run resumes where it stopped.
#
# Settings, and why they do not bias the answer:
#   --mu-max MU_MAX (2): the search cap. μ*_Q is the smallest threshold; a scenario feasible at the
#       cap has a threshold above it and cannot be the minimum, so any cap above μ*_Q gives the same
#       μ*_Q (exp-euler's μ*_Q is 1.9511, its next-lowest threshold 2.183). Had no scenario
#       falsified the cap, the status would say so ("not_binding") and μ*_Q would only be ≥ MU_MAX.
#   --tol TOL (1e-3): grid step h = MU_MAX/2^12 = 4.9·10⁻⁴ p.u. (0.025 % of μ*_Q).
#   --rtol RTOL (1e-6), atol RTOL/100: the tolerances of bench/ieee39_cvode_check.sh.
#   --audit-points AUDIT (10), --refine-lanes 8: fewer CVODE runs on the critical scenario than the
#       defaults (50, 16); they change the audit's coverage and the refinement's cost, not μ*_Q.
# Q=… and HORIZON=… in the environment shrink the study (for a quick try of the script only).
set -euo pipefail
NADIR=$(realpath "${1:-build/bin/nadir}")
COMMIT=$(git -C "$(dirname "$(realpath "$0")")" rev-parse --short HEAD)
WORK=${2:-$(mktemp -d)}
mkdir -p "$WORK"
WORK=$(realpath "$WORK")
Q=${Q:-1000}
HORIZON=${HORIZON:-60}
SHARDS=${SHARDS:-8}
SLOTS=${SLOTS:-2}
MU_MAX=${MU_MAX:-2}
TOL=${TOL:-1e-3}
RTOL=${RTOL:-1e-6}
AUDIT=${AUDIT:-10}
ATOL=$(/usr/bin/python3 -c "print($RTOL / 100)")
common=(--case ieee39 --dt 0.005 --horizon "$HORIZON" --scenarios "$Q" --seed 1)
cvode=(--integrator cvode --rtol "$RTOL" --atol "$ATOL" --mu-max "$MU_MAX" --tol "$TOL"
       --audit-points "$AUDIT" --refine-lanes 8)
load0=$(cut -d' ' -f1 /proc/loadavg)
cd "$WORK"

shard_done() {  # shard_done I: its file exists and records a finished shard
  /usr/bin/python3 - "cvode.shard-$1-of-$SHARDS.json" <<'PY'
import json, sys
try:
    d = json.load(open(sys.argv[1]))
except (OSError, ValueError):
    sys.exit(1)
sys.exit(0 if d.get("status") != "interrupted" else 1)
PY
}
run_shard() {  # run_shard I: one shard, one thread, GNU time to shard-I.time
  local i=$1
  if shard_done "$i"; then return 0; fi
  /usr/bin/time -f '%e %U %S' -o "shard-$i.time" "$NADIR" bisect "${common[@]}" "${cvode[@]}" \
    --shard "$i/$SHARDS" --threads 1 --quiet --json cvode.json >"shard-$i.log" 2>&1 || true
}
export -f shard_done run_shard
export NADIR SHARDS WORK
export COMMON="${common[*]}" CVODE="${cvode[*]}"
# Shard (433 mod SHARDS) first: it holds exp-euler's critical scenario, the one refined.
first=$((433 % SHARDS))
order=("$first")
for ((i = 0; i < SHARDS; i++)); do [ "$i" -ne "$first" ] && order+=("$i"); done
printf '%s\n' "${order[@]}" | xargs -P "$SLOTS" -I{} bash -c \
  'common=($COMMON); cvode=($CVODE); run_shard "$@"' _ {}
shard_files=()
for ((i = 0; i < SHARDS; i++)); do shard_files+=("cvode.shard-$i-of-$SHARDS.json"); done
/usr/bin/time -f '%e %U %S' -o merge.time "$NADIR" bisect "${common[@]}" "${cvode[@]}" \
  --threads "$SLOTS" --merge "${shard_files[@]}" --quiet --json merged.json >merge.log 2>&1 || true
/usr/bin/time -f '%e %U %S' -o exp.time "$NADIR" bisect "${common[@]}" --integrator exp-euler \
  --threads "$SLOTS" --quiet --json exp.json >exp.log 2>&1 || true
load1=$(cut -d' ' -f1 /proc/loadavg)
/usr/bin/python3 - "$WORK" "$SHARDS" "$RTOL" "$ATOL" "$load0" "$load1" \
  "$COMMIT" <<'PY'
import json, os, sys
work, shards, rtol, atol, load0, load1, commit = sys.argv[1:8]
def load(name):
    p = os.path.join(work, name)
    return json.load(open(p)) if os.path.exists(p) else None
def timing(name):
    p = os.path.join(work, name + ".time")
    if not os.path.exists(p):
        return None
    e, u, s = open(p).read().split()[-3:]
    return {"wall_seconds": float(e), "cpu_seconds": round(float(u) + float(s), 2)}
m, e = load("merged.json"), load("exp.json")
out = {"commit": commit, "case": "ieee39", "dt": 0.005, "hold": 0.005,
       "cvode_rtol": float(rtol), "cvode_atol": float(atol),
       "loadavg_start": float(load0), "loadavg_end": float(load1)}
shard_rows = []
for i in range(int(shards)):
    s = load(f"cvode.shard-{i}-of-{shards}.json")
    row = {"shard": i, **(timing(f"shard-{i}") or {})}
    if s is not None:
        row.update({k: s.get(k) for k in ("status", "simulations", "scenario_steps")})
    shard_rows.append(row)
out["shards"] = shard_rows
out["shard_cpu_seconds"] = round(sum(r.get("cpu_seconds", 0.0) for r in shard_rows), 2)
if m is None:
    out["cvode"] = {"error": "no merged JSON (see merge.log in the work folder)"}
else:
    out["cvode"] = {k: m.get(k) for k in ("status", "Q", "mu_star", "critical_scenario", "binding",
                                           "grid_step", "simulations", "scenario_steps", "audit")}
    out["cvode"]["problem"] = m.get("problem")
    out["cvode"]["merge"] = timing("merge")
if e is not None:
    out["exp_euler"] = {k: e.get(k) for k in ("status", "Q", "mu_star", "critical_scenario")}
    out["exp_euler"].update(timing("exp") or {})
    if m is not None and m.get("mu_star") and e.get("mu_star"):
        out["exp_euler_rel_to_cvode"] = e["mu_star"] / m["mu_star"] - 1.0
print(json.dumps(out, indent=1))
PY
