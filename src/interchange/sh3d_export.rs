//! Writing an edited room back into the Sweet Home 3D home it came from. `Home.xml` is patched
//! in place (only the numbers of moved pieces change, removed pieces are cut out, added ones
//! are appended), and every other entry of the archive is copied as it was, compressed bytes
//! and all. The serialized `Home` entry is dropped: it would still hold the old furniture and
//! Sweet Home 3D prefers it to `Home.xml`.

use std::collections::HashSet;
use std::io::{Cursor, Write};
use std::ops::Range;
use std::path::Path;

use super::home_xml::Piece;
use super::sh3d::{self, ImportOptions, Imported, Sh3dError, Sh3dFile, angle_of};
use crate::catalog::Catalog;
use crate::catalog::archive::FileSource;
use crate::catalog::limits::Limits;
use crate::scene::{Object, Scene};

/// What the export did to the home's furniture.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ExportReport {
    pub room: String,
    pub unchanged: usize,
    pub changed: usize,
    pub added: usize,
    pub removed: usize,
}

impl std::fmt::Display for ExportReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "room {}: pieces changed {}, added {}, removed {}, unchanged {}", self.room, self.changed, self.added, self.removed, self.unchanged)
    }
}

/// How the export finds, in the home, the room a scene was imported from.
#[derive(Debug, Clone, Copy, Default)]
pub enum RoomChoice<'a> {
    /// The one room with the scene's floor (refused when rooms on several levels share it).
    #[default]
    ByFloor,
    /// A room's name or index (`--room`), which must have the scene's floor.
    Named(&'a str),
    /// The room that imports as this scene (the app keeps the room as it was opened).
    ImportedAs(&'a Scene),
}

/// Writes `base` with `scene` in place of the room it was imported from, atomically to `out`.
/// The new home is read back before it replaces anything: it must hold the scene in that
/// room and every other piece as it was.
pub fn export(base: &Path, scene: &Scene, choice: RoomChoice, catalog: &Catalog, out: &Path, limits: &Limits) -> Result<ExportReport, Sh3dError> {
    let file = sh3d::open(base, limits)?;
    let room_index = matching_room(&file, scene, choice, catalog)?;
    let imported = file.import(&import_options(room_index, scene), catalog)?;
    same_room(&file, room_index, &imported, scene)?;
    let plan = plan_edits(&file, &imported, scene, catalog);
    let xml = apply(&file.home.text, plan.edits).map_err(|m| Sh3dError::Invalid(format!("{}: {m}", base.display())))?;
    let bytes = write_archive(Some(&file), &xml, &plan.models)?;
    super::sh3d_verify::exported_home(&bytes, Some((&file, &imported)), room_index, scene, catalog, limits)?;
    crate::atomic_file::write_atomic(out, &bytes).map_err(|e| Sh3dError::Invalid(format!("{}: {e}", out.display())))?;
    Ok(ExportReport { room: file.home.rooms[room_index].label(room_index), ..plan.report })
}

pub(super) fn import_options(room_index: usize, scene: &Scene) -> ImportOptions {
    ImportOptions { room: Some(room_index.to_string()), room_type: Some(scene.room.room_type) }
}

/// Wall thickness of a new home (cm), drawn outside the floor as EditRoom draws it.
const NEW_WALL_CM: f32 = 10.0;

/// Writes `scene` as a new home: one room with walls around its floor and every object as a
/// piece with its catalog mesh as model.
pub fn export_new(scene: &Scene, catalog: &Catalog, out: &Path) -> Result<ExportReport, Sh3dError> {
    let floor: Vec<[f32; 2]> = scene.room.floor_polygon().iter().map(|p| [p[0] * 100.0, p[1] * 100.0]).collect();
    let name = escape(&scene.room.room_type.to_string().replace('_', " "));
    let mut xml = format!("<?xml version='1.0'?>\n<home version='7000' wallHeight='{}'>\n", num(scene.room.height() * 100.0));
    let wall = outside_polygon(&floor, NEW_WALL_CM / 2.0);
    let n = wall.len();
    for i in 0..n {
        let (a, b) = (wall[i], wall[(i + 1) % n]);
        xml += &format!(
            "  <wall id='wall-editroom-{i}' wallAtStart='wall-editroom-{}' wallAtEnd='wall-editroom-{}' xStart='{}' yStart='{}' xEnd='{}' yEnd='{}' height='{}' thickness='{}'/>\n",
            (i + n - 1) % n,
            (i + 1) % n,
            num(a[0]),
            num(a[1]),
            num(b[0]),
            num(b[1]),
            num(scene.room.height() * 100.0),
            num(NEW_WALL_CM)
        );
    }
    xml += &format!("  <room id='room-editroom' name='{name}'>\n");
    for p in &floor {
        xml += &format!("    <point x='{}' y='{}'/>\n", num(p[0]), num(p[1]));
    }
    xml += "  </room>\n";
    let mut models = Models::new(HashSet::new());
    for o in &scene.objects {
        let (entry, color) = models.entry_for(o, catalog);
        xml += &new_piece(o, &entry, None, [0.0, 0.0], color, catalog);
    }
    let floor_m = scene.room.floor_polygon();
    for o in &scene.room.openings {
        let kind = o.kind;
        let entry = models.entry_for_mesh(&format!("opening-{}", kind.name()), || crate::catalog::standin::opening_mesh(kind));
        xml += &super::sh3d_openings::door_or_window(o, &floor_m, &entry, NEW_WALL_CM).unwrap_or_default();
    }
    xml += "</home>\n";
    let bytes = write_archive(None, &xml, &models.files)?;
    super::sh3d_verify::exported_home(&bytes, None, 0, scene, catalog, &Limits::default())?;
    crate::atomic_file::write_atomic(out, &bytes).map_err(|e| Sh3dError::Invalid(format!("{}: {e}", out.display())))?;
    Ok(ExportReport { room: format!("0 \"{name}\" (new home)"), added: scene.objects.len(), ..Default::default() })
}

/// The polygon pushed outward by `d` (mitred corners): the centre line of walls of
/// thickness 2·d whose inner faces lie on `poly`. Works for either orientation.
fn outside_polygon(poly: &[[f32; 2]], d: f32) -> Vec<[f32; 2]> {
    let n = poly.len();
    let sign = if crate::scene::collision::signed_area(poly) >= 0.0 { 1.0 } else { -1.0 };
    // Outward normal of edge i → i+1: to the right of the edge for a positive-area polygon.
    let normal = |i: usize| {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l = (dx * dx + dy * dy).sqrt().max(1e-6);
        [sign * dy / l, -sign * dx / l]
    };
    (0..n)
        .map(|i| {
            let (p, q) = (normal((i + n - 1) % n), normal(i));
            let k = d / (1.0 + p[0] * q[0] + p[1] * q[1]).max(0.1);
            [poly[i][0] + (p[0] + q[0]) * k, poly[i][1] + (p[1] + q[1]) * k]
        })
        .collect()
}

/// The room the scene came from: of the rooms whose floor, imported, is the scene's floor,
/// the one `choice` names. Rooms on several levels may share a floor: then the choice must
/// say which, or the export is refused (writing into the wrong level would delete its pieces).
pub fn matching_room(file: &Sh3dFile, scene: &Scene, choice: RoomChoice, catalog: &Catalog) -> Result<usize, Sh3dError> {
    let want = scene.room.floor_polygon();
    let same = |a: &[[f32; 2]], b: &[[f32; 2]]| a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p[0] - q[0]).abs() < 1e-3 && (p[1] - q[1]).abs() < 1e-3);
    let rooms = &file.home.rooms;
    let candidates: Vec<usize> = (0..rooms.len()).filter(|&i| rooms[i].points.len() >= 3 && same(&sh3d::scene_room(&rooms[i], scene.room.room_type, 250.0).0.floor_polygon(), &want)).collect();
    let invalid = |m: String| Sh3dError::Invalid(format!("{}: {m}", file.path.display()));
    let list = |c: &[usize]| sh3d::bounded_list(c.iter().map(|&i| rooms[i].label(i)), c.len());
    let picked: Vec<usize> = match choice {
        RoomChoice::ByFloor => candidates.clone(),
        RoomChoice::Named(name) => {
            let i = file.choose_room(Some(name))?;
            if !candidates.contains(&i) {
                return Err(invalid(format!("room {} does not have this scene's floor; export a scene that was imported from it", rooms[i].label(i))));
            }
            vec![i]
        }
        RoomChoice::ImportedAs(original) => candidates.iter().copied().filter(|&i| file.import(&import_options(i, scene), catalog).is_ok_and(|im| same_objects(&im.scene, original))).collect(),
    };
    match picked[..] {
        [i] => Ok(i),
        [] if candidates.is_empty() => Err(invalid("none of the home's rooms has this scene's floor; export a scene that was imported from this home".into())),
        [] => Err(invalid(format!("the room this scene was imported from is no longer in the home (rooms with its floor: {})", list(&candidates)))),
        _ => Err(invalid(format!("{} rooms have this scene's floor ({}); choose one with --room NAME|INDEX", picked.len(), list(&picked)))),
    }
}

