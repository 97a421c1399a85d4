#!/usr/bin/env bash
# The experiment's grid on a Slurm cluster: one array task per shard, each a plain
# `triple-gail experiment --shard I/N` process writing its run files into the shared OUT
# directory; then one `--merge` renders the tables and figures from all of them.
#
#   sbatch --array=0-19 scripts/slurm-experiment.sh paper results/paper     # 20 shards
#   target/release/triple-gail experiment --merge --out results/paper        # after all finish
#
# Each run is single-threaded; give a task one CPU (or two with --jobs 2). On GPU nodes build
# with `cargo build --release --features gpu`, request a GPU per task (#SBATCH --gres=gpu:1) and
# submit with COMPUTE=gpu (README, "On a GPU").
#SBATCH --job-name=triple-gail
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=04:00:00
set -euo pipefail
PRESET=${1:-paper}
OUT=${2:-results/$PRESET}
SEEDS=${SEEDS:-5}
COMPUTE=${COMPUTE:-cpu}
SHARDS=${SLURM_ARRAY_TASK_COUNT:?run me with sbatch --array=0-(N-1)}
exec target/release/triple-gail experiment --preset "$PRESET" --seeds "$SEEDS" --out "$OUT" \
  --jobs 1 --quiet --compute "$COMPUTE" --shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}"
