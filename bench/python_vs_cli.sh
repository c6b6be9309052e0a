#!/usr/bin/env bash
# The Python module against the command line on the main job (docs/python.md, "Speed"), as JSON.
#   bash bench/python_vs_cli.sh [BUILD_DIR] [OUT_DIR] [REPS] [-- EXTRA BISECT FLAGS]
# Runs `nadir bisect --case ieee9` and the same call from Python (`nadir.bisect(nadir.Case.load(
# "ieee9"))` on the build tree's module) REPS times each (default 3), interleaved (CLI, Python, CLI,
# …) so that a machine whose load changes affects both alike, and records wall and CPU time (user +
# system of the process, from /usr/bin/time) and μ* of every run. The summary gives each side's
# median and the ratio Python/CLI of the medians. Extra flags after `--` go to both (e.g.
# `-- --horizon 60` for a quick check; the Python side receives them as keyword arguments).
set -euo pipefail
build=${1:-build}
out=${2:-bench-out}
reps=${3:-3}
shift $(( $# < 3 ? $# : 3 ))
[ "${1:-}" = "--" ] && shift
extra=("$@")
nadir="$build/bin/nadir"
py=/usr/bin/python3
mkdir -p "$out"
# The extra flags as Python keyword arguments: --horizon 60 → horizon=60.0.
kwargs=$("$py" - "${extra[@]}" <<'EOF'
import sys
a = sys.argv[1:]
out = []
for i in range(0, len(a), 2):
    out.append(f"{a[i].lstrip('-').replace('-', '_')}={float(a[i + 1])!r}")
print(", ".join(out))
EOF
)
code="import nadir; r = nadir.bisect(nadir.Case.load('ieee9')${kwargs:+, $kwargs}); print(repr(r.mu_star))"
runs="$out/python_vs_cli_runs.txt"
: > "$runs"
for rep in $(seq 1 "$reps"); do
  /usr/bin/time -f "%e %U %S" -o "$out/cli.time" \
    "$nadir" bisect --case ieee9 "${extra[@]}" --quiet --json "$out/cli.json"
  mu=$("$py" -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['mu_star']))" "$out/cli.json")
  read -r wall user sys_ < "$out/cli.time"
  echo "cli $wall $user $sys_ $mu" | tee -a "$runs"
  mu=$(PYTHONPATH="$build/python" /usr/bin/time -f "%e %U %S" -o "$out/py.time" "$py" -c "$code")
  read -r wall user sys_ < "$out/py.time"
  echo "python $wall $user $sys_ $mu" | tee -a "$runs"
done
"$py" - "$runs" "$out/python_vs_cli.json" <<'EOF'
import json, statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
def side(name):
    r = [x for x in rows if x[0] == name]
    return {"wall_s": [float(x[1]) for x in r], "cpu_s": [float(x[2]) + float(x[3]) for x in r],
            "mu_star": sorted({x[4] for x in r})}
s = {"cli": side("cli"), "python": side("python")}
for k in ("wall_s", "cpu_s"):
    s[f"median_{k}"] = {n: statistics.median(s[n][k]) for n in ("cli", "python")}
    s[f"ratio_python_over_cli_{k}"] = s[f"median_{k}"]["python"] / s[f"median_{k}"]["cli"]
s["same_mu_star"] = s["cli"]["mu_star"] == s["python"]["mu_star"]
json.dump(s, open(sys.argv[2], "w"), indent=2)
print(json.dumps({k: v for k, v in s.items() if k.startswith(("median", "ratio", "same"))}, indent=2))
EOF
echo "summary: $out/python_vs_cli.json"
