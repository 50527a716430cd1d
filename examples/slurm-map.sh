#!/bin/bash
# A jeffcott map as a Slurm job array: one shard per array task, requeued tasks resume.
#
#   sbatch examples/slurm-map.sh              # 3 shards -> runs/fig6b/s1 .. s3
#   # when every task has finished:
#   jeffcott merge runs/fig6b/s1 runs/fig6b/s2 runs/fig6b/s3 --out runs/fig6b/merged
#
# Each task computes the cells with index % N == K - 1 (K = SLURM_ARRAY_TASK_ID) and
# checkpoints them in its directory; --resume makes a requeued or restarted task continue
# where it stopped (and do nothing if it had finished). The array size must equal N.
#SBATCH --job-name=jeffcott-map
#SBATCH --array=1-3
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=runs/fig6b/slurm-%A_%a.log

set -euo pipefail
N=${SLURM_ARRAY_TASK_COUNT:-3}
K=${SLURM_ARRAY_TASK_ID:?run this script with sbatch --array=1-N}
JEFFCOTT=${JEFFCOTT:-target/release/jeffcott}
OUT=runs/fig6b

mkdir -p "$OUT"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
"$JEFFCOTT" map forward-whirl-torsion --friction coulomb --zeta-t 0.01 \
    --omega 0.5:4:400 --mu-o 0:1:400 \
    --shard "$K/$N" --resume --out "$OUT/s$K"
