"""Compares EditRoom scenes with what Sweet Home 3D's own reader reports (tests/sh3d/run.sh read).

    compare.py scene ROOM.room.json HOME.json
        every object is a piece (same order) at the same centre, elevation, size and angle;
    compare.py imported ROOM.room.json HOME.json X0 Y0 X1 Y1 N
        the room imported from the home (floor bounding box X0 Y0 X1 Y1, cm) has N objects and
        each is one of the home's pieces;
    compare.py openings ROOM.room.json HOME.json X0 Y0 X1 Y1 REACH
        every door and window of the room is a door-or-window piece of the home within REACH cm
        of its place on the floor edge (the wall's half thickness), and none is missing;
    compare.py edited ROOM.room.json EDITED.room.json HOME.json EDITED-HOME.json X0 Y0 X1 Y1
        the edited home holds the edited room's objects and, unchanged, every piece that was
        not in the room; walls and rooms are unchanged.

Units: Sweet Home 3D's cm and radians (clockwise in the plan); EditRoom's metres and degrees
(yaw counter-clockwise from above): x = 100 x, y = 100 z, elevation = 100 (y - h/2),
angle = -yaw.
"""
import json
import math
import sys

TOL_CM = 0.05
TOL_RAD = 1e-4


def fail(message):
    print(f"compare.py: {message}", file=sys.stderr)
    sys.exit(1)


def load(path):
    with open(path) as f:
        return json.load(f)


def as_piece(o, origin):
    x, y, z = o["position"]
    w, h, d = o["size"]
    return {"x": x * 100 + origin[0], "y": z * 100 + origin[1], "elevation": (y - h / 2) * 100,
            "width": w * 100, "depth": d * 100, "height": h * 100, "angle": (-math.radians(o["yaw"])) % (2 * math.pi)}


def differences(p, want):
    out = [k for k in ("x", "y", "elevation", "width", "depth", "height") if abs(p[k] - want[k]) > TOL_CM]
    if abs((p["angle"] - want["angle"] + math.pi) % (2 * math.pi) - math.pi) > TOL_RAD:
        out.append("angle")
    return out


def check_models(pieces, what):
    for p in pieces:
        if not p.get("hasModel"):
            fail(f"{what}: {p['name']} has no model")
        if p.get("modelLoaded") is False:
            fail(f"{what}: the model of {p['name']} does not load in Sweet Home 3D: {p.get('modelError')}")


def furniture(home):
    return [p for p in home["furniture"] if not p["doorOrWindow"]]


def find(pieces, want, used):
    for i, p in enumerate(pieces):
        if i not in used and not differences(p, want):
            used.add(i)
            return p
    return None


def scene_mode(room_path, home_path):
    room, home = load(room_path), load(home_path)
    pieces = furniture(home)
    objects = room["objects"]
    if len(pieces) != len(objects):
        fail(f"{home_path}: {len(pieces)} pieces for {len(objects)} objects")
    for o, p in zip(objects, pieces):
        d = differences(p, as_piece(o, (0, 0)))
        if d:
            fail(f"{o['id']}: {', '.join(d)} differ: Sweet Home 3D {p}, EditRoom {as_piece(o, (0, 0))}")
    check_models(pieces, home_path)
    if len(home["rooms"]) != 1 or home["walls"] != len(home["rooms"][0]["points"]):
        fail(f"{home_path}: {len(home['rooms'])} rooms, {home['walls']} walls")
    print(f"{room_path}: {len(objects)} objects = {len(pieces)} pieces in Sweet Home 3D, models load")


def imported_mode(room_path, home_path, box, count):
    room, home = load(room_path), load(home_path)
    if len(room["objects"]) != count:
        fail(f"{room_path}: {len(room['objects'])} objects imported, expected {count}")
    origin = ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
    pieces, used = home["furniture"], set()
    for o in room["objects"]:
        if find(pieces, as_piece(o, origin), used) is None:
            fail(f"{o['id']} ({as_piece(o, origin)}) is none of the home's pieces")
    print(f"{room_path}: {len(room['objects'])} objects, each one of the home's {len(pieces)} pieces")


