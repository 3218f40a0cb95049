#!/usr/bin/env bash
# Real-window test: start the app under Xvfb on lavapipe (Vulkan), click objects with xdotool
# at the window pixels the app reports, and check the selection through its status file.
# Then Delete removes the selection and Ctrl+Z brings it back; then a command typed into the
# chat (Ctrl+L focuses it) runs on the worker and its result arrives, and the UI keeps drawing
# at least 5 frames a second while an add denoises (fps from the status file). The picture is
# checked on real pixels: object colours at their click targets, the panels' background.
#
#   tests/xvfb_select.sh [path/to/editroom]      (default: target/debug/editroom)
#
# Needs (installed by .ci/run, not here): xvfb xdotool x11-apps (xwd) mesa-vulkan-drivers libvulkan1.
# Every wait is bounded; exits non-zero on failure.
set -euo pipefail

BIN=${1:-${CARGO_TARGET_DIR:-target}/debug/editroom}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SCENE="$ROOT/assets/scenes/bedroom.room.json"
[ -x "$BIN" ] || { echo "xvfb_select: no executable at $BIN" >&2; exit 2; }
for tool in xvfb-run xdotool xwd python3; do
  command -v "$tool" >/dev/null || { echo "xvfb_select: $tool is not installed" >&2; exit 2; }
done

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export EDITROOM_STATUS_FILE="$WORK/status.json"
export EDITROOM_CONFIG_DIR="$WORK/config"
export EDITROOM_DATA_DIR="$WORK/data"
export EDITROOM_FURNITURE_DIR="$WORK/no-user-furniture"
export WGPU_BACKEND=vulkan
# A private runtime dir: quiets "XDG_RUNTIME_DIR is invalid" from the Wayland probe.
export XDG_RUNTIME_DIR="$WORK/xdg"
mkdir -p -m 700 "$XDG_RUNTIME_DIR"
export BIN SCENE WORK

export XVFB_LIB="$ROOT/tests/xvfb_lib.sh" XWD_PY="$ROOT/tests/xwd.py"
xvfb-run -a -s "-screen 0 1280x800x24" bash -euo pipefail -c '
  source "$XVFB_LIB"
  log() { echo "xvfb_select: $*" >&2; }
  "$BIN" open "$SCENE" >"$WORK/app.log" 2>&1 &
  APP=$!
  cleanup() { kill "$APP" 2>/dev/null || true; wait "$APP" 2>/dev/null || true; }
  trap cleanup EXIT

  # wait_for SECONDS PATTERN: until the status file contains PATTERN.
  wait_for() {
    local deadline=$((SECONDS + $1))
    while [ $SECONDS -lt $deadline ]; do
      if ! kill -0 "$APP" 2>/dev/null; then log "the app exited"; cat "$WORK/app.log" >&2; exit 1; fi
      if [ -f "$EDITROOM_STATUS_FILE" ] && grep -q -- "$2" "$EDITROOM_STATUS_FILE"; then return 0; fi
      sleep 0.2
    done
    log "timed out waiting for $2"; cat "$EDITROOM_STATUS_FILE" >&2 || true; tail -20 "$WORK/app.log" >&2; exit 1
  }
  target_of() { grep -o "\"$1\": \"[0-9-]* [0-9-]*\"" "$EDITROOM_STATUS_FILE" | head -1 | sed -E "s/.*: \"([0-9-]+) ([0-9-]+)\"/\1 \2/"; }

  wait_for 180 "\"double_bed-1\": \""
  find_window
  log "window $WID"
  xdotool windowfocus "$WID" 2>/dev/null || true

  click_and_check() {
    read -r X Y < <(target_of "$1")
    [ -n "${X:-}" ] || { log "no click target for $1"; exit 1; }
    log "click $1 at $X,$Y"
    xdotool mousemove --window "$WID" "$X" "$Y"
    sleep 0.3
    xdotool click 1
    wait_for 30 "\"selected\": \"$1\""
    log "selected $1"
  }
  click_and_check double_bed-1
  click_and_check wardrobe-1

  N=$(grep -o "\"objects\": [0-9]*" "$EDITROOM_STATUS_FILE" | grep -o "[0-9]*$")
  xdotool key Delete
  wait_for 30 "\"objects\": $((N - 1)),"
  log "Delete removed wardrobe-1"
  xdotool key ctrl+z
  wait_for 30 "\"objects\": $N,"
  log "Ctrl+Z restored it"

  # The picture itself: in the top view with category colours, the window pixel at each
  # object click target has the colour of that object (xwd captures the real window).
  xdotool key Escape
  sleep 0.3
  xdotool key t c
  sleep 2
  xwd -id "$WID" -silent >"$WORK/window.xwd"
  python3 - "$WORK/window.xwd" "$EDITROOM_STATUS_FILE" <<PY
