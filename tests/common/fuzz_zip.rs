//! The `sh3d` target: whole Sweet Home 3D homes (docs/FORMATS.md, "Sweet Home 3D homes"), a
//! zip of `Home.xml`, models and the serialized `Home`, mutated as archives (`Home.xml` under
//! another name that is the same entry to a reader — `./Home.xml`, `x/../Home.xml`,
//! `HOME.XML` —, two entries of one name, entries reordered, renamed in another case, removed,
//! directories, many entries) and through their `Home.xml` (`fuzz_xml.rs`). Every room an
//! input imports is read back: one object moved 10 cm, exported into the home
//! (`sh3d_export::export`), and the exported home imported again must show the move within
//! 1 mm, every other object where it was and as many objects.

use std::path::{Path, PathBuf};

use editroom::catalog::{Catalog, Limits};
use editroom::interchange::sh3d_export::RoomChoice;
use editroom::interchange::{sh3d, sh3d_export};
use editroom::scene::Scene;

use super::{Rng, Target, Verdict, failed, note, note_message, xml};

pub type Entries = Vec<(String, Vec<u8>)>;

pub fn crc32(b: &[u8]) -> u32 {
    let mut c = !0u32;
    for &x in b {
        c ^= u32::from(x);
        for _ in 0..8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0xEDB8_8320 } else { c >> 1 };
        }
    }
    !c
}

/// A zip of stored entries, written here so that it may hold what the `zip` crate's writer
/// refuses (two entries of one name).
pub fn stored_zip(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
    let (mut out, mut central) = (Vec::new(), Vec::new());
    let u16le = |v: &mut Vec<u8>, x: usize| v.extend_from_slice(&(x.min(0xffff) as u16).to_le_bytes());
    let u32le = |v: &mut Vec<u8>, x: usize| v.extend_from_slice(&(x.min(0xffff_ffff) as u32).to_le_bytes());
    for (name, data) in entries {
        let offset = out.len();
        let flags = if name.is_ascii() { 0 } else { 0x0800 };
        let crc = crc32(data) as usize;
        u32le(&mut out, 0x0403_4b50);
        for x in [20, flags, 0, 0, 0x21] {
            u16le(&mut out, x);
        }
        for x in [crc, data.len(), data.len()] {
            u32le(&mut out, x);
        }
        u16le(&mut out, name.len());
        u16le(&mut out, 0);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);
        u32le(&mut central, 0x0201_4b50);
        for x in [20, 20, flags, 0, 0, 0x21] {
            u16le(&mut central, x);
        }
        for x in [crc, data.len(), data.len()] {
            u32le(&mut central, x);
        }
        for x in [name.len(), 0, 0, 0, 0] {
            u16le(&mut central, x);
        }
        u32le(&mut central, 0);
        u32le(&mut central, offset);
        central.extend_from_slice(name.as_bytes());
    }
    let cd = out.len();
    out.extend_from_slice(&central);
    u32le(&mut out, 0x0605_4b50);
    for x in [0, 0, entries.len(), entries.len()] {
        u16le(&mut out, x);
    }
    u32le(&mut out, central.len());
    u32le(&mut out, cd);
    u16le(&mut out, 0);
    out
}

/// A zip as the `zip` crate writes it (deflated), or stored when it refuses the names.
pub fn deflated_zip(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
    use std::io::Write;
    let write = || -> zip::result::ZipResult<Vec<u8>> {
        let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (name, data) in entries {
            z.start_file(name.as_str(), opts)?;
            z.write_all(data)?;
        }
        Ok(z.finish()?.into_inner())
    };
    write().unwrap_or_else(|_| stored_zip(entries))
}