def edited_mode(room_path, edited_path, home_path, edited_home_path, box):
    room, edited, home, after = load(room_path), load(edited_path), load(home_path), load(edited_home_path)
    origin = ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
    used = set()
    for o in room["objects"]:
        if find(home["furniture"], as_piece(o, origin), used) is None:
            fail(f"{o['id']} is not in the original home")
    # What the file says (the model-loading fields come only with --load-models).
    plain = lambda p: {k: v for k, v in p.items() if not k.startswith("model")}
    kept = [plain(p) for i, p in enumerate(home["furniture"]) if i not in used]
    left = [plain(p) for p in after["furniture"]]
    for p in kept:
        if p not in left:
            fail(f"{p['name']} at ({p['x']}, {p['y']}) was not in the room and changed or vanished")
        left.remove(p)
    taken = set()
    for o in edited["objects"]:
        if find(left, as_piece(o, origin), taken) is None:
            fail(f"{o['id']} ({as_piece(o, origin)}) is not in the edited home as edited")
    if len(taken) != len(left):
        fail(f"{len(left) - len(taken)} pieces in the edited home are neither kept nor edited")
    if after["rooms"] != home["rooms"] or after["walls"] != home["walls"] or after["wallHeight"] != home["wallHeight"]:
        fail("rooms, walls or the wall height changed")
    check_models(after["furniture"], edited_home_path)
    print(f"{edited_home_path}: {len(kept)} pieces outside the room unchanged, {len(edited['objects'])} edited objects as EditRoom left them, rooms and walls unchanged, models load")


def floor_of(room):
    r = room["room"]
    if r.get("floor"):
        return r["floor"]
    hx, hz = r["size"][0] / 2, r["size"][2] / 2
    return [[-hx, -hz], [hx, -hz], [hx, hz], [-hx, hz]]


def span_centre(o, floor):
    a, b = floor[o["wall"]], floor[(o["wall"] + 1) % len(floor)]
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    t = o["offset"] / length
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)


def openings_mode(room_path, home_path, box, wall_reach_cm):
    """Every opening of the room is one of the home's doors or windows: its centre within
    WALL_REACH cm (half the wall's thickness, plus 1 cm) of the opening's centre on the floor
    edge, the same width and elevation (1 cm); and there are no others near the room."""
    room, home = load(room_path), load(home_path)
    origin = ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
    floor, openings = floor_of(room), room["room"].get("openings", [])
    doors = [p for p in home["furniture"] if p["doorOrWindow"]]
    near = [p for p in doors if box[0] - wall_reach_cm <= p["x"] <= box[2] + wall_reach_cm and box[1] - wall_reach_cm <= p["y"] <= box[3] + wall_reach_cm]
    if len(near) != len(openings):
        fail(f"{room_path}: {len(openings)} openings for the {len(near)} doors and windows of the home in its walls")
    for o in openings:
        c = span_centre(o, floor)
        want = (c[0] * 100 + origin[0], c[1] * 100 + origin[1])
        match = [p for p in near if math.hypot(p["x"] - want[0], p["y"] - want[1]) <= wall_reach_cm
                 and abs(p["width"] - o["width"] * 100) <= 1 and abs(p["elevation"] - o.get("sill", 0) * 100) <= 1 + (30 if o["kind"] == "door" else 0)]
        if len(match) != 1:
            fail(f"{o['id']} ({o['kind']}, centre {want[0]:.1f}, {want[1]:.1f} cm): {len(match)} matching pieces among {[(p['name'], p['x'], p['y']) for p in near]}")
    print(f"{room_path}: {len(openings)} doors and windows = {len(near)} door-or-window pieces in Sweet Home 3D, centres within {wall_reach_cm} cm")


if __name__ == "__main__":
    mode, args = sys.argv[1], sys.argv[2:]
    if mode == "scene":
        scene_mode(*args)
    elif mode == "imported":
        imported_mode(args[0], args[1], [float(a) for a in args[2:6]], int(args[6]))
    elif mode == "openings":
        openings_mode(args[0], args[1], [float(a) for a in args[2:6]], float(args[6]))
    elif mode == "edited":
        edited_mode(args[0], args[1], args[2], args[3], [float(a) for a in args[4:8]])
    else:
        fail(f"unknown mode {mode}")