/// A scene from this room shares objects with it (same id and class): exporting a scene of
/// another room, or of another level with the same floor, would remove every piece here.
fn same_room(file: &Sh3dFile, room_index: usize, imported: &Imported, scene: &Scene) -> Result<(), Sh3dError> {
    let shared = scene.objects.iter().any(|o| imported.scene.get(&o.id).is_some_and(|p| p.category == o.category));
    if shared || imported.scene.objects.is_empty() || scene.objects.is_empty() {
        return Ok(());
    }
    Err(Sh3dError::Invalid(format!(
        "{}: the scene shares no object with room {} ({} pieces), so it was not imported from it; nothing was written",
        file.path.display(),
        file.home.rooms[room_index].label(room_index),
        imported.scene.objects.len()
    )))
}

/// The same objects by id, class and box (assets and descriptions aside: the app points
/// imported objects at the home's own models).
fn same_objects(a: &Scene, b: &Scene) -> bool {
    a.objects.len() == b.objects.len() && a.objects.iter().all(|o| b.get(&o.id).is_some_and(|p| p.category == o.category && p.position == o.position && p.size == o.size && p.yaw == o.yaw))
}

/// The model entries written for new pieces: one per mesh, shared by every piece that draws
/// with it (a thousand chairs are one model, not a thousand).
struct Models<'n> {
    taken: HashSet<&'n str>,
    by_key: std::collections::HashMap<String, (String, [f32; 4])>,
    files: Vec<(String, Vec<u8>)>,
}

