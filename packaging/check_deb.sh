#!/usr/bin/env bash
# Builds the Debian package with cargo-deb and checks it as a user would get it: the desktop
# entry and AppStream metadata validate, the package holds the binary, the assets, the models,
# the catalog with its credits, the licences and the desktop integration; then it is installed
# on this machine and `editroom --version`, `check`, `edit --command` and `render` run from the
# installed path, outside the checkout, on the installed assets; then it is removed again.
#
#   packaging/check_deb.sh          (root, or sudo without a password: it installs the package)
# Needs: cargo-deb (installed here when missing), desktop-file-utils, appstream, dpkg-dev, and
# for render the Vulkan packages (see .ci/run).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
SUDO=()
if [ "$(id -u)" -ne 0 ]; then SUDO=(sudo -n); fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
log() { echo "check_deb: $*" >&2; }
fail() { log "FAIL: $*"; exit 1; }

command -v cargo-deb >/dev/null || cargo install --locked cargo-deb --version 3.8.0

log "desktop-file-validate, appstreamcli validate"
desktop-file-validate "$ROOT/packaging/editroom.desktop"
appstreamcli validate --no-net "$ROOT/packaging/io.github.editroom.EditRoom.metainfo.xml"

log "cargo deb"
(cd "$ROOT" && cargo deb --locked --fast --output "$WORK/editroom.deb")
DEB="$WORK/editroom.deb"
dpkg-deb --info "$DEB" | sed -n '/Package:/,/Description:/p'
dpkg-deb --contents "$DEB" > "$WORK/contents.txt"
log "$(wc -l < "$WORK/contents.txt") entries, $(du -h "$DEB" | cut -f1)"
for path in ./usr/bin/editroom \
    ./usr/share/editroom/assets/catalog/catalog.json ./usr/share/editroom/assets/catalog/CREDITS.md \
    ./usr/share/editroom/assets/models/vqvae.safetensors ./usr/share/editroom/assets/models/bedroom/graph.safetensors \
    ./usr/share/editroom/assets/models/living_room/layout.safetensors ./usr/share/editroom/assets/models/dining_room/layout.json \
    ./usr/share/editroom/assets/scenes/bedroom.room.json ./usr/share/editroom/assets/data/furniture_descriptions.json \
    ./usr/share/applications/editroom.desktop ./usr/share/mime/packages/editroom.xml \
    ./usr/share/metainfo/io.github.editroom.EditRoom.metainfo.xml \
    ./usr/share/icons/hicolor/scalable/apps/editroom.svg ./usr/share/icons/hicolor/16x16/apps/editroom.png \
    ./usr/share/icons/hicolor/512x512/apps/editroom.png \
    ./usr/share/doc/editroom/copyright ./usr/share/doc/editroom/LICENSE ./usr/share/doc/editroom/CREDITS.catalog.md \
    ./usr/share/doc/editroom/NOTICE.tokenizer ./usr/share/doc/editroom/USER_GUIDE.md; do
  grep -q " $path\$" "$WORK/contents.txt" || fail "the package has no $path"
done

log "install"
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$DEB" >/dev/null
trap '"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get remove -y -q editroom >/dev/null || true; rm -rf "$WORK"' EXIT
OUT="$WORK/outside"
mkdir -p "$OUT"
cd "$OUT"
export EDITROOM_FURNITURE_DIR="$OUT/no-user-furniture" EDITROOM_CONFIG_DIR="$OUT/config" EDITROOM_DATA_DIR="$OUT/data"
unset EDITROOM_ASSETS
BIN=/usr/bin/editroom
"$BIN" --version | tee "$OUT/version.txt"
grep -q "^assets: /usr/bin/../share/editroom/assets$" "$OUT/version.txt" || fail "the installed binary does not use the installed assets"
grep -q "bedroom/graph (4.4 MB, sha1 " "$OUT/version.txt" || fail "--version does not name the shipped models"
SCENES=/usr/share/editroom/assets/scenes
"$BIN" check "$SCENES/bedroom.room.json" > "$OUT/check.txt"
head -3 "$OUT/check.txt"
"$BIN" edit --scene "$SCENES/bedroom.room.json" --command "move the desk 20 cm back" --out "$OUT/edited.room.json" 2> "$OUT/edit.log" >/dev/null
grep "^op " "$OUT/edit.log"
python3 - "$SCENES/bedroom.room.json" "$OUT/edited.room.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
desk = lambda s: next(o for o in s["objects"] if o["id"] == "desk-1")
dz = desk(b)["position"][2] - desk(a)["position"][2]
assert abs(dz + 0.20) < 0.005, f"the desk moved {dz:+.3f} m in z, not 0.20 m back"
others = [o for o in a["objects"] if o["id"] != "desk-1"]
assert all(o in b["objects"] for o in others), "an object the command did not name changed"
print(f"check_deb: desk-1 moved {dz:+.3f} m in z (back), the other {len(others)} objects unchanged")
PY
"$BIN" render "$OUT/edited.room.json" --out "$OUT/edited.png" --width 640 --height 400 --bundled-only
[ -s "$OUT/edited.png" ] || fail "render wrote no picture"
# The pictures themselves: the room from above in category colours before and after the edit.
# Only the desk moved, and it stands in the right half of the room (x 1.9 m of ±2.2 m), so
# the pixels that differ must be there, and there must be some (it moved 0.2 m).
for s in before:"$SCENES/bedroom.room.json" after:"$OUT/edited.room.json"; do
  "$BIN" render "${s#*:}" --out "$OUT/top-${s%%:*}.png" --width 640 --height 400 --view top --style flat --msaa 1 --bundled-only
done
python3 - "$OUT/top-before.png" "$OUT/top-after.png" <<'PY' || fail "the rendered pictures do not show the desk moved"
import struct, sys, zlib
def rows(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, w, h, bpp = 8, b"", 0, 0, 4
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            bpp = {6: 4, 2: 3}[colour]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, out, prev = zlib.decompress(idat), [], bytearray(w * bpp)
    stride = w * bpp
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            p = {0: 0, 1: a, 2: b, 3: (a + b) // 2}.get(f)
            if p is None:
                q = a + b - c
                pa, pb, pc = abs(q - a), abs(q - b), abs(q - c)
                p = a if pa <= pb and pa <= pc else b if pb <= pc else c
            line[i] = (line[i] + p) & 255
        out.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(w)])
        prev = line
    return w, h, out
w, h, a = rows(sys.argv[1])
_, _, b = rows(sys.argv[2])
diff = [(x, y) for y in range(h) for x in range(w) if a[y][x] != b[y][x]]
assert len(diff) > 200, f"only {len(diff)} pixels changed"
left = min(x for x, _ in diff)
assert left > w // 2, f"pixels changed at x = {left} of {w}, left of the desk's half"
print(f"check_deb: {len(diff)} pixels changed, all in x {left}..{max(x for x, _ in diff)} of {w} (the desk's side)")
PY
log "PASS"
