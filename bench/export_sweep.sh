#!/usr/bin/env bash
# `splatrig export` on every shared ground-truth avatar (../shared/data/avatars), in the three
# modes (skin, parts, both) with two motions each (a CMU clip transferred onto it and its GT
# poses): runs tests/handoff/gltf_avatar_shared_test.cpp with SPLATRIG_EXPORT_AVATARS=all (each
# file read back and checked), keeps the files in OUT_DIR (default /tmp/splatrig_export_sweep) and
# runs the Khronos glTF validator on each (tests/handoff/engines/validate_glb.mjs; npm tools from
# scripts/fetch_npm_tools.sh). Prints one line per avatar and mode, then the validator's counts.
# CI runs one avatar.   usage: bench/export_sweep.sh [OUT_DIR] [BUILD_DIR]
set -euo pipefail
out=${1:-/tmp/splatrig_export_sweep}
build=${2:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
exe=$root/$build/tests/test_handoff_gltf_avatar_shared_test
[[ -x $exe ]] || { echo "bench/export_sweep.sh: $exe not built (./run build)" >&2; exit 3; }
mkdir -p "$out"
SPLATRIG_SHARED_DIR=${SPLATRIG_SHARED_DIR:-$root/../shared} SPLATRIG_EXPORT_AVATARS=all \
  SPLATRIG_EXPORT_KEEP=$out "$exe" --gtest_filter='GltfAvatarShared.*' | grep -E '^  |OK|FAILED'
"$root/scripts/fetch_npm_tools.sh"
NODE_PATH="$("$root/scripts/fetch_npm_tools.sh" --print-dir)/node_modules"
export NODE_PATH
status=0
for f in "$out"/*.glb; do
  node "$root/tests/handoff/engines/validate_glb.mjs" "$f" --label "$(basename "$f")" || status=1
done
exit $status