impl<'n> Models<'n> {
    fn new(taken: HashSet<&'n str>) -> Self {
        Models { taken, by_key: Default::default(), files: Vec::new() }
    }

    /// The entry for a mesh made by `mesh` (a door's, a window's), written once under `key`.
    fn entry_for_mesh(&mut self, key: &str, mesh: impl FnOnce() -> crate::catalog::Mesh) -> String {
        if let Some(e) = self.by_key.get(key) {
            return e.0.clone();
        }
        let mut entry = format!("editroom-{key}.obj");
        while self.taken.contains(entry.as_str()) || self.files.iter().any(|(n, _)| *n == entry) {
            entry.insert(0, '_');
        }
        let mesh = mesh();
        self.by_key.insert(key.to_string(), (entry.clone(), mesh.mean_color()));
        self.files.push((entry.clone(), obj_text(&mesh).into_bytes()));
        entry
    }

    /// The entry and colour for an object's mesh, written once.
    fn entry_for(&mut self, o: &Object, catalog: &Catalog) -> (String, [f32; 4]) {
        let resolved = catalog.resolve_object(o);
        if let Some(e) = self.by_key.get(&resolved.key) {
            return e.clone();
        }
        let mut entry = format!("editroom-{}.obj", xml_id(&resolved.key));
        while self.taken.contains(entry.as_str()) || self.files.iter().any(|(n, _)| *n == entry) {
            entry.insert(0, '_');
        }
        let found = (entry.clone(), resolved.mesh.mean_color());
        self.files.push((entry, obj_text(&resolved.mesh).into_bytes()));
        self.by_key.insert(resolved.key, found.clone());
        found
    }
}

