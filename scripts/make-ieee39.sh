#!/usr/bin/env bash
# Regenerates the built-in case cases/ieee39.json from MATPOWER's case39.m and the dynamic data
# in cases/dynamics/ieee39.json (provenance of every value: cases/dynamics/README.md).
#   bash scripts/make-ieee39.sh [build/bin/nadir] [tests/data/matpower/case39.m]
# The network data are MATPOWER's, unchanged; the machine bases (mbase) are set to the ratings
# the droops are stated on (the MATPOWER file has 100 MVA for every machine).
set -euo pipefail
cd "$(dirname "$0")/.."
nadir="${1:-build/bin/nadir}"
m="${2:-tests/data/matpower/case39.m}"
tmp="$(mktemp)"
trap 'rm -f "$tmp"' EXIT
"$nadir" case --case "$m" --dyn cases/dynamics/ieee39.json --write-case "$tmp" >/dev/null
python3 - "$tmp" cases/ieee39.json <<'PY'
import json, sys
src, dst = sys.argv[1], sys.argv[2]
c = json.load(open(src))
# Machine ratings (MVA) the droops R = 0.05*100/rating of the sidecar are stated on: Pmax of
# case39 for buses 30-38; bus 39 is the equivalent of the rest of the interconnection, rated at
# its inertia 500 s * 100 MVA / (H = 5 s) = 10000 MVA.
rating = {30: 1040, 31: 646, 32: 725, 33: 652, 34: 508, 35: 687, 36: 580, 37: 564, 38: 865,
          39: 10000}
for g in c["generators"]:
    g["mbase"] = float(rating[g["bus"]])
lines = ["{"]
items = list(c.items())
for i, (k, v) in enumerate(items):
    end = "," if i + 1 < len(items) else ""
    if isinstance(v, list) and v:
        lines.append(f'  {json.dumps(k)}: [')
        for j, e in enumerate(v):
            lines.append("    " + json.dumps(e, separators=(",", ":")) + ("," if j + 1 < len(v) else ""))
        lines.append("  ]" + end)
    else:
        lines.append(f"  {json.dumps(k)}: {json.dumps(v)}{end}")
lines.append("}")
open(dst, "w").write("\n".join(lines) + "\n")
PY
echo "wrote cases/ieee39.json"
