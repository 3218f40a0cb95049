#!/usr/bin/env bash
# Recovery, for real: the app under Xvfb makes three edits (two Deletes and a chat command),
# is killed with SIGKILL, and its recovery file holds every node. A plain restart offers it
# (status file: "recovery": {"offered": true, "nodes": 4}); `editroom --recover` restores the
# project with every node and the scene of the last one.
#
#   tests/xvfb_recover.sh [path/to/editroom]      (default: target/debug/editroom)
set -euo pipefail

BIN=${1:-${CARGO_TARGET_DIR:-target}/debug/editroom}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
[ -x "$BIN" ] || { echo "xvfb_recover: no executable at $BIN" >&2; exit 2; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export EDITROOM_STATUS_FILE="$WORK/status.json" EDITROOM_CONFIG_DIR="$WORK/config" EDITROOM_DATA_DIR="$WORK/data"
export EDITROOM_FURNITURE_DIR="$WORK/no-user-furniture" WGPU_BACKEND=vulkan XDG_RUNTIME_DIR="$WORK/xdg"
mkdir -p -m 700 "$XDG_RUNTIME_DIR"
export BIN WORK SCENE="$ROOT/assets/scenes/bedroom.room.json"

export XVFB_LIB="$ROOT/tests/xvfb_lib.sh"
xvfb-run -a -s "-screen 0 1280x800x24" bash -euo pipefail -c '
  source "$XVFB_LIB"
  log() { echo "xvfb_recover: $*" >&2; }
  APP=""
  start() { rm -f "$EDITROOM_STATUS_FILE"; "$BIN" "$@" >>"$WORK/app.log" 2>&1 & APP=$!; }
  trap "kill -9 \$APP 2>/dev/null || true" EXIT
  wait_for() {
    local deadline=$((SECONDS + $1))
    while [ $SECONDS -lt $deadline ]; do
      if ! kill -0 "$APP" 2>/dev/null; then log "the app exited"; tail -20 "$WORK/app.log" >&2; exit 1; fi
      if [ -f "$EDITROOM_STATUS_FILE" ] && grep -q -- "$2" "$EDITROOM_STATUS_FILE"; then return 0; fi
      sleep 0.2
    done
    log "timed out waiting for $2"; cat "$EDITROOM_STATUS_FILE" >&2 || true; tail -20 "$WORK/app.log" >&2; exit 1
  }
  window() { find_window; }
  # wait_py SECONDS EXPR: until EXPR holds for the status file read as d.
  wait_py() {
    local deadline=$((SECONDS + $1))
    while [ $SECONDS -lt $deadline ]; do
      if ! kill -0 "$APP" 2>/dev/null; then log "the app exited"; tail -20 "$WORK/app.log" >&2; exit 1; fi
      if python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$EDITROOM_STATUS_FILE" 2>/dev/null; then return 0; fi
      sleep 0.2
    done
    log "timed out waiting for $2"; cat "$EDITROOM_STATUS_FILE" >&2 || true; exit 1
  }
  target_of() { grep -o "\"$1\": \"[0-9-]* [0-9-]*\"" "$EDITROOM_STATUS_FILE" | head -1 | sed -E "s/.*: \"([0-9-]+) ([0-9-]+)\"/\1 \2/"; }
  delete() {
    read -r X Y < <(target_of "$1")
    xdotool mousemove --window "$WID" "$X" "$Y"; sleep 0.3; xdotool click 1
    wait_for 30 "\"selected\": \"$1\""
    xdotool key Delete
    wait_for 30 "\"entries\": $2,"
  }

  start open "$SCENE"
  wait_for 180 "\"double_bed-1\": \""
  window
  xdotool windowfocus "$WID" 2>/dev/null || true
  delete stool-1 2
  delete wardrobe-1 3
  xdotool key ctrl+l
  wait_for 30 "\"focus\": \"chat\""
  xdotool type --delay 20 "move the desk 20 cm back"
  xdotool key Return
  wait_for 240 "desk-1 moved 0.20 m back"
  wait_for 30 "\"entries\": 4,"
  DESK=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1]))[\"scene\"]; print([o for o in s[\"objects\"] if o[\"id\"]==\"desk-1\"][0][\"position\"])" "$EDITROOM_STATUS_FILE")
  sleep 0.5
  kill -9 "$APP"; wait "$APP" 2>/dev/null || true
  ls "$EDITROOM_DATA_DIR/recovery"/recovery-*.editroom >/dev/null || { log "no recovery file after kill -9"; exit 1; }
  log "killed with SIGKILL after 3 edits; recovery file: $(ls "$EDITROOM_DATA_DIR/recovery")"

  # A plain start offers it.
  start
  wait_py 180 "d[\"recovery\"] == {\"offered\": True, \"nodes\": 4}"
  log "a plain start offers it (4 nodes)"
  kill -9 "$APP"; wait "$APP" 2>/dev/null || true

  # --recover restores it without asking: every node, the last scene.
  start --recover
  wait_py 180 "d[\"history\"][\"entries\"] == 4 and d[\"history\"][\"current\"] == 3"
  python3 - "$EDITROOM_STATUS_FILE" "$DESK" <<PY
