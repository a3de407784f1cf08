#!/usr/bin/env bash
# Fetches the third-party JavaScript tools that the engine hand-off checks
# (tests/handoff/engines/) run against our glTF files, into a cache outside the repository.
# Quiet and quick when they are already there at the pinned versions; never commit them.
#
#   scripts/fetch_npm_tools.sh           install what is missing or at another version
#   scripts/fetch_npm_tools.sh --check   only verify: exit 0 if all are present at the pinned
#                                        versions, 1 if not
#   scripts/fetch_npm_tools.sh --print-dir   print the cache directory and exit
#
# Cache: $SPLATRIG_NPM_DIR, default ~/.cache/splatrig/npm (its node_modules/ holds the tools).
# Packages (exact versions; their own dependencies pinned below too where they have any):
#   gltf-validator              the Khronos glTF validator (Dart compiled to JS)
#   @playcanvas/splat-transform splat format converter; reads and writes KHR_gaussian_splatting
#   playwright-core             drives a headless Chromium (Debian's /usr/bin/chromium; no
#                               browser download: playwright-core never fetches one)
#   @babylonjs/core, @babylonjs/loaders (+ babylonjs-gltf2interface, the loaders' peer)
#                               Babylon.js; its glTF loader has KHR_gaussian_splatting since 9.16.1
#   three, @sparkjsdev/spark (+ fflate, Spark's one dependency)
#                               three.js and Spark: the page of `splatrig view` / `export --html`
#                               (Spark's SplatSkinning poses the splats on the GPU)
# Install scripts are not run (--ignore-scripts): none of these needs one on Linux.
set -euo pipefail

readonly kPackages=(
  "gltf-validator@2.0.0-dev.3.10"
  "@playcanvas/splat-transform@3.13.1"
  "playwright-core@1.66.1"
  "@babylonjs/core@9.33.1"
  "@babylonjs/loaders@9.33.1"
  "babylonjs-gltf2interface@9.33.1"
  "three@0.187.0"
  "@sparkjsdev/spark@2.2.0"
  "fflate@0.8.2"
  # What those depend on, pinned here where they give ranges: splat-transform's peer playcanvas
  # (and its @types/webxr), its own @adobe/spz and webgpu (with @webgpu/types, debug, ms).
  "playcanvas@2.24.3"
  "@types/webxr@0.5.24"
  "@adobe/spz@0.3.2"
  "webgpu@0.6.2"
  "@webgpu/types@0.1.74"
  "debug@4.4.3"
  "ms@2.1.3"
)

dir=${SPLATRIG_NPM_DIR:-${HOME:-/root}/.cache/splatrig/npm}

fail() {
  echo "fetch_npm_tools: $*" >&2
  exit 1
}

case "${1:-}" in
  "" | --check) ;;
  --print-dir)
    echo "$dir"
    exit 0
    ;;
  *) fail "unknown argument '$1' (use --check, --print-dir or nothing)" ;;
esac

# Prints "NAME: wanted W, got G" for each pinned package under $1/node_modules that is missing
# or at another version, nothing when all are right (one node run reads every package.json).
version_mismatches() {
  command -v node >/dev/null 2>&1 || { echo "node: not found"; return 0; }
  # shellcheck disable=SC2016  # JavaScript, not shell
  node -e '
    const fs = require("fs");
    const [root, ...specs] = process.argv.slice(1);
    for (const spec of specs) {
      const at = spec.lastIndexOf("@");
      const name = spec.slice(0, at), want = spec.slice(at + 1);
      let got = "";
      try {
        got = JSON.parse(fs.readFileSync(`${root}/node_modules/${name}/package.json`, "utf8")).version;
      } catch (e) { got = "(missing)"; }
      if (got !== want) console.log(`${name}: wanted ${want}, got ${got}`);
    }' "$1" "${kPackages[@]}"
}

# All pinned packages present under $1 at their versions?
tools_valid() {
  [ -d "$1/node_modules" ] && [ -z "$(version_mismatches "$1")" ]
}

if tools_valid "$dir"; then
  exit 0
fi
if [ "${1:-}" = "--check" ]; then
  echo "fetch_npm_tools: npm tools missing or at other versions in $dir" \
    "(run scripts/fetch_npm_tools.sh)" >&2
  exit 1
fi

command -v npm >/dev/null 2>&1 ||
  fail "npm not found (install Node.js and npm, e.g. apt-get install npm)"

echo "fetch_npm_tools: installing ${#kPackages[@]} pinned packages into $dir" >&2
parent=$(dirname "$dir")
mkdir -p "$parent" || fail "cannot create $parent"
tmp=$(mktemp -d "$parent/.npm-tools.XXXXXX") || fail "cannot create a temporary folder in $parent"
trap 'rm -rf "$tmp"' EXIT

# A quick look first, so an unreachable registry gets its own message.
if ! npm view --loglevel=error "${kPackages[0]}" version >"$tmp/view.log" 2>&1; then
  sed 's/^/  npm: /' "$tmp/view.log" | tail -5 >&2
  fail "cannot reach the npm registry (npm view ${kPackages[0]} failed); cache left unchanged"
fi

# Installed beside the cache and moved in whole, so a failed install leaves the old one.
if ! npm install --prefix "$tmp/tree" --no-save --no-audit --no-fund --no-package-lock \
    --ignore-scripts --loglevel=error "${kPackages[@]}" >"$tmp/install.log" 2>&1; then
  sed 's/^/  npm: /' "$tmp/install.log" | tail -10 >&2
  fail "npm install failed (is the npm registry reachable?); cache left unchanged"
fi
tools_valid "$tmp/tree" || {
  version_mismatches "$tmp/tree" | sed 's/^/  /' >&2
  fail "npm installed other versions than the pinned ones; cache left unchanged"
}

old="$parent/.npm-tools-old.$$"
if [ -e "$dir" ]; then
  mv "$dir" "$old" || fail "cannot move the old $dir aside"
fi
mv "$tmp/tree" "$dir" || fail "cannot move the new tools into $dir"
rm -rf "$old"

tools_valid "$dir" || fail "tools in $dir do not verify after installing"
echo "fetch_npm_tools: ok (${#kPackages[@]} packages in $dir)" >&2
