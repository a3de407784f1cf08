#!/usr/bin/env bash
# The C++ package as a user gets it: installs this build into a temporary prefix, builds
# examples/cpp against it with find_package(splatrig) (a separate CMake project), and runs the
# example on a small synthetic avatar: it must rig it, pose it and write a PNG with the avatar in
# it; on a missing file it must fail with the file named.
# usage: installed_example.sh BUILD_DIR SOURCE_DIR WORK_DIR CXX_COMPILER [LAUNCHER]
set -euo pipefail
build=$1 src=$2 work=$3 cxx=$4 launcher=${5:-}
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
for f in lib/cmake/splatrig/splatrigConfig.cmake include/splatrig/splatrig.h \
         lib/libsplatrig_core.a lib/splatrig/splatrig_ffmpeg.so bin/splatrig; do
  [[ -e $prefix/$f ]] || { echo "FAIL: $f not installed"; exit 1; }
done
args=(-DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_COMPILER="$cxx")
[[ -n $launcher ]] && args+=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher")
# The example's own project: nothing of this build tree is visible to it but the prefix.
cmake -S "$src/examples/cpp" -B "$work/example" "${args[@]}" >/dev/null
cmake --build "$work/example" >/dev/null
"$prefix/bin/splatrig" synth -o "$work/avatar.ply" --gaussians 20000 --sh-degree 1 >/dev/null
if ! out=$("$work/example/rig_pose_render" "$work/avatar.ply" "$work/posed.png" 2>&1); then
  if grep -qi "model" <<<"$out"; then echo "SKIP: BlazePose models missing ($out)"; exit 77; fi
  echo "FAIL: the example failed: $out"; exit 1
fi
echo "$out"
grep -q "^rigged 20000 Gaussians on [0-9]* bones (m), posed with 2 rotations" <<<"$out" ||
  { echo "FAIL: unexpected output"; exit 1; }
# The PNG holds the avatar: a few thousand non-black pixels, not a blank frame.
lit=$(/usr/bin/python3 - "$work/posed.png" <<'PY'
import sys, zlib, struct
d = open(sys.argv[1], 'rb').read(); assert d[:8] == b'\x89PNG\r\n\x1a\n'
i, idat, w = 8, b'', 0
while i < len(d):
    n, t = struct.unpack('>I4s', d[i:i+8]); c = d[i+8:i+8+n]; i += 12 + n
    if t == b'IHDR': w, h, depth, ctype = struct.unpack('>IIBB', c[:10])
    if t == b'IDAT': idat += c
raw = zlib.decompress(idat); ch = {2: 3, 6: 4}[ctype]; stride = w * ch + 1
# Count rows' non-zero bytes after undoing nothing: a filtered zero row stays zero, so any
# non-zero filtered byte marks a lit pixel region; count pixels with any non-zero channel.
lit = 0; prev = bytearray(w * ch)
for y in range(h):
    f = raw[y*stride]; line = bytearray(raw[y*stride+1:(y+1)*stride])
    for x in range(len(line)):
        a = line[x-ch] if x >= ch else 0; b = prev[x]; c2 = prev[x-ch] if x >= ch else 0
        if f == 1: line[x] = (line[x] + a) & 255
        elif f == 2: line[x] = (line[x] + b) & 255
        elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c2; pa, pb, pc = abs(p-a), abs(p-b), abs(p-c2)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c2)) & 255
    lit += sum(1 for x in range(w) if any(line[x*ch:x*ch+3])); prev = line
print(lit)
PY
)
echo "lit pixels: $lit"
(( lit > 2000 )) || { echo "FAIL: the render is (nearly) empty"; exit 1; }
if "$work/example/rig_pose_render" "$work/missing.ply" "$work/x.png" 2>"$work/err.txt"; then
  echo "FAIL: a missing avatar was accepted"; exit 1
fi
grep -q "missing.ply" "$work/err.txt" || { echo "FAIL: the error does not name the file"; cat "$work/err.txt"; exit 1; }
[[ ! -e $work/x.png ]] || { echo "FAIL: output written on error"; exit 1; }
echo "PASS"
