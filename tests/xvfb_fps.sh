#!/usr/bin/env bash
# Frame rates of the real window under Xvfb (1280x800) on lavapipe, with continuous repaint
# (every frame is drawn, so the status file's `fps` is the UI's own limit): idle, and while a
# chat command of three adds is denoised on the worker. Then, in a second window without
# continuous repaint (as the app runs), how long that command takes once the models are
# loaded, against `editroom edit` on the command line with the same seed, whose own time
# includes loading them. The script reads the status file with bash builtins four times a
# second and spawns one xdotool per keystroke burst, so it does not load the machine it
# measures. A measurement, not a test: prints the medians and exits 0 when both phases were
# sampled.
#
#   tests/xvfb_fps.sh [path/to/editroom]      (default: target/release/editroom)
set -euo pipefail
BIN=${1:-${CARGO_TARGET_DIR:-target}/release/editroom}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export EDITROOM_STATUS_FILE="$WORK/status.json" EDITROOM_CONFIG_DIR="$WORK/config" EDITROOM_DATA_DIR="$WORK/data" EDITROOM_FURNITURE_DIR="$WORK/none"
export WGPU_BACKEND=vulkan XDG_RUNTIME_DIR="$WORK/xdg" BIN WORK SCENE="$ROOT/assets/scenes/bedroom.room.json"
export FIVE="move the desk 10 cm back, move the stool 10 cm right, rotate the chair 30 degrees, make the tv stand 5% smaller and move nightstand-1 10 cm left"
export COMMAND="add a stool in front of the desk, add a nightstand left of the bed and add a pendant lamp above the bed"
mkdir -p -m 700 "$XDG_RUNTIME_DIR"
# The app edits with seed 0, as `editroom edit` does by default: the same command and seed.
mkdir -p "$EDITROOM_CONFIG_DIR"
echo '{"format": "editroom-settings", "seed": 0}' >"$EDITROOM_CONFIG_DIR/settings.json"
export XVFB_LIB="$ROOT/tests/xvfb_lib.sh" COMMAND
session() {
  EDITROOM_CONTINUOUS_REPAINT=$1 PHASE=$2 xvfb-run -a -s "-screen 0 1280x800x24" bash -euo pipefail -c '
  source "$XVFB_LIB"
  rm -f "$EDITROOM_STATUS_FILE"
  "$BIN" open "$SCENE" >"$WORK/app-$PHASE.log" 2>&1 &
  APP=$!
  trap "kill $APP 2>/dev/null || true" EXIT
  status() { if [ -f "$EDITROOM_STATUS_FILE" ]; then STATUS=$(<"$EDITROOM_STATUS_FILE"); else STATUS=""; fi; }
  field() { [[ $STATUS =~ \"$1\":\ ([0-9]+) ]] && echo "${BASH_REMATCH[1]}" || echo 0; }
  state() { [[ $STATUS =~ \"state\":\ \"([a-z]+)\" ]] && echo "${BASH_REMATCH[1]}" || echo none; }
  now() { echo "$EPOCHREALTIME"; }
  for _ in $(seq 1 900); do status; [[ $STATUS == *"\"double_bed-1\": \""* ]] && break; sleep 0.2; done
  find_window
  xdotool windowsize "$WID" 1280 800 windowfocus "$WID" 2>/dev/null || true
  # Runs the chat command, sampling fps while the worker runs into file $1; prints the seconds.
  run() {
    xdotool key ctrl+l sleep 0.3 type --delay 10 "$COMMAND"
    xdotool key Return
    local start; start=$(now)
    : >"$1"
    for _ in $(seq 1 1200); do
      sleep 0.25; status
      if [ "$(state)" = running ]; then echo "$(field fps) $(field view_fps)" >>"$1"; fi
      if [ "$(state)" = idle ] && [ -s "$1" ]; then break; fi
    done
    awk "BEGIN { printf \"%.2f\", $(now) - $start }"
  }
  # Runs command $1, which is quick, and prints the seconds from Return until its result is in
  # the chat (one more result footer), polling 20 times a second.
  quick() {
    footers() { local rest=${STATUS//" s · seed"/}; echo $(( ${#STATUS} - ${#rest} )); }
    status; local before; before=$(footers)
    xdotool key ctrl+l sleep 0.3 type --delay 10 "$1"
    xdotool key Return
    local start; start=$(now)
    for _ in $(seq 1 600); do
      sleep 0.05; status
      [ "$(footers)" != "$before" ] && [ "$(state)" = idle ] && break
    done
    awk "BEGIN { printf \"%.2f\", $(now) - $start }"
  }
  sleep 3
  if [ "$PHASE" = fps ]; then
    : >"$WORK/idle"
    for _ in $(seq 1 20); do sleep 0.5; status; echo "$(field fps) $(field view_fps)" >>"$WORK/idle"; done
    run "$WORK/run" >/dev/null
  else
    run "$WORK/first" >"$WORK/first_s"
    xdotool key ctrl+z; sleep 1
    # Timed as the quick command is (polled 20 times a second, not 4), so the figure is not
    # rounded up by a quarter second.
    quick "$COMMAND" >"$WORK/app_s"
    # The time the worker itself took for that run, from the result footer ("(1.20 s · seed 7)").
    status
    [[ $STATUS =~ \(([0-9.]+)\ s\ ·\ seed[^\(]*$ ]] && echo "${BASH_REMATCH[1]}" >"$WORK/worker_s" || echo "-" >"$WORK/worker_s"
    xdotool key ctrl+z; sleep 1
    quick "$FIVE" >"$WORK/five_s"
  fi
  '
}
median() { sort -n | awk '{a[NR]=$1} END {print (NR ? a[int((NR+1)/2)] : "-")}'; }
session 1 fps
session 0 time
START=$EPOCHREALTIME
"$BIN" edit --scene "$SCENE" --command "$COMMAND" --out "$WORK/cli.room.json" >/dev/null 2>&1
CLI_S=$(awk "BEGIN { printf \"%.2f\", $EPOCHREALTIME - $START }")
echo "continuous repaint, idle: UI fps median $(cut -d" " -f1 "$WORK/idle" | median), 3D-view fps median $(cut -d" " -f2 "$WORK/idle" | median) ($(wc -l <"$WORK/idle") samples)"
echo "continuous repaint, denoising: UI fps median $(cut -d" " -f1 "$WORK/run" | median), 3D-view fps median $(cut -d" " -f2 "$WORK/run" | median) ($(wc -l <"$WORK/run") samples)"
echo "\"$COMMAND\": app $(<"$WORK/app_s") s with the models loaded (the worker's own time $(<"$WORK/worker_s") s; first run: $(<"$WORK/first_s") s); command line $CLI_S s including loading them"
echo "five numeric ops (\"$FIVE\"): app $(<"$WORK/five_s") s from Return until the result is in the chat"
[ -s "$WORK/idle" ] && [ -s "$WORK/run" ] || { tail -5 "$WORK"/app-*.log >&2; exit 1; }
