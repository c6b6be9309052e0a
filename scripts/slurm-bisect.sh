#!/bin/bash
# Example Slurm job array: one bisection of Q = 100 000 ieee9 scenarios spread over 50 array tasks,
# then one merge job that gives the whole answer (docs/scale.md). Submit from the repository root:
#
#   jid=$(sbatch --parsable scripts/slurm-bisect.sh)
#   sbatch --dependency=afterok:$jid --wrap \
#     'build/bin/nadir merge bisect/shard.shard-*-of-50.json --json bisect/result.json > bisect/result.txt'
#
# Each array task runs `nadir bisect` on its shard: nadir reads SLURM_ARRAY_TASK_ID (minus
# SLURM_ARRAY_TASK_MIN) and SLURM_ARRAY_TASK_COUNT, runs the falsification-driven search on the
# scenarios i with i mod 50 = task, and writes bisect/shard.shard-<task>-of-50.json: its smallest
# thresholds, counts, the configuration hash and the command. The merge re-runs that command with
# --merge in the folder it was given in (the submit folder: keep it on a shared file system), so it
# rebuilds the same problem, checks every shard is there once and of this configuration, re-finds
# the few thresholds that matter, runs the audit and --validate once, and prints the same answer an
# unsharded run gives (every number except the cost counters and the wall time).
# Keep the array contiguous (0-49, not 0-49:2): shard indices are the task ids.
# --shared-bound bisect/bound.json: the tasks share the lowest bound found so far and prune with it
# (same answer, fewer scenario-steps; docs/scale.md "Shared bound"). Delete it before resubmitting
# another bisection into the same folder: a bound of another configuration is refused.
#
# Cost (docs/scale.md, bench/scale.sh): ieee9 at 60 s is ~1.2·10⁴ steps per scenario and about
# two passes per bisection; 2000 scenarios per task are ~5·10⁷ scenario-steps, minutes per task.
#SBATCH --job-name=nadir-bisect
#SBATCH --array=0-49
#SBATCH --cpus-per-task=4
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --output=bisect/log-%A_%a.txt
#SBATCH --requeue
set -euo pipefail
mkdir -p bisect
exec build/bin/nadir bisect --case ieee9 --horizon 60 --scenarios 100000 --seed 1 --validate 10000 \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet --json bisect/shard.json --shared-bound bisect/bound.json
