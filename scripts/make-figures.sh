#!/usr/bin/env bash
# Regenerates the figures in docs/figures/ from the built nadir executable (docs/plots.md).
#   bash scripts/make-figures.sh            # uses build/bin/nadir
#   NADIR_BIN=build-x/bin/nadir bash scripts/make-figures.sh
# Short horizons keep it quick (a few seconds on 2 cores): the spec's windows beyond the horizon
# are clipped, and every figure says so in its caption. With rsvg-convert installed (Debian
# librsvg2-bin) each SVG is also rendered to a PNG in a temporary folder as a check.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${NADIR_BIN:-$root/build/bin/nadir}"
out="$root/docs/figures"
if [ ! -x "$bin" ]; then
  echo "make-figures: no nadir executable at $bin (build first, or set NADIR_BIN)" >&2
  exit 1
fi
mkdir -p "$out"
run() { echo "+ nadir $*" >&2; "$bin" "$@"; }

# simulate: ieee9, the step profile (a deterministic loss of generation), 300 s instead of 1800 s.
run simulate --case ieee9 --profile step --mu 0.45 --horizon 300 --quiet --plot "$out/simulate-ieee9-step.svg"
# simulate: ieee9, random scenario 3 (seed 1) at μ = 0.8 p.u., 300 s.
run simulate --case ieee9 --scenario 3 --mu 0.8 --horizon 300 --quiet --plot "$out/simulate-ieee9-random.svg"
# simulate: ieee39 (60 Hz, the case's integrator exp-euler), the step at bus 30 at the μ* of the
# README's planner question (exp-euler at 5 ms; CVODE's is 0.036 % lower), 60 s.
run simulate --case ieee39 --profile step --buses 30 --mu 24.30339 --horizon 60 --quiet --plot "$out/simulate-ieee39-step30.svg"
# bisect: ieee9, Q = 300 scenarios, 120 s horizon, with the resilience-risk curve for r = 0 … 5.
run bisect --case ieee9 --scenarios 300 --horizon 120 --curve 5 --quiet --plot "$out/bisect-ieee9.svg"

if command -v rsvg-convert > /dev/null 2>&1; then
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  for f in "$out"/*.svg; do
    rsvg-convert -w 1200 "$f" -o "$tmp/$(basename "$f" .svg).png"
  done
  echo "make-figures: all figures render (rsvg-convert)" >&2
fi
ls -l "$out"/*.svg >&2