/// The entries of a zip, in archive order: read from the local headers of a stored zip (two
/// entries of one name stay two), else with the `zip` crate.
pub fn entries_of(b: &[u8]) -> Option<Entries> {
    let (mut out, mut i) = (Vec::new(), 0);
    let le16 = |b: &[u8], i: usize| b.get(i..i + 2).map(|s| u16::from_le_bytes([s[0], s[1]]) as usize);
    let le32 = |b: &[u8], i: usize| b.get(i..i + 4).map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]) as usize);
    while le32(b, i) == Some(0x0403_4b50) {
        let (method, size, name_len, extra) = (le16(b, i + 8)?, le32(b, i + 18)?, le16(b, i + 26)?, le16(b, i + 28)?);
        if method != 0 {
            out.clear();
            break;
        }
        let name = String::from_utf8(b.get(i + 30..i + 30 + name_len)?.to_vec()).ok()?;
        let start = i + 30 + name_len + extra;
        out.push((name, b.get(start..start + size)?.to_vec()));
        i = start + size;
    }
    if !out.is_empty() {
        return Some(out);
    }
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(b)).ok()?;
    (0..z.len())
        .map(|k| {
            let mut e = z.by_index(k).ok()?;
            let mut data = Vec::new();
            std::io::Read::read_to_end(&mut e, &mut data).ok()?;
            Some((e.name().ok()?.to_string(), data))
        })
        .collect()
}

fn join(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
    stored_zip(entries)
}

const OBJ: &[u8] = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const HOME_ALIASES: &[&str] = &["./Home.xml", "x/../Home.xml", "HOME.XML", "home.xml", "/Home.xml", "Home.xml/", "\\Home.xml", "Home.xml ", "Home.xml\0", "../Home.xml", "a/Home.xml", "Home.xml.", "Ｈome.xml", ".\\Home.xml", "Home.XML", "./././Home.xml", "x//../Home.xml"];

/// The seeds: `flat.Home.xml` with its models and the serialized `Home`, and the two-level home.
pub fn seed_homes(flat_xml: &[u8]) -> Vec<Entries> {
    let e = |n: &str, b: &[u8]| (n.to_string(), b.to_vec());
    vec![
        vec![e("Home", b"\xac\xed\x00\x05serialized java"), e("Home.xml", flat_xml), e("door.obj", OBJ), e("sofa.obj", OBJ), e("table.obj", OBJ), e("ContentDigests", b"ContentDigests-Version: 1.0\n\nName: sofa.obj\nSHA-1-Digest: AAAA\n\n")],
        vec![e("Home.xml", xml::LEVELS_HOME_XML.as_bytes()), e("bed.obj", OBJ), e("Home", b"\xac\xed\x00\x05")],
    ]
}

fn home_index(entries: &Entries) -> Option<usize> {
    entries.iter().position(|(n, _)| n == "Home.xml")
}

/// One home: its `Home.xml` mutated, the archive mutated, written deflated or stored, and now
/// and then its bytes mutated too.
pub fn mutate_sh3d(rng: &mut Rng, seeds: &[Entries]) -> Vec<u8> {
    let mut entries = rng.pick(seeds).clone();
    if !rng.one_in(4)
        && let Some(h) = home_index(&entries)
    {
        let mut t = String::from_utf8_lossy(&entries[h].1).into_owned();
        for _ in 0..1 + rng.below(3) {
            xml::mutate_once(rng, &mut t);
        }
        entries[h].1 = t.into_bytes();
    }
    let zip_mutations = if rng.one_in(3) { 0 } else { 1 + rng.below(2) };
    for _ in 0..zip_mutations {
        mutate_entries(rng, &mut entries);
    }
    let mut b = if rng.one_in(3) { deflated_zip(&entries) } else { stored_zip(&entries) };
    if rng.one_in(10) {
        b = super::mutate(rng, &[b], false);
    }
    b
}

