#!/usr/bin/env bash
# End-to-end timings of the main job, written as JSON (one file per run plus a summary).
#   bash bench/end_to_end.sh [BUILD_DIR] [OUT_DIR]
# Runs `nadir bisect` on smib and ieee9 (default 1800 s horizon and a 60 s horizon) on 1 and 2
# threads and records wall time, peak resident set, μ*, simulations and scenario-steps per second.
set -euo pipefail
build=${1:-build}
out=${2:-bench-out}
nadir="$build/bin/nadir"
mkdir -p "$out"
summary="$out/end_to_end.json"
echo "[" > "$summary"
first=1
for run in "smib|" "ieee9|--horizon 60" "ieee9|"; do
  kase=${run%%|*}
  extra=${run#*|}
  for threads in 1 2; do
    tag="${kase}${extra:+_h60}_t${threads}"
    /usr/bin/time -f "%e %M" -o "$out/$tag.time" \
      "$nadir" bisect --case "$kase" $extra --threads "$threads" --quiet --json "$out/$tag.json"
    read -r wall rss_kb < "$out/$tag.time"
    steps=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['scenario_steps'])" "$out/$tag.json")
    mu=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['mu_star'])" "$out/$tag.json")
    [ $first -eq 1 ] || echo "," >> "$summary"
    first=0
    printf '  {"case": "%s", "args": "%s", "threads": %s, "wall_s": %s, "peak_rss_kb": %s, "mu_star": %s, "scenario_steps": %s, "scenario_steps_per_s": %s}' \
      "$kase" "$extra" "$threads" "$wall" "$rss_kb" "$mu" "$steps" \
      "$(python3 -c "print($steps / max($wall, 1e-9))")" >> "$summary"
    echo "$tag: wall ${wall}s, peak RSS ${rss_kb} kB, mu* = $mu"
  done
done
printf '\n]\n' >> "$summary"
echo "summary: $summary"
