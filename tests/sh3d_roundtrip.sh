#!/usr/bin/env bash
# The Sweet Home 3D round trip, checked by Sweet Home 3D's own reader (tests/sh3d/run.sh, the
# jar of the Debian package `sweethome3d`):
#  1. the three demo rooms and an L-shaped hand-made room, exported as new homes: Sweet Home
#     3D reads the same furniture (centre, elevation, size, angle), every model loads;
#  2. a multi-room home written by Sweet Home 3D's own writer: each room imported, its pieces
#     agree with what Sweet Home 3D reads; the living room edited (a move, a removal, an add)
#     and saved back into the home: Sweet Home 3D reads the edit, everything else unchanged;
#  3. a two-level home written by Sweet Home 3D (the same outline on both levels): the upstairs
#     room imported alone, edited, exported (refused without --room, which tells the levels
#     apart): Sweet Home 3D reads the upstairs edit and the ground floor unchanged.
#
#   tests/sh3d_roundtrip.sh [path/to/editroom]      (default: target/debug/editroom)
set -euo pipefail

BIN=${1:-${CARGO_TARGET_DIR:-target}/debug/editroom}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
[ -x "$BIN" ] || { echo "sh3d_roundtrip: no executable at $BIN" >&2; exit 2; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
export EDITROOM_FURNITURE_DIR="$WORK/no-user-furniture"
SH3D="$ROOT/tests/sh3d/run.sh"
COMPARE="$ROOT/tests/sh3d/compare.py"

echo "== 1. EditRoom rooms as new homes, read by Sweet Home 3D"
for room in "$ROOT/assets/scenes/bedroom.room.json" "$ROOT/assets/scenes/living_room.room.json" \
            "$ROOT/assets/scenes/dining_room.room.json" "$ROOT/tests/data/rooms/living_open.room.json"; do
  name=$(basename "$room" .room.json)
  "$BIN" export "$room" --format sh3d --out "$WORK/$name.sh3d" >/dev/null
  "$SH3D" read "$WORK/$name.sh3d" --load-models > "$WORK/$name.json"
  python3 "$COMPARE" scene "$room" "$WORK/$name.json"
  # Its doors and windows: door-or-window pieces centred in the new walls (10 cm: 5 cm out).
  python3 - "$room" > "$WORK/$name.box" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["room"]
pts = r.get("floor") or [[-r["size"][0] / 2, -r["size"][2] / 2], [r["size"][0] / 2, r["size"][2] / 2]]
xs, zs = [p[0] * 100 for p in pts], [p[1] * 100 for p in pts]
print(min(xs), min(zs), max(xs), max(zs))
PY
  # (the floor's bounding box centred on the origin: an exported room keeps its coordinates)
  read -r x0 z0 x1 z1 < "$WORK/$name.box"
  python3 "$COMPARE" openings "$room" "$WORK/$name.json" "$x0" "$z0" "$x1" "$z1" 6
done

echo "== 2. A home written by Sweet Home 3D, imported, edited, saved back"
"$SH3D" write "$WORK/home.sh3d" > "$WORK/home.json"
"$BIN" import "$WORK/home.sh3d" --room Bedroom --out "$WORK/bedroom.room.json"
"$BIN" import "$WORK/home.sh3d" --room "Living room" --out "$WORK/living.room.json"
# Bedroom: bed, two bedside tables, wardrobe (not the table lamp); living room: 10 of its 12
# pieces (not the flat TV and the plant).
python3 "$COMPARE" imported "$WORK/bedroom.room.json" "$WORK/home.json" 605 5 995 345 4
python3 "$COMPARE" imported "$WORK/living.room.json" "$WORK/home.json" 5 5 595 595 10
# Their doors and windows, placed by Sweet Home 3D in its walls (10 cm thick), are the rooms'
# openings: the bedroom's door in the partition and window in the north wall; the living
# room's door, front door and double window.
python3 "$COMPARE" openings "$WORK/bedroom.room.json" "$WORK/home.json" 605 5 995 345 6
python3 "$COMPARE" openings "$WORK/living.room.json" "$WORK/home.json" 5 5 595 595 6
cat > "$WORK/ops.json" <<'EOF'
[{"op":"translate","target":"coffee_table-1","direction":"right","distance":0.3},
 {"op":"remove","target":"armchair-1"},
 {"op":"add","category":"lounge_chair","description":"a grey fabric lounge chair","relation":"right of","reference":"tv_stand-1"}]
EOF
"$BIN" edit --scene "$WORK/living.room.json" --ops "$WORK/ops.json" --out "$WORK/living-edited.room.json" 2>&1 | grep '^op '
# The edit as asked: the table 0.30 m right (+x), nothing else of it changed; the armchair gone;
# one lounge chair, right of the tv stand; every other object as it was.
python3 - "$WORK/living.room.json" "$WORK/living-edited.room.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
get = lambda s, i: next((o for o in s["objects"] if o["id"] == i), None)
t0, t1 = get(a, "coffee_table-1"), get(b, "coffee_table-1")
dx = t1["position"][0] - t0["position"][0]
assert abs(dx - 0.30) < 0.005 and t1["position"][1:] == t0["position"][1:] and (t1["size"], t1["yaw"]) == (t0["size"], t0["yaw"]), (t0, t1)
assert get(b, "armchair-1") is None
new = [o for o in b["objects"] if o["category"] == "lounge_chair"]
tv = get(b, "tv_stand-1")
assert len(new) == 1 and new[0]["position"][0] > tv["position"][0] + tv["size"][2] / 2, (new, tv)
kept = [o for o in a["objects"] if o["id"] not in ("coffee_table-1", "armchair-1")]
assert all(o in b["objects"] for o in kept) and len(b["objects"]) == len(a["objects"]), "an object the ops did not name changed"
print(f"sh3d_roundtrip: coffee_table-1 moved {dx:+.3f} m in x, armchair-1 removed, {new[0]['id']} added right of tv_stand-1")
PY
"$BIN" export "$WORK/living-edited.room.json" --format sh3d --base "$WORK/home.sh3d" --out "$WORK/home-edited.sh3d"
"$SH3D" read "$WORK/home-edited.sh3d" --load-models > "$WORK/home-edited.json"
python3 "$COMPARE" edited "$WORK/living.room.json" "$WORK/living-edited.room.json" "$WORK/home.json" "$WORK/home-edited.json" 5 5 595 595
echo "== 3. Two levels with the same outline, written by Sweet Home 3D: the upstairs room edited"
"$SH3D" write "$WORK/levels.sh3d" --levels > "$WORK/levels.json"
"$BIN" import "$WORK/levels.sh3d" --room Study --type bedroom --out "$WORK/study.room.json" | tee "$WORK/import.txt"
grep -q 'room 1 "Study" on level "Upstairs"' "$WORK/import.txt"
echo '[{"op":"translate","target":"desk-1","direction":"right","distance":0.5}]' > "$WORK/desk.json"
"$BIN" edit --scene "$WORK/study.room.json" --ops "$WORK/desk.json" --out "$WORK/study-edited.room.json" >/dev/null 2>&1
# Without --room the export cannot tell the levels apart: refused, nothing written.
if "$BIN" export "$WORK/study-edited.room.json" --format sh3d --base "$WORK/levels.sh3d" --out "$WORK/levels-edited.sh3d" 2> "$WORK/refused.txt"; then
  echo "sh3d_roundtrip: an export that cannot tell two levels apart was not refused" >&2; exit 1
fi
grep -q 'choose one with --room' "$WORK/refused.txt" && [ ! -e "$WORK/levels-edited.sh3d" ]
"$BIN" export "$WORK/study-edited.room.json" --format sh3d --base "$WORK/levels.sh3d" --room Study --out "$WORK/levels-edited.sh3d"
"$SH3D" read "$WORK/levels-edited.sh3d" > "$WORK/levels-edited.json"
python3 - "$WORK/levels.json" "$WORK/levels-edited.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
key = lambda p: (p["level"], p["name"])
before, after = ({key(p): p for p in h["furniture"]} for h in (a, b))
assert sorted(before) == sorted(after), (sorted(before), sorted(after))
desk = ("Upstairs", "Desk")
assert abs(after[desk]["x"] - before[desk]["x"] - 50) < 0.01, (before[desk], after[desk])
assert {k: v for k, v in after[desk].items() if k != "x"} == {k: v for k, v in before[desk].items() if k != "x"}
assert all(after[k] == before[k] for k in before if k != desk), "a piece the edit did not touch changed"
assert a["rooms"] == b["rooms"] and a["walls"] == b["walls"]
print(f"sh3d_roundtrip: two levels: the upstairs desk moved {after[desk]['x'] - before[desk]['x']:+.1f} cm in x, the ground floor's {len(before) - 1} pieces unchanged")
PY
echo "sh3d_roundtrip: ok"
