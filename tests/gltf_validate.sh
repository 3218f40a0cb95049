#!/usr/bin/env bash
# The glTF export checked by the Khronos glTF validator (npm package gltf-validator): the
# three demo rooms and an L-shaped hand-made room, each exported with `editroom export
# --format glb`, must have no errors and no warnings (infos and hints are printed), and hold
# one mesh node per object, door and window of the scene by id, besides the floor and walls.
#
#   tests/gltf_validate.sh [path/to/editroom]      (default: target/debug/editroom)
# The validator is installed once into $EDITROOM_NPM_CACHE (default ~/.cache/editroom-npm).
set -euo pipefail

BIN=${1:-${CARGO_TARGET_DIR:-target}/debug/editroom}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
[ -x "$BIN" ] || { echo "gltf_validate: no executable at $BIN" >&2; exit 2; }
NPM_CACHE=${EDITROOM_NPM_CACHE:-$HOME/.cache/editroom-npm}
if [ ! -f "$NPM_CACHE/node_modules/gltf-validator/package.json" ]; then
  mkdir -p "$NPM_CACHE"
  npm install --prefix "$NPM_CACHE" --no-audit --no-fund --silent gltf-validator@2.0.0-dev.3.10 \
    || { echo "gltf_validate: could not install gltf-validator from npm" >&2; exit 1; }
fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export EDITROOM_FURNITURE_DIR="$WORK/no-user-furniture"
files=()
for room in "$ROOT/assets/scenes/bedroom.room.json" "$ROOT/assets/scenes/living_room.room.json" \
            "$ROOT/assets/scenes/dining_room.room.json" "$ROOT/tests/data/rooms/living_open.room.json"; do
  out="$WORK/$(basename "$room" .room.json).glb"
  "$BIN" export "$room" --format glb --out "$out" > "$WORK/export.txt"
  head -1 "$WORK/export.txt"
  files+=("$out=$room")
done
NODE_PATH="$NPM_CACHE/node_modules" node "$ROOT/tests/gltf/validate.js" "${files[@]}"
echo "gltf_validate: ok"
