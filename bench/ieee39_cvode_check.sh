#!/usr/bin/env bash
# The CVODE side of issue 26's ieee39 target (docs/model.md "Which integrator"), as far as it is
# affordable: CVODE on ieee39 with hold = Δt costs ≈ 200 internal steps per 5 ms sample
# (docs/cvode.md "Cost on ieee39"), so a CVODE bisect on all 1000 scenarios takes CPU-hours
# (bench/ieee39_cvode_bisect.sh runs it). This script is the quick spot check, one JSON object on
# standard output:
#   exp_euler  the study itself: exp-euler at Δt = 5 ms, horizon 60 s, Q = 1000 random scenarios
#              (hold = Δt), every scenario's threshold μ_i (--all): μ*_Q, the critical scenario and
#              the scenarios with the next-lowest thresholds;
#   critical   CVODE (rtol RTOL, atol RTOL/100) on the critical scenario alone: its verdicts at
#              0.99·μ*_Q and 1.01·μ*_Q (nadir simulate), then at μ_lin·(1 ∓ 0.001), μ_lin the
#              zero of ρ interpolated linearly between the first two: a bracket of its CVODE
#              threshold (a CVODE bisection of even this one scenario, with bisect's audit, is
#              about a hundred 60 s simulations: not affordable here);
#   runners_up CVODE verdicts at 0.99·μ*_Q on the K scenarios with the next-lowest exp-euler
#              thresholds (the ones that could take over the minimum if CVODE moved their
#              thresholds by more than the gap to μ*_Q).
# It does not check the other 1000 − 1 − K scenarios under CVODE.
#
#   bash bench/ieee39_cvode_check.sh [build/bin/nadir] [K] [RTOL] > ieee39_cvode.json
#
# Q=… and HORIZON=… in the environment shrink the study (for a quick try of the script only).
# Single-threaded and niced (the machine is shared); CPU seconds (GNU time) are recorded per run,
# and the load average at the start and the end.
set -euo pipefail
NADIR=${1:-build/bin/nadir}
K=${2:-5}
RTOL=${3:-1e-6}
ATOL=$(/usr/bin/python3 -c "print($RTOL / 100)")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # run NAME ARGS...: nice'd, GNU time to $tmp/NAME.time, JSON to $tmp/NAME.json
  local name=$1
  shift
  nice -n 19 /usr/bin/time -f '%e %U %S' -o "$tmp/$name.time" "$NADIR" "$@" --threads 1 --quiet \
    --json "$tmp/$name.json" >/dev/null 2>&1 || true
}
Q=${Q:-1000}
HORIZON=${HORIZON:-60}
common=(--case ieee39 --dt 0.005 --horizon "$HORIZON")
cvode=(--integrator cvode --rtol "$RTOL" --atol "$ATOL")
load0=$(cut -d' ' -f1 /proc/loadavg)
run exp bisect "${common[@]}" --integrator exp-euler --scenarios "$Q" --all
read -r MU CRIT RUNNERS < <(/usr/bin/python3 - "$tmp/exp.json" "$K" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
mu_i = d["mu_i"]
order = sorted(range(len(mu_i)), key=lambda i: mu_i[i])
print(repr(d["mu_star"]), d["critical_scenario"], ",".join(str(i) for i in order[1:1 + int(sys.argv[2])]))
PY
)
lo=$(/usr/bin/python3 -c "print(repr(0.99 * $MU))")
hi=$(/usr/bin/python3 -c "print(repr(1.01 * $MU))")
run crit_lo simulate "${common[@]}" "${cvode[@]}" --scenario "$CRIT" --mu "$lo"
run crit_hi simulate "${common[@]}" "${cvode[@]}" --scenario "$CRIT" --mu "$hi"
read -r BLO BHI < <(/usr/bin/python3 - "$tmp" "$lo" "$hi" <<'PY'
import json, os, sys
tmp, lo, hi = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
r = [json.load(open(os.path.join(tmp, n + ".json")))["rho"] for n in ("crit_lo", "crit_hi")]
root = lo + r[0] / (r[0] - r[1]) * (hi - lo) if r[0] >= 0 > r[1] else (lo + hi) / 2
print(repr(root * 0.999), repr(root * 1.001))
PY
)
run crit_blo simulate "${common[@]}" "${cvode[@]}" --scenario "$CRIT" --mu "$BLO"
run crit_bhi simulate "${common[@]}" "${cvode[@]}" --scenario "$CRIT" --mu "$BHI"
for i in ${RUNNERS//,/ }; do
  run "runner_$i" simulate "${common[@]}" "${cvode[@]}" --scenario "$i" --mu "$lo"
done
load1=$(cut -d' ' -f1 /proc/loadavg)
/usr/bin/python3 - "$tmp" "$RUNNERS" "$RTOL" "$ATOL" "$load0" "$load1" "$HORIZON" \
  "$(git -C "$(dirname "$0")" rev-parse --short HEAD)" <<'PY'
import json, os, sys
tmp, runners, rtol, atol, load0, load1, horizon, commit = sys.argv[1:9]
def load(name):
    p = os.path.join(tmp, name + ".json")
    return json.load(open(p)) if os.path.exists(p) else None
def cpu(name):
    p = os.path.join(tmp, name + ".time")
    if not os.path.exists(p):
        return None
    e, u, s = open(p).read().split()[-3:]
    return round(float(u) + float(s), 2)
def verdict(name):
    d = load(name)
    if d is None:
        return {"error": "no JSON (the run failed)"}
    return {"mu": d["mu"], "scenario": d["scenario"], "rho": d["rho"], "feasible": d["feasible"],
            "status": d["status"], "cpu_seconds": cpu(name)}
exp = load("exp")
mu_i = exp["mu_i"]
out = {"commit": commit, "case": "ieee39", "dt": 0.005, "hold": 0.005, "horizon": float(horizon),
       "cvode_rtol": float(rtol), "cvode_atol": float(atol),
       "loadavg_start": float(load0), "loadavg_end": float(load1),
       "exp_euler": {"Q": exp["Q"], "mu_star": exp["mu_star"],
                     "critical_scenario": exp["critical_scenario"], "cpu_seconds": cpu("exp"),
                     "next_lowest": [{"scenario": int(i), "mu_i": mu_i[int(i)]}
                                     for i in runners.split(",") if i]}}
c = {"at_0.99_mu_star": verdict("crit_lo"), "at_1.01_mu_star": verdict("crit_hi"),
     "below_interpolated_zero": verdict("crit_blo"), "above_interpolated_zero": verdict("crit_bhi")}
lo_, hi_ = c["below_interpolated_zero"], c["above_interpolated_zero"]
if lo_.get("feasible") is True and hi_.get("feasible") is False:
    c["cvode_threshold_bracket"] = [lo_["mu"], hi_["mu"]]
    c["bracket_rel_to_exp_euler_mu_star"] = [lo_["mu"] / exp["mu_star"] - 1.0,
                                             hi_["mu"] / exp["mu_star"] - 1.0]
out["critical"] = c
out["runners_up_at_0.99_mu_star"] = [verdict("runner_" + i) for i in runners.split(",") if i]
print(json.dumps(out, indent=1))
PY
