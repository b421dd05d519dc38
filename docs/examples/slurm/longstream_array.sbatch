#!/bin/bash
# One task of a Slurm job array running a dataset with `longstream run --dataset`: task i of
# SHARDS runs shard i/SHARDS on the GPU(s) Slurm gave it (docs/datasets.md). Usage:
#
#   sbatch --array=0-3 longstream_array.sbatch 4 /data/kitti /results/kitti --model m.safetensors
#   sbatch --array=1   longstream_array.sbatch 4 /data/kitti /results/kitti --model m.safetensors
#
# (the second: task 1 again, e.g. after it was cancelled: complete sequences are kept, a
# half-written one is redone). SHARDS is given, not read from the array, so that one task
# can be resubmitted alone. Every task writes only its own sequences below OUT_ROOT (one
# shared file system), and a claim file per sequence keeps two runs off one sequence
# (a second array submitted by mistake, overlapping shards).
#
# GPUs: --gres=gpu:1 makes Slurm set CUDA_VISIBLE_DEVICES (and GPU_DEVICE_ORDINAL) for the
# task; `--devices allocated` runs one worker on each GPU listed there. With --gres=gpu:4
# the same line runs four workers. LONGSTREAM_DEVICES overrides it (e.g. "0" on a node
# whose only Vulkan device is a CPU driver, as in the project's scheduler test).
#SBATCH --job-name=longstream
#SBATCH --gres=gpu:1
#SBATCH --cpus-per-task=1
#SBATCH --output=longstream-%A_%a.out
set -euo pipefail
if [ $# -lt 3 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-N longstream_array.sbatch SHARDS META_ROOT OUT_ROOT [run options]" >&2
  exit 2
fi
shards=$1 dataset=$2 output=$3
shift 3
# exec: scancel's SIGTERM reaches longstream itself, which stops its workers and releases
# their claims; the half-written sequence is redone by the next run.
exec longstream run --dataset "$dataset" --output "$output" --shard "$SLURM_ARRAY_TASK_ID/$shards" \
  --devices "${LONGSTREAM_DEVICES:-allocated}" "$@"
