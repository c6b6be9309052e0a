#!/bin/bash
# Example Slurm job array: a 10 000-point screen of ieee9 (100 inertia scalings × 100 load
# scalings) in 100 shards of 100 points, then one merge job. Submit from the repository root:
#
#   sbatch scripts/slurm-screen.sh                      # the 100 shards (array tasks 0-99)
#   sbatch --dependency=afterok:<JOBID> --wrap \
#     'build/bin/nadir merge screen/table.shard-*-of-100.csv --out screen/table.csv --json screen/table.json'
#
# Each array task runs `nadir screen` on its shard: nadir reads SLURM_ARRAY_TASK_ID (minus
# SLURM_ARRAY_TASK_MIN) and SLURM_ARRAY_TASK_COUNT, screens the points p with p mod 100 = task,
# and writes screen/table.shard-<task>-of-100.csv row by row. --resume makes a requeued or
# re-submitted task continue its own file instead of starting again; merge refuses files from a
# different configuration (another nadir build, other flags) and any missing or duplicated point.
# Keep the array contiguous (0-99, not 0-99:2): shard indices are the task ids.
#
# Cost (docs/screen.md): at the default 1800 s horizon one ieee9 point is ~40 s on 2 cores, so a
# shard of 100 points on 4 cores is ~35 min; --horizon 60 gives the same μ* here (the binding
# requirement is the RoCoF limit in the first 0.5 s) at about 1/25 of the cost.
#SBATCH --job-name=nadir-screen
#SBATCH --array=0-99
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=screen/log-%A_%a.txt
#SBATCH --requeue
set -euo pipefail
mkdir -p screen
exec build/bin/nadir screen --case ieee9 \
  --vary inertia_scale=0.1:1.0:100 --vary load_scale=0.8:1.2:100 \
  --scenarios 1000 --seed 1 \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet --resume \
  --out screen/table.csv --json screen/table.json
