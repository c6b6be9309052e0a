#!/usr/bin/env bash
# Δt-convergence of exp-euler's μ*_Q on ieee39 over all Q = 1000 scenarios (docs/model.md "Which
# integrator"): the same fixed-hold scenarios (w held for 5 ms, seed 1) at Δt = 5, 2.5, 1.25 and
# 0.625 ms, physical ieee39, horizon 60 s. Exp-euler's only error is the held nonlinearity, first
# order in Δt, so the differences of successive μ*_Q halve and the Richardson extrapolation
# 2·μ*(Δt/2) − μ*(Δt) estimates the continuous-time μ*_Q of these 1000 scenarios — the quantity
# CVODE approximates, which costs ~20 s of CPU per scenario here and is checked on the critical
# scenario by bench/ieee39_cvode_check.sh. One JSON object on standard output.
#
#   bash bench/ieee39_exp_euler_convergence.sh [build/bin/nadir] [THREADS] > conv.json
#
# About 6 CPU-minutes in all (the 0.625 ms run is ~190 s of CPU).
set -euo pipefail
NADIR=${1:-build/bin/nadir}
THREADS=${2:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load0=$(cut -d' ' -f1 /proc/loadavg)
for dt in 0.005 0.0025 0.00125 0.000625; do
  /usr/bin/time -f '%e %U %S' -o "$tmp/$dt.time" "$NADIR" bisect --case ieee39 --integrator exp-euler \
    --horizon 60 --scenarios 1000 --hold 0.005 --dt "$dt" --threads "$THREADS" --quiet \
    --json "$tmp/$dt.json" 2>/dev/null
done
load1=$(cut -d' ' -f1 /proc/loadavg)
/usr/bin/python3 - "$tmp" "$load0" "$load1" "$(git -C "$(dirname "$0")" rev-parse --short HEAD)" <<'PY'
import json, os, sys
tmp, load0, load1, commit = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
rows = []
for dt in ["0.005", "0.0025", "0.00125", "0.000625"]:
    j = json.load(open(os.path.join(tmp, dt + ".json")))
    e, u, s = open(os.path.join(tmp, dt + ".time")).read().split()[-3:]
    rows.append({"dt": float(dt), "mu_star": j["mu_star"], "critical_scenario": j["critical_scenario"],
                 "binding": j["binding"].get("subformula") if isinstance(j.get("binding"), dict) else None,
                 "grid_step": j["grid_step"], "wall_seconds": float(e), "cpu_seconds": round(float(u) + float(s), 2)})
for a, b in zip(rows, rows[1:]):
    b["difference"] = b["mu_star"] - a["mu_star"]
    b["richardson_first_order"] = 2 * b["mu_star"] - a["mu_star"]
for a, b in zip(rows[1:], rows[2:]):
    b["difference_ratio"] = a["difference"] / b["difference"]
limit = rows[-1]["richardson_first_order"]
for r in rows:
    r["rel_to_extrapolated"] = r["mu_star"] / limit - 1
print(json.dumps({"commit": commit, "case": "ieee39", "integrator": "exp-euler", "Q": 1000, "hold": 0.005,
                  "horizon": 60, "loadavg_start": load0, "loadavg_end": load1,
                  "extrapolated_mu_star": limit, "rows": rows}, indent=1))
PY
