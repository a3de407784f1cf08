#!/bin/bash
# splatrig batch example: the shards of one `splatrig animate` run on this machine with GNU
# parallel, then the merge. An example: tests/apps/batch_cli_test.cpp runs it where GNU parallel
# is installed and checks the result against the single run, byte for byte.
#
#   examples/batch/parallel.sh RIG MOTION.json OUT FPS SHARDS [more animate options]
#   examples/batch/parallel.sh rig/ walk.json out 30 4 --width 512
#
# writes OUT/frames/frame_00000.png, ... (each shard its part, `--frames I/S`) and OUT/anim.mp4.
set -euo pipefail
[ $# -ge 5 ] || { echo "usage: $0 RIG MOTION OUT FPS SHARDS [animate options]" >&2; exit 2; }
rig=$1 motion=$2 out=$3 fps=$4 shards=$5
shift 5
splatrig=${SPLATRIG:-splatrig}
threads=$(( $(nproc) / shards > 0 ? $(nproc) / shards : 1 ))
mkdir -p "$out"

parallel --halt now,fail=1 -q "$splatrig" animate "$rig" "$motion" -o "$out/frames/" --fps "$fps" \
  --threads "$threads" --frames "{}/$shards" "$@" ::: $(seq 0 $((shards - 1)))
"$splatrig" encode "$out/frames" -o "$out/anim.mp4" --fps "$fps"
