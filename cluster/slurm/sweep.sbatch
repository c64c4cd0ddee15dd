#!/bin/bash
# One shard of an rpas sweep per task of a Slurm job array.
#
#   RPAS_OUT=/shared/sweeps/s2 \
#   RPAS_SWEEP_ARGS="--mission paper-s2 --samples 20000 --seed 1" \
#       sbatch --array=1-4 cluster/slurm/sweep.sbatch
#
# (cluster/slurm/submit does this and queues the merge job after it; see
# docs/cluster.md for sizing.) Task K of an array of M tasks runs shard K/M,
# read by `rpas sweep --shard slurm` from SLURM_ARRAY_TASK_ID, _MIN and
# _COUNT (so --array=1-M and --array=0-<M-1> both work, and the shard count
# is the array's size), into $RPAS_OUT/shard-$SLURM_ARRAY_TASK_ID. A
# requeued task (preemption, a node failure with --requeue, `scontrol
# requeue`) resumes its shard: the chunks already on disk are kept, nothing
# is run twice. A directory holding another sweep or shard is refused.
#
# Environment (captured by sbatch at submission, and kept by a requeue):
#   RPAS_OUT         the sweep's directory, on a filesystem every node sees
#   RPAS_SWEEP_ARGS  the sweep's flags (mission, samples, seed, design,
#                    simulator flags); the same for every task
#   RPAS             the rpas program (default: rpas on PATH)
#
#SBATCH --job-name=rpas-sweep
#SBATCH --array=1-4
#SBATCH --cpus-per-task=1
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=rpas-sweep-%A_%a.out
set -euo pipefail
: "${RPAS_OUT:?set RPAS_OUT to the sweep directory, on a filesystem every node shares}"
: "${RPAS_SWEEP_ARGS:?set RPAS_SWEEP_ARGS to the sweep flags, e.g. --mission paper-s2 --samples 20000 --seed 1}"
rpas=${RPAS:-rpas}
echo "rpas-sweep: job ${SLURM_JOB_ID:-?} task ${SLURM_ARRAY_TASK_ID:-?} on $(hostname) at $(date -u +%FT%TZ), restart ${SLURM_RESTART_COUNT:-0}" >&2
# RPAS_SWEEP_ARGS is a list of flags: split on purpose.
# shellcheck disable=SC2086
exec "$rpas" sweep $RPAS_SWEEP_ARGS \
    --shard slurm \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$RPAS_OUT/shard-${SLURM_ARRAY_TASK_ID:?not a job-array task: submit with sbatch --array=1-M}"