import json, sys
d = json.load(open(sys.argv[1]))
ids = [o["id"] for o in d["scene"]["objects"]]
assert "stool-1" not in ids and "wardrobe-1" not in ids, ids
desk = [o for o in d["scene"]["objects"] if o["id"] == "desk-1"][0]["position"]
assert str(desk) == sys.argv[2].replace("(", "[").replace(")", "]"), (desk, sys.argv[2])
assert d["dirty"], "restored work is unsaved"
PY
  log "--recover restored 4 nodes, the current one with the moved desk and without the stool and the wardrobe"

  # During a long drag the recovery file is written again (every 30 s while a preview is shown,
  # the pointer moving or held still), so a crash mid-drag loses at most that much.
  OWN="$EDITROOM_DATA_DIR/recovery/recovery-$APP.editroom"
  wait_for 30 "\"double_bed-1\": \""
  window
  xdotool windowfocus "$WID" 2>/dev/null || true
  read -r X Y < <(target_of double_bed-1)
  T0=$(date +%s)
  xdotool mousemove --window "$WID" "$X" "$Y" mousedown 1
  # Ten pixels over in five steps, then held perfectly still: no event reaches the app.
  for k in 1 2 3 4 5; do xdotool mousemove --window "$WID" "$((X + 2 * k))" "$Y"; sleep 0.2; done
  sleep 32
  WRITTEN=$(stat -c %Y "$OWN" 2>/dev/null || echo 0)
  xdotool mouseup 1
  [ "$WRITTEN" -ge $((T0 + 25)) ] || { log "not written during a 33 s drag held still, begun at $T0 (mtime $WRITTEN)"; ls -l --time-style=+%s "$EDITROOM_DATA_DIR/recovery" >&2; exit 1; }
  log "the recovery file was written $((WRITTEN - T0)) s into a 33 s drag held still after its first second"

  # A clean quit (Ctrl+Q, the changes discarded in the question) removes it.
  xdotool key ctrl+q
  wait_for 30 "\"Discard\": \""
  read -r X Y < <(grep -o "\"Discard\": \"[0-9-]* [0-9-]*\"" "$EDITROOM_STATUS_FILE" | sed -E "s/.*: \"([0-9-]+) ([0-9-]+)\"/\1 \2/")
  xdotool mousemove --window "$WID" "$X" "$Y"; sleep 0.3; xdotool click 1
  # Running, not a zombie waiting to be reaped.
  alive() { local st; st=$(ps -o stat= -p "$APP" 2>/dev/null || true); [ -n "$st" ] && [[ $st != Z* ]]; }
  for _ in $(seq 1 100); do alive || break; sleep 0.2; done
  if alive; then log "Discard did not quit"; exit 1; fi
  [ ! -e "$OWN" ] || { log "a clean quit left its recovery file $OWN"; exit 1; }
  log "Ctrl+Q, Discard: the app quit and removed its recovery file"
  log "PASS"
'