struct Plan {
    /// (byte range in Home.xml, replacement), not overlapping.
    edits: Vec<(Range<usize>, String)>,
    /// New model entries: (name, bytes).
    models: Vec<(String, Vec<u8>)>,
    report: ExportReport,
}

fn plan_edits(file: &Sh3dFile, imported: &Imported, scene: &Scene, catalog: &Catalog) -> Plan {
    let home = &file.home;
    let room = &home.rooms[imported.room_index];
    let (mut edits, mut report) = (Vec::new(), ExportReport::default());
    let mut models = Models::new(file.zip.names().collect());
    let mut kept = HashSet::new();
    let mut appended = String::new();
    for o in &scene.objects {
        let before = imported.scene.get(&o.id);
        match (imported.pieces.get(&o.id), before) {
            (Some(&i), Some(b)) if b.category == o.category => {
                kept.insert(i);
                let e = piece_edits(&home.pieces[i], b, o, imported.origin_cm);
                if e.is_empty() { report.unchanged += 1 } else { report.changed += 1 }
                edits.extend(e);
            }
            _ => {
                let (entry, color) = models.entry_for(o, catalog);
                appended += &new_piece(o, &entry, room.level.as_deref(), imported.origin_cm, color, catalog);
                report.added += 1;
            }
        }
    }
    for (_, &i) in imported.pieces.iter().filter(|(_, i)| !kept.contains(*i)) {
        edits.push((with_indent(&home.text, home.pieces[i].element.clone()), String::new()));
        report.removed += 1;
    }
    if !appended.is_empty() {
        edits.push((home.home_end..home.home_end, appended));
    }
    Plan { edits, models: models.files, report }
}

/// The attribute edits that make `piece` (imported as `before`) show `after`: only values
/// that changed are rewritten, missing ones are inserted.
fn piece_edits(piece: &Piece, before: &Object, after: &Object, origin: [f32; 2]) -> Vec<(Range<usize>, String)> {
    let cm = |m: f32| m * 100.0;
    let bottom = |o: &Object| o.position[1] - o.size[1] / 2.0;
    let changed = |a: f32, b: f32| (a - b).abs() > 1e-6;
    let mut set: Vec<(&str, String)> = Vec::new();
    if changed(after.position[0], before.position[0]) {
        set.push(("x", num(cm(after.position[0]) + origin[0])));
    }
    if changed(after.position[2], before.position[2]) {
        set.push(("y", num(cm(after.position[2]) + origin[1])));
    }
    if changed(bottom(after), bottom(before)) {
        set.push(("elevation", num(cm(bottom(after)))));
    }
    for (k, name) in ["width", "height", "depth"].into_iter().enumerate() {
        if changed(after.size[k], before.size[k]) {
            set.push((name, num(cm(after.size[k]))));
        }
    }
    if changed(after.yaw, before.yaw) {
        set.push(("angle", num(angle_of(after.yaw))));
    }
    if after.description != before.description {
        set.push(("description", escape(&after.description)));
    }
    let mut inserted = String::new();
    let mut edits = Vec::new();
    for (name, value) in set {
        match piece.values.get(name) {
            Some(r) => edits.push((r.clone(), value)),
            None => inserted += &format!(" {name}='{value}'"),
        }
    }
    if !inserted.is_empty() {
        edits.push((piece.insert_at..piece.insert_at, inserted));
    }
    edits
}