fn mutate_entries(rng: &mut Rng, entries: &mut Entries) {
    let h = home_index(entries);
    let n = entries.len();
    match rng.below(11) {
        // Home.xml under an alias.
        0 => {
            if let Some(h) = h {
                entries[h].0 = rng.pick(HOME_ALIASES).to_string();
            }
        }
        // An alias beside Home.xml, holding another Home.xml, before or after it.
        1 | 2 => {
            let Some(h) = h else { return };
            let mut other = String::from_utf8_lossy(&entries[h].1).into_owned();
            xml::mutate_once(rng, &mut other);
            let name = if rng.below(2) == 1 { "Home.xml".to_string() } else { rng.pick(HOME_ALIASES).to_string() };
            let at = if rng.one_in(2) { h } else { h + 1 };
            entries.insert(at, (name, other.into_bytes()));
        }
        // Entries reordered.
        3 => {
            for i in (1..n).rev() {
                entries.swap(i, rng.below(i + 1));
            }
        }
        // A model entry renamed in another case, or to an alias of itself.
        4 | 5 => {
            let models: Vec<usize> = (0..n).filter(|&i| entries[i].0.ends_with(".obj")).collect();
            if models.is_empty() {
                return;
            }
            let i = *rng.pick(&models);
            let name = entries[i].0.clone();
            entries[i].0 = match rng.below(4) {
                0 => name.to_uppercase(),
                1 => format!("./{name}"),
                2 => format!("x/../{name}"),
                _ => format!("models/{name}"),
            };
            if rng.one_in(2) {
                entries.push((name, OBJ.to_vec()));
            }
        }
        // An entry removed (Home.xml: only the serialized Home is left).
        6 => {
            if n > 0 {
                let i = if rng.one_in(2) { h.unwrap_or(0) } else { rng.below(n) };
                entries.remove(i);
            }
        }
        // Directory entries.
        7 => entries.insert(rng.below(n + 1), (rng.pick(&["Home.xml/", "models/", "./", "x/"]).to_string(), Vec::new())),
        // What entries hold: an empty or binary Home.xml, a model that is not OBJ.
        8 => {
            let i = rng.below(n.max(1)).min(n.saturating_sub(1));
            if let Some(e) = entries.get_mut(i) {
                e.1 = match rng.below(4) {
                    0 => Vec::new(),
                    1 => vec![0xff, 0xfe, 0, b'<'],
                    2 => b"glTF\x02\x00\x00\x00".to_vec(),
                    _ => vec![b'v'; 1 + rng.below(100_000)],
                };
            }
        }
        // Many small entries.
        9 => {
            for k in 0..100 + rng.below(2000) {
                entries.push((format!("e{k}"), vec![b'x'; k % 7]));
            }
        }
        // Home.xml twice under one name, the same text.
        _ => {
            if let Some(h) = h {
                let copy = entries[h].clone();
                entries.push(copy);
            }
        }
    }
}

