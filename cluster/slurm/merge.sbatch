#!/bin/bash
# Merges the shards of an rpas sweep written by cluster/slurm/sweep.sbatch,
# once the array has succeeded:
#
#   sbatch --dependency=afterok:<array job id> cluster/slurm/merge.sbatch
#
# (cluster/slurm/submit queues it so.) Prints `rpas status` of the shards,
# then merges $RPAS_OUT/shard-* into $RPAS_MERGED (default
# $RPAS_OUT/merged); `rpas merge` refuses a missing, duplicated, incomplete
# or foreign shard, naming it.
#
# Environment: RPAS_OUT, RPAS (as for sweep.sbatch), RPAS_MERGED.
#
#SBATCH --job-name=rpas-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=rpas-merge-%j.out
set -euo pipefail
: "${RPAS_OUT:?set RPAS_OUT to the sweep directory holding shard-*}"
rpas=${RPAS:-rpas}
merged=${RPAS_MERGED:-$RPAS_OUT/merged}
"$rpas" status "$RPAS_OUT"/shard-*
exec "$rpas" merge "$RPAS_OUT"/shard-* --out "$merged"