/// Extends an element's range over the indentation before it and the line break after it, so
/// that removing it leaves no blank line.
fn with_indent(text: &str, r: Range<usize>) -> Range<usize> {
    let line_start = text[..r.start].rfind('\n').map_or(0, |i| i + 1);
    let start = if text[line_start..r.start].trim().is_empty() { line_start } else { r.start };
    let end = if start == line_start && text[r.end..].starts_with('\n') { r.end + 1 } else { r.end };
    start..end
}

fn new_piece(o: &Object, model: &str, level: Option<&str>, origin: [f32; 2], color: [f32; 4], catalog: &Catalog) -> String {
    let level = level.map(|l| format!(" level='{}'", escape(l))).unwrap_or_default();
    // The Sweet Home 3D catalog id the bundled mesh was converted from, when there is one.
    let catalog_id = o.asset.as_deref().and_then(|a| catalog.get(a)).and_then(|it| it.origin.as_deref()).map(|c| format!(" catalogId='{}'", escape(c))).unwrap_or_default();
    let label = o.category.label();
    let name = label[..1].to_uppercase() + &label[1..];
    let rgb = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!(
        "  <pieceOfFurniture id='pieceOfFurniture-editroom-{}'{level}{catalog_id} name='{}' description='{}' creator='EditRoom' model='{}' x='{}' y='{}' elevation='{}' angle='{}' width='{}' depth='{}' height='{}' color='FF{:02X}{:02X}{:02X}'/>\n",
        xml_id(&o.id),
        escape(&name),
        escape(&o.description),
        escape(model),
        num(o.position[0] * 100.0 + origin[0]),
        num(o.position[2] * 100.0 + origin[1]),
        num((o.position[1] - o.size[1] / 2.0) * 100.0),
        num(angle_of(o.yaw)),
        num(o.size[0] * 100.0),
        num(o.size[2] * 100.0),
        num(o.size[1] * 100.0),
        rgb(color[0]),
        rgb(color[1]),
        rgb(color[2]),
    )
}

