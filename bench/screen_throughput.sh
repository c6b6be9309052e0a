#!/bin/bash
# Throughput of `nadir screen`: points per second for ieee9 at a short horizon, 1 and 2 threads.
# Usage: bash bench/screen_throughput.sh [BUILD_DIR] [OUT.json]   (defaults: build, stdout)
# Grid: 9 inertia scalings × 2 load scalings = 18 points, Q = 1000, --horizon 20 (each point is a
# full `nadir bisect` with its audit). Each thread count runs REPEATS times (default 2); the JSON
# gives every run's wall time, points/s and the process CPU time (user + sys), since on a shared
# machine wall time alone says little.
set -euo pipefail
BUILD=${1:-build}
OUT=${2:--}
REPEATS=${REPEATS:-2}
NADIR="$BUILD/bin/nadir"
ARGS=(screen --case ieee9 --horizon 20 --scenarios 1000 --vary inertia_scale=0.2:1.0:9 --vary load_scale=0.9:1.1:2 --quiet)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
runs=()
for threads in 1 2; do
  for r in $(seq 1 "$REPEATS"); do
    /usr/bin/time -f '%e %U %S' -o "$TMP/time" "$NADIR" "${ARGS[@]}" --threads "$threads" --json "$TMP/s.json" >/dev/null
    read -r wall user sys < "$TMP/time"
    pps=$(python3 -c "import json;j=json.load(open('$TMP/s.json'));print(j['points_per_second'])")
    pts=$(python3 -c "import json;j=json.load(open('$TMP/s.json'));print(j['computed'])")
    runs+=("{\"threads\": $threads, \"points\": $pts, \"wall_seconds\": $wall, \"cpu_seconds\": $(python3 -c "print($user+$sys)"), \"points_per_second\": $pps}")
    echo "threads $threads run $r: $pts points, wall $wall s, cpu $(python3 -c "print($user+$sys)") s, $pps points/s" >&2
  done
done
json="{\"command\": \"${ARGS[*]}\", \"nproc\": $(nproc), \"load_average\": \"$(cut -d' ' -f1-3 /proc/loadavg)\", \"runs\": [$(IFS=,; echo "${runs[*]}")]}"
if [ "$OUT" = "-" ]; then echo "$json"; else echo "$json" > "$OUT"; fi