/// The directory for the target's files: memory when there is one (exports are fsynced).
pub fn scratch(name: &str) -> PathBuf {
    let shm = Path::new("/dev/shm");
    let base = if shm.is_dir() { shm.to_path_buf() } else { std::env::temp_dir() };
    let d = base.join(format!("editroom-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&d);
    d
}

pub fn target(catalog: std::rc::Rc<Catalog>, flat_xml: &[u8]) -> Target {
    let homes = seed_homes(flat_xml);
    let seeds = homes.iter().map(|h| deflated_zip(h)).collect();
    let dir = scratch("sh3d");
    let limits = Limits::default();
    let run_catalog = catalog.clone();
    let mut t = Target::new(
        "sh3d",
        seeds,
        false,
        Box::new(move |b| {
            let (base, out) = (dir.join("home.sh3d"), dir.join("out.sh3d"));
            std::fs::write(&base, b).map_err(|e| e.to_string())?;
            let file = sh3d::open(&base, &limits).map_err(|e| e.to_string())?;
            let mut refused = None;
            let mut rooms = Vec::new();
            for room in 0..file.home.rooms.len().clamp(1, 3) {
                match file.import(&sh3d::ImportOptions { room: Some(room.to_string()), room_type: None }, &run_catalog) {
                    Ok(i) => rooms.push((room, i)),
                    Err(e) => refused = Some(e.to_string()),
                }
                if let Some(e) = refused.as_ref().filter(|e| e.contains('\n')) {
                    return Err(Verdict::Refused(e.clone()));
                }
            }
            super::parsed();
            for (room, imported) in &rooms {
                let summary = imported.summary(&file.home);
                if summary.lines().count() > 3 {
                    return Err(failed(format!("room {room}: the import's summary spans {} lines: {summary:?}", summary.lines().count())));
                }
                let (library, _) = file.library(imported);
                for entry in library.entries.iter().take(2) {
                    let _ = library.load_model(entry, &limits);
                }
                read_back(&base, &out, imported, *room, &run_catalog, &limits, b.len())?;
            }
            if rooms.is_empty() { Err(Verdict::Refused(refused.unwrap_or_else(|| "no room".into()))) } else { Ok(()) }
        }),
    )
    .aware(move |rng| mutate_sh3d(rng, &homes));
    t.parts = Some((entries_of, join));
    t
}

fn close(a: f32, b: f32) -> bool {
    // 1 mm, and f32's own precision for homes far from the origin.
    (a - b).abs() <= 1e-3 + 1e-6 * a.abs().max(b.abs())
}

fn same_yaw(a: f32, b: f32) -> bool {
    let d = (a - b).rem_euclid(360.0);
    !(0.01..=359.99).contains(&d)
}

/// A 10 cm move of one object, where the object stays well inside the floor.
fn moved(scene: &Scene, pick: usize) -> Option<(Scene, String)> {
    if scene.objects.is_empty() {
        return None;
    }
    let k = pick % scene.objects.len();
    let floor = scene.room.floor_polygon();
    let inside = |p: [f32; 2]| [[0.0, 0.0], [0.02, 0.0], [-0.02, 0.0], [0.0, 0.02], [0.0, -0.02]].iter().all(|d| editroom::scene::collision::point_in_polygon([p[0] + d[0], p[1] + d[1]], &floor));
    let o = &scene.objects[k];
    for d in [[0.1, 0.0], [-0.1, 0.0], [0.0, 0.1], [0.0, -0.1]] {
        let p = [o.position[0] + d[0], o.position[2] + d[1]];
        if inside(p) {
            let mut s = scene.clone();
            s.objects[k].position[0] = p[0];
            s.objects[k].position[2] = p[1];
            return Some((s, o.id.clone()));
        }
    }
    None
}

/// The edit exported into the home and imported again: the same objects, where the scene
/// put them.
fn read_back(base: &Path, out: &Path, imported: &sh3d::Imported, room: usize, catalog: &Catalog, limits: &Limits, pick: usize) -> Result<(), Verdict> {
    let (scene, what) = match moved(&imported.scene, pick) {
        Some((s, id)) => (s, format!("{id} moved 10 cm")),
        None => (imported.scene.clone(), "nothing moved".to_string()),
    };
    let _ = std::fs::remove_file(out);
    // The three ways of finding the room again: by floor (the CLI without --room), by index
    // (--room), as the scene was imported (the app).
    let index = room.to_string();
    let choice = match (pick / 7) % 3 {
        0 => RoomChoice::ByFloor,
        1 => RoomChoice::Named(&index),
        _ => RoomChoice::ImportedAs(&imported.scene),
    };
    if let Err(e) = sh3d_export::export(base, &scene, choice, catalog, out, limits) {
        let e = e.to_string();
        if e.contains('\n') {
            return Err(Verdict::Refused(e));
        }
        note_message("sh3d: export refused", &e);
        return Ok(());
    }
    note("sh3d: exported and read back");
    let again = sh3d::open(out, limits).map_err(|e| failed(format!("room {room}, {what}: the exported home does not open: {e}")))?;
    let back = again
        .import(&sh3d::ImportOptions { room: Some(room.to_string()), room_type: Some(scene.room.room_type) }, catalog)
        .map_err(|e| failed(format!("room {room}, {what}: the exported home's room does not import: {e}")))?;
    same_objects(&scene, &back.scene).map_err(|e| failed(format!("room {room}, {what}: {e}")))
}

/// The objects of `got` are those of `scene`, each where the scene put it (1 mm), as big,
/// turned the same way and of the same category.
pub fn same_objects(scene: &Scene, got: &Scene) -> Result<(), String> {
    if got.objects.len() != scene.objects.len() {
        let ids = |s: &Scene| s.objects.iter().map(|o| o.id.as_str()).collect::<Vec<_>>().join(", ");
        return Err(format!("exported {} objects, read back {} ({} vs {})", scene.objects.len(), got.objects.len(), ids(scene), ids(got)));
    }
    for o in &scene.objects {
        let Some(g) = got.get(&o.id) else {
            return Err(format!("{} is not in the exported home", o.id));
        };
        let far = (0..3).any(|k| !close(g.position[k], o.position[k]) || !close(g.size[k], o.size[k]));
        if far || !same_yaw(g.yaw, o.yaw) || g.category != o.category {
            return Err(format!("{} exported at {:?} size {:?} yaw {} reads back at {:?} size {:?} yaw {} ({})", o.id, o.position, o.size, o.yaw, g.position, g.size, g.yaw, g.category.name()));
        }
    }
    Ok(())
}