/// A mesh (the unit box, front +z, y up: Sweet Home 3D's model convention too) as OBJ text.
fn obj_text(mesh: &crate::catalog::Mesh) -> String {
    let mut s = String::from("# written by EditRoom\n");
    for v in &mesh.vertices {
        let p = v.position.map(|x| (x * 1e4).round() / 1e4);
        let n = v.normal.map(|x| (x * 1e3).round() / 1e3);
        s += &format!("v {} {} {}\nvn {} {} {}\n", p[0], p[1], p[2], n[0], n[1], n[2]);
    }
    for t in mesh.indices.chunks_exact(3) {
        s += &format!("f {0}//{0} {1}//{1} {2}//{2}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

/// A number as Sweet Home 3D writes them: the shortest text that reads back to the same f32.
pub(super) fn num(x: f32) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

/// Characters XML attributes may not hold as they are; tabs and line breaks as character
/// references, which attribute-value normalisation would otherwise turn into spaces.
pub(super) fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('\'', "&apos;").replace('"', "&quot;").replace('\t', "&#9;").replace('\n', "&#10;").replace('\r', "&#13;")
}

/// An XML ID from an object id.
pub(super) fn xml_id(id: &str) -> String {
    id.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' { c } else { '_' }).collect()
}

/// The text with its byte ranges replaced, built front to back in one pass; overlapping
/// ranges (which would cut one edit with another) are refused.
fn apply(text: &str, mut edits: Vec<(Range<usize>, String)>) -> Result<String, String> {
    edits.sort_by_key(|(r, _)| (r.start, r.end));
    let mut out = String::with_capacity(text.len() + edits.iter().map(|(_, s)| s.len()).sum::<usize>());
    let mut at = 0;
    for (r, s) in &edits {
        if r.start < at {
            return Err(format!("two edits of Home.xml overlap (at byte {}); nothing was written", r.start));
        }
        let (Some(kept), true) = (text.get(at..r.start), text.is_char_boundary(r.end)) else {
            return Err(format!("an edit of Home.xml falls inside a character (bytes {r:?}); nothing was written"));
        };
        out.push_str(kept);
        out.push_str(s);
        at = r.end;
    }
    out.push_str(&text[at..]);
    Ok(out)
}

/// The new archive: every entry of the base in its order, copied raw, except `Home` (dropped)
/// and `Home.xml` (replaced); new models and their digests appended.
fn write_archive(file: Option<&Sh3dFile>, xml: &str, models: &[(String, Vec<u8>)]) -> Result<Vec<u8>, Sh3dError> {
    let mut out = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let deflate = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let fail = |e: &dyn std::fmt::Display| Sh3dError::Invalid(format!("{}: {e}", file.map_or("the new home".into(), |f| f.path.display().to_string())));
    let Some(file) = file else {
        out.start_file("Home.xml", deflate).map_err(|e| fail(&e))?;
        out.write_all(xml.as_bytes()).map_err(|e| fail(&e))?;
        out.start_file("ContentDigests", deflate).map_err(|e| fail(&e))?;
        out.write_all(digests("ContentDigests-Version: 1.0\n\n".into(), models).as_bytes()).map_err(|e| fail(&e))?;
        for (name, bytes) in models {
            out.start_file(name.as_str(), deflate).map_err(|e| fail(&e))?;
            out.write_all(bytes).map_err(|e| fail(&e))?;
        }
        return Ok(out.finish().map_err(|e| fail(&e))?.into_inner());
    };
    let reader = std::fs::File::open(&file.path).map_err(|e| fail(&e))?;
    let mut base = zip::ZipArchive::new(std::io::BufReader::new(reader)).map_err(|e| fail(&e))?;
    for i in 0..base.len() {
        let entry = base.by_index_raw(i).map_err(|e| fail(&e))?;
        let name = entry.name().map_err(|e| fail(&e))?.to_string();
        match name.as_str() {
            "Home" => {}
            "Home.xml" => {
                drop(entry);
                out.start_file("Home.xml", deflate).map_err(|e| fail(&e))?;
                out.write_all(xml.as_bytes()).map_err(|e| fail(&e))?;
            }
            "ContentDigests" if !models.is_empty() => {
                drop(entry);
                let old = String::from_utf8(file.zip.read("ContentDigests")?).map_err(|e| fail(&e))?;
                out.start_file("ContentDigests", deflate).map_err(|e| fail(&e))?;
                out.write_all(digests(old, models).as_bytes()).map_err(|e| fail(&e))?;
            }
            _ => out.raw_copy_file(entry).map_err(|e| fail(&e))?,
        }
    }
    for (name, bytes) in models {
        out.start_file(name.as_str(), deflate).map_err(|e| fail(&e))?;
        out.write_all(bytes).map_err(|e| fail(&e))?;
    }
    Ok(out.finish().map_err(|e| fail(&e))?.into_inner())
}

/// `ContentDigests` (a manifest of SHA-1 digests Sweet Home 3D checks content against) with
/// the new models' digests appended.
fn digests(mut text: String, models: &[(String, Vec<u8>)]) -> String {
    use base64::Engine;
    for (model, bytes) in models {
        let sha = base64::engine::general_purpose::STANDARD.encode(sha1_smol::Sha1::from(bytes).digest().bytes());
        text += &format!("Name: {model}\nSHA-1-Digest: {sha}\n\n");
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_apply_in_one_pass_and_never_overlap() {
        let text = "<a x='1'/><b/>€";
        assert_eq!(apply(text, vec![(10..14, String::new()), (6..7, "2".into()), (8..8, " y='3'".into())]).unwrap(), "<a x='2' y='3'/>€");
        assert!(apply(text, vec![(0..10, String::new()), (6..7, "2".into())]).unwrap_err().contains("overlap"));
        assert!(apply(text, vec![(15..16, String::new())]).unwrap_err().contains("inside a character"));
    }

    #[test]
    fn escaped_text_keeps_tabs_and_line_breaks() {
        assert_eq!(escape("a\tb\n<'&'>"), "a&#9;b&#10;&lt;&apos;&amp;&apos;&gt;");
    }
}