import json, os, sys
sys.path.insert(0, os.path.dirname(os.environ["XWD_PY"]))
import xwd
pixel = xwd.load(sys.argv[1]).pixel
st = json.load(open(sys.argv[2]))
ok, bad = 0, []
for oid, xy in st["targets"].items():
    x, y = map(int, xy.split())
    want = tuple(map(int, st["colors"][oid].split()))
    got = pixel(x, y)
    if max(abs(a - b) for a, b in zip(got, want)) <= 24:
        ok += 1
    else:
        bad.append(f"{oid} at {x},{y}: {got} not {want}")
n = len(st["targets"])
print(f"xvfb_select: {ok}/{n} objects show their colour at their target", file=sys.stderr)
assert st["targets"] and ok * 10 >= len(st["targets"]) * 8, bad
# The panels are not filled: the window is cleared to their colour (the dark panel fill of egui,
# grey 27). An empty spot in the tools panel and in the chat panel must show exactly that.
for x, y in [(100, 600), (1150, 600)]:
    assert pixel(x, y) == (27, 27, 27), f"panel background at {x},{y} is {pixel(x, y)}, not (27, 27, 27)"
PY
  xdotool key c
  sleep 0.5

  # The chat: focus it, type a command, Enter; the worker plans and edits; the result message
  # and the moved desk arrive in the status file.
  xdotool key ctrl+l
  wait_for 30 "\"focus\": \"chat\""
  xdotool type --delay 20 "move the desk 20 cm back"
  xdotool key Return
  wait_for 30 "\"state\": \"running\"\|desk-1 moved 0.20 m back"
  FPS_RUNNING=$(grep -o "\"fps\": [0-9]*" "$EDITROOM_STATUS_FILE" | grep -o "[0-9]*$" || echo 0)
  wait_for 240 "desk-1 moved 0.20 m back"
  wait_for 30 "\"state\": \"idle\""
  log "chat edit done (UI fps while running: $FPS_RUNNING)"
  # Delete made node 1, Ctrl+Z went back to the root, so the chat edit is a second branch.
  grep -q "\"branches\": 2" "$EDITROOM_STATUS_FILE" && grep -q "\"current\": 2" "$EDITROOM_STATUS_FILE" \
    || { log "expected the chat edit as node 2 on a second branch"; cat "$EDITROOM_STATUS_FILE" >&2; exit 1; }
  # While a command denoises on the worker the UI keeps drawing: the worker asks for a frame
  # ten times a second, so the fps in the status file (frames in the last second) stays at 5 or more.
  xdotool key ctrl+l
  xdotool type --delay 20 "add a stool in front of the desk"
  xdotool key Return
  SAMPLES=""
  for _ in $(seq 1 1200); do
    sleep 0.25
    if grep -q "\"state\": \"running\"" "$EDITROOM_STATUS_FILE"; then
      SAMPLES="$SAMPLES $(grep -o "\"fps\": [0-9]*" "$EDITROOM_STATUS_FILE" | grep -o "[0-9]*$")"
    elif [ -n "$SAMPLES" ]; then break; fi
  done
  MEDIAN=$(echo $SAMPLES | tr " " "\n" | sort -n | awk "{a[NR]=\$1} END {print (NR ? a[int((NR+1)/2)] : 0)}")
  log "UI fps while denoising the add: $SAMPLES (median $MEDIAN)"
  [ "$(echo $SAMPLES | wc -w)" -ge 2 ] && [ "$MEDIAN" -ge 5 ] || { log "the UI did not keep drawing while the worker ran"; exit 1; }
  wait_for 60 "\"state\": \"idle\""
  sleep 1.5
  log "idle: $(grep -o "\"fps\": [0-9]*\|\"view_fps\": [0-9]*" "$EDITROOM_STATUS_FILE" | tr "\n" " ")"
  log "PASS"
'
