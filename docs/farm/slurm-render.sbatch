#!/bin/bash
# Renders a film as a Slurm job array: each array task renders its shard (a contiguous block of frames)
# into one shared folder. Submit with the scene and the output pattern in the environment:
#
#   sbatch --export=ALL,SCENE=shot.dope,OUT=/shared/out/shot_####.png docs/farm/slurm-render.sbatch
#
# `--shard auto` reads SLURM_ARRAY_TASK_ID / _MIN / _STEP / _COUNT. Renders are incremental: a requeued
# task (after a node failure or a time limit, which Slurm signals with SIGTERM) leaves the frames it
# finished, and the same job after an edit of the scene draws only the frames whose key changed.
#SBATCH --job-name=inbetween
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --requeue
#SBATCH --signal=TERM@30
set -euo pipefail
exec "${INBETWEEN:-inbetween}" render "$SCENE" -o "$OUT" --shard auto --log-format json
