#!/bin/bash
# splatrig batch example: one shard of `splatrig animate` per Slurm array task.
#
# AN EXAMPLE, NOT TESTED ON A REAL SLURM CLUSTER. The test suite runs this file with bash and the
# SLURM_ARRAY_* variables set by hand (tests/apps/batch_cli_test.cpp), which is all it relies on.
#
# The animation's frames are split into SLURM_ARRAY_TASK_COUNT shards; this task renders shard
# SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN (`--frames I/S`: splatrig computes the range from
# the run's own frame count) into the shared frame directory $OUT, each frame under its number in
# the whole animation. The merge is one cheap job after the array (afterok: every shard
# succeeded), which encodes the frames into the file the single run writes, byte for byte:
#
#   export RIG=/shared/rig MOTION=/shared/motion.json OUT=/shared/frames_$(date +%s) FPS=30
#   jid=$(sbatch --parsable --array=0-7 examples/batch/slurm_array.sbatch)
#   sbatch --dependency=afterok:$jid --wrap "splatrig encode $OUT -o $OUT.mp4 --fps $FPS"
#
# Use a fresh $OUT per run (frames of an earlier, longer run would be encoded too), a plain
# --array=A-B range (no step), and the same options in every task. $EXTRA holds more animate
# options (--steps, --width, --skinning, ...). sbatch passes the submitting shell's environment.
#SBATCH --job-name=splatrig-animate
#SBATCH --array=0-7
#SBATCH --cpus-per-task=8
#SBATCH --time=01:00:00
#SBATCH --output=splatrig-animate-%A_%a.log
set -euo pipefail

: "${SPLATRIG:=splatrig}" "${RIG:?set RIG}" "${MOTION:?set MOTION}" "${OUT:?set OUT}" "${FPS:=30}"
shard=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN))
mkdir -p "$OUT"
# shellcheck disable=SC2086  # EXTRA is a list of options
"$SPLATRIG" animate "$RIG" "$MOTION" -o "$OUT/" --fps "$FPS" \
  --threads "${SLURM_CPUS_PER_TASK:-0}" --frames "$shard/$SLURM_ARRAY_TASK_COUNT" ${EXTRA:-}
