//! Homes built with knowledge of the format to break the import or the export (issue "a home
//! is never damaged"): each gives a correct result that reads back, or a one-line error naming
//! the problem, quickly; no panic, and nothing written on a refusal. The inputs are small files
//! in `tests/data/homes/hostile` (the attribute flood is generated). The two-level home is
//! also written by Sweet Home 3D's own classes in tests/sh3d_roundtrip.sh.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use editroom::catalog::{Catalog, Limits};
use editroom::interchange::sh3d_export::{self, RoomChoice};
use editroom::interchange::{glb, home_xml, sh3d};
use editroom::scene::{Category, Object, Room, RoomType, Scene};

const BIN: &str = env!("CARGO_BIN_EXE_editroom");

fn hostile(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/homes/hostile").join(name)).unwrap()
}

/// A `.sh3d` holding `entries` in this order, as given (names are not normalised).
fn sh3d_of(dir: &Path, name: &str, entries: &[(&str, &[u8])]) -> PathBuf {
    let path = dir.join(name);
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    for (entry, bytes) in entries {
        z.start_file(*entry, zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated)).unwrap();
        z.write_all(bytes).unwrap();
    }
    z.finish().unwrap();
    path
}

fn home_with(dir: &Path, xml: &str) -> PathBuf {
    sh3d_of(dir, "home.sh3d", &[("Home.xml", xml.as_bytes())])
}

fn catalog() -> Catalog {
    Catalog::bundled()
}

fn one_line(e: &str) {
    assert!(!e.contains('\n') && e.len() < 600, "one short line: {e:?}");
}

fn open_err(path: &Path) -> String {
    let start = Instant::now();
    let e = match sh3d::open(path, &Limits::default()) {
        Ok(_) => panic!("{} opened", path.display()),
        Err(e) => e.to_string(),
    };
    assert!(start.elapsed() < Duration::from_secs(2), "refused in {:?}", start.elapsed());
    one_line(&e);
    e
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(BIN).args(args).env("EDITROOM_FURNITURE_DIR", "/nonexistent").output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn a_multibyte_home_name_is_no_panic_in_import_or_export() {
    let dir = tempfile::tempdir().unwrap();
    let home = home_with(dir.path(), &hostile("multibyte-name.Home.xml"));
    let h = home.to_str().unwrap();
    let (code, _, err) = run(&["import", h, "--out", dir.path().join("r.room.json").to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("the home has no rooms") && !err.contains("panicked") && err.lines().count() == 1, "{err}");
    let scene = dir.path().join("bedroom.room.json");
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json"), &scene).unwrap();
    let (code, _, err) = run(&["export", scene.to_str().unwrap(), "--format", "sh3d", "--base", h, "--out", dir.path().join("o.sh3d").to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("none of the home's rooms has this scene's floor") && err.lines().count() == 1, "{err}");
    assert!(!dir.path().join("o.sh3d").exists());
}

/// The same outline on two levels: the ground floor has a bed and a wardrobe, upstairs a desk.
#[test]
fn a_room_upstairs_is_imported_and_exported_on_its_own_level() {
    let dir = tempfile::tempdir().unwrap();
    let base = home_with(dir.path(), &hostile("two-levels.Home.xml"));
    let file = sh3d::open(&base, &Limits::default()).unwrap();
    let e = file.import(&Default::default(), &catalog()).unwrap_err().to_string();
    assert!(e.contains("0 \"Bedroom\" on level \"Ground floor\"") && e.contains("1 \"Study\" on level \"Upstairs\""), "rooms are listed with their levels: {e}");
    let study = file.import(&sh3d::ImportOptions { room: Some("1".into()), room_type: Some(RoomType::Bedroom) }, &catalog()).unwrap();
    let ids: Vec<&str> = study.scene.objects.iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["desk-1"], "only the upstairs pieces");
    assert!(study.summary(&file.home).starts_with("room 1 \"Study\" on level \"Upstairs\""), "{}", study.summary(&file.home));

    let mut moved = study.scene.clone();
    moved.objects[0].position[0] += 0.5;
    let out = dir.path().join("out.sh3d");
    let e = sh3d_export::export(&base, &moved, RoomChoice::ByFloor, &catalog(), &out, &Limits::default()).unwrap_err().to_string();
    assert!(e.contains("2 rooms have this scene's floor") && e.contains("--room"), "{e}");
    assert!(!out.exists(), "nothing written on a refusal");
    let e = sh3d_export::export(&base, &moved, RoomChoice::Named("0"), &catalog(), &out, &Limits::default()).unwrap_err().to_string();
    assert!(e.contains("the scene shares no object with room 0 \"Bedroom\" on level \"Ground floor\" (2 pieces)"), "the ground floor is not the study: {e}");
    assert!(!out.exists());

    for choice in [RoomChoice::Named("1"), RoomChoice::Named("study"), RoomChoice::ImportedAs(&study.scene)] {
        let r = sh3d_export::export(&base, &moved, choice, &catalog(), &out, &Limits::default()).unwrap();
        assert_eq!((r.changed, r.added, r.removed, r.unchanged), (1, 0, 0, 0), "{choice:?}: {r}");
        let again = sh3d::open(&out, &Limits::default()).unwrap();
        let by_name = |n: &str| again.home.pieces.iter().find(|p| p.name == n).cloned().unwrap();
        assert_eq!((by_name("Desk").x, by_name("Desk").level.as_deref()), (150.0, Some("level1")), "the desk moved 50 cm upstairs");
        assert_eq!((by_name("Double bed").x, by_name("Wardrobe").x, again.home.pieces.len()), (200.0, 330.0, 3), "the ground floor is as it was");
        std::fs::remove_file(&out).unwrap();
    }
}

#[test]
fn overlapping_elements_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let e = open_err(&home_with(dir.path(), &hostile("nested-piece.Home.xml")));
    assert!(e.contains("line 3: a piece inside another piece"), "{e}");
    let e = open_err(&home_with(dir.path(), &hostile("entity-twice.Home.xml")));
    assert!(e.contains("line 2: declares an XML entity"), "{e}");
}

#[test]
fn entry_names_are_read_as_sweet_home_3d_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let xml = hostile("namespaced-x.Home.xml");
    for alias in ["./Home.xml", "x/../Home.xml", "HOME.XML"] {
        let e = open_err(&sh3d_of(dir.path(), "alias.sh3d", &[(alias, xml.as_bytes())]));
        assert!(e.contains(&format!("no entry named exactly Home.xml, only \"{alias}\"")), "{alias}: {e}");
    }
    let e = open_err(&sh3d_of(dir.path(), "twice.sh3d", &[("Home.xml", xml.as_bytes()), ("./Home.xml", xml.as_bytes())]));
    assert!(e.contains("the entries \"Home.xml\" and \"./Home.xml\" name one file"), "{e}");
    let e = open_err(&sh3d_of(dir.path(), "case.sh3d", &[("Home.xml", xml.as_bytes()), ("model.obj", b"v 0 0 0"), ("MODEL.OBJ", b"v 1 1 1")]));
    assert!(e.contains("\"model.obj\" and \"MODEL.OBJ\""), "{e}");
}

/// `x='200' n:x='999'`: Sweet Home 3D's x is the one without a namespace, and the export moves it.
#[test]
fn a_namespaced_attribute_is_neither_read_nor_patched() {
    let dir = tempfile::tempdir().unwrap();
    let base = home_with(dir.path(), &hostile("namespaced-x.Home.xml"));
    let file = sh3d::open(&base, &Limits::default()).unwrap();
    let imported = file.import(&sh3d::ImportOptions { room_type: Some(RoomType::Bedroom), ..Default::default() }, &catalog()).unwrap();
    assert_eq!(file.home.pieces[0].x, 200.0);
    let mut moved = imported.scene.clone();
    moved.objects[0].position[0] += 0.25;
    let out = dir.path().join("out.sh3d");
    let r = sh3d_export::export(&base, &moved, RoomChoice::ByFloor, &catalog(), &out, &Limits::default()).unwrap();
    assert_eq!(r.changed, 1);
    let again = sh3d::open(&out, &Limits::default()).unwrap();
    assert_eq!(again.home.pieces[0].x, 225.0);
    assert!(again.home.text.contains("x='225.0' n:x='999'"), "{}", again.home.text);
}

#[test]
fn a_description_xml_cannot_hold_is_refused_by_the_validator() {
    let mut s = editroom::scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    s.objects[0].description = "a bed\u{1}".into();
    let e = editroom::scene::io::validate(&s).unwrap_err().to_string();
    assert!(e.contains("$.objects[0].description") && e.contains("U+0001") && e.contains("no control characters"), "{e}");
    // On the command line: `check` refuses it, the exports write nothing.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ctl.room.json");
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    let first = text.find("\"description\": \"").unwrap() + "\"description\": \"".len();
    std::fs::write(&path, format!("{}\\u0001{}", &text[..first], &text[first..])).unwrap();
    let (code, _, err) = run(&["check", path.to_str().unwrap()]);
    assert!(code != 0 && err.contains("U+0001"), "{code} {err}");
    let out = dir.path().join("o.sh3d");
    let (code, _, err) = run(&["export", path.to_str().unwrap(), "--format", "sh3d", "--out", out.to_str().unwrap()]);
    assert!(code != 0 && err.contains("U+0001") && !out.exists(), "{code} {err}");
}

#[test]
fn an_entity_bomb_is_refused_at_once_with_a_short_message() {
    let dir = tempfile::tempdir().unwrap();
    let xml = hostile("entity-bomb.Home.xml");
    assert!(xml.len() < 16 * 1024, "a small file that would expand to 300 MB");
    let e = open_err(&home_with(dir.path(), &xml));
    assert!(e.contains("declares an XML entity"), "{e}");
}

#[test]
fn an_attribute_flood_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let attrs: String = (0..4000).map(|i| format!(" a{i}='0'")).collect();
    let mut xml = String::from("<?xml version='1.0'?>\n<home>\n");
    for _ in 0..300 {
        xml += &format!("  <pieceOfFurniture name='Chair' width='40' depth='40' height='90'{attrs}/>\n");
    }
    xml += "</home>\n";
    let e = open_err(&home_with(dir.path(), &xml));
    assert!(e.contains("line 3: an element with 4004 attributes, more than the limit of 128"), "{e}");
    // The parser alone, without the archive.
    assert!(home_xml::parse(xml).unwrap_err().contains("more than the limit of 128"));
    // A long field in an error is cut short.
    let long = format!("<home><room name='{}'><point x='0' y='0'/></room><pieceOfFurniture width='a{}'/></home>", "n".repeat(100_000), "9".repeat(100_000));
    let e = home_xml::parse(long).unwrap_err();
    assert!(e.len() < 300 && e.contains("is not a number"), "{e}");
}

fn chairs(n: usize, id_len: usize) -> Scene {
    let room = Room::rectangle(RoomType::DiningRoom, 40.0, 3.0, 40.0);
    let mut s = Scene::new(room);
    for i in 0..n {
        let (x, z) = ((i % 32) as f32 * 1.2 - 18.6, (i / 32) as f32 * 1.2 - 18.6);
        let id = format!("{i:0>width$}", width = id_len);
        s.objects.push(Object { id, category: Category::DiningChair, description: "a wooden dining chair".into(), asset: None, position: [x, 0.45, z], size: [0.45, 0.9, 0.5], yaw: 0.0 });
    }
    s
}

/// A thousand chairs: one model shared by all, files of a few MB that read back.
#[test]
fn a_thousand_objects_export_small_files_that_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let scene = chairs(1000, 200);
    editroom::scene::io::validate(&scene).unwrap();
    let out = dir.path().join("chairs.glb");
    let r = glb::export(&scene, &catalog(), &out).unwrap();
    let size = std::fs::metadata(&out).unwrap().len();
    assert!(r.meshes <= 3 && size < 8 * 1024 * 1024, "{r}: {size} bytes");
    let home = dir.path().join("chairs.sh3d");
    let r = sh3d_export::export_new(&scene, &catalog(), &home).unwrap();
    assert_eq!(r.added, 1000);
    let size = std::fs::metadata(&home).unwrap().len();
    let file = sh3d::open(&home, &Limits::default()).unwrap();
    let models: std::collections::HashSet<&str> = file.home.pieces.iter().filter_map(|p| p.model.as_deref()).collect();
    assert!(models.len() == 1 && size < 4 * 1024 * 1024, "{} models, {size} bytes", models.len());
    assert_eq!(file.import(&Default::default(), &catalog()).unwrap().scene.objects.len(), 1000);
}

#[test]
fn a_self_crossing_or_tiny_room_is_named_as_such() {
    let bow_tie = r#"{"format":"editroom-scene","version":1,"room":{"type":"bedroom","size":[4,2.6,4],"floor":[[-2,-2],[2,2],[2,-2],[-2,2]]},"objects":[]}"#;
    let e = editroom::scene::io::from_json_str(bow_tie).unwrap_err().to_string();
    assert!(e.contains("crosses itself: edge 0 crosses edge 2"), "{e}");
    let tiny = r#"{"format":"editroom-scene","version":1,"room":{"type":"bedroom","size":[0.00001,2.6,4]},"objects":[]}"#;
    let e = editroom::scene::io::from_json_str(tiny).unwrap_err().to_string();
    assert!(e.contains("$.room.size[0]") && e.contains("too small for a room"), "{e}");
}

#[test]
fn an_archive_error_is_printed_once() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("not-a-zip.sh3d");
    std::fs::write(&path, b"this is not a zip").unwrap();
    let (code, _, err) = run(&["import", path.to_str().unwrap(), "--out", dir.path().join("r.room.json").to_str().unwrap()]);
    assert_eq!(code, 1);
    let message = err.trim().trim_start_matches("error: ");
    let half = message.len() / 2;
    assert!(!message[half..].contains(&message[..message.len().min(30)]), "printed twice: {err}");
}

/// Found by the XML-aware fuzzer: `xmlns:n=''` binds `n` to no namespace, so `n:x` and `x`
/// both had no namespace and the reader took `n:x` (−1) while the export patched `x`.
#[test]
fn a_prefix_bound_to_no_namespace_is_still_not_the_attribute() {
    let xml = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz/home_xml-empty-namespace-prefix-duplicates-x.xml")).unwrap();
    let home = home_xml::parse(xml.clone()).unwrap();
    let p = &home.pieces[0];
    assert_eq!(p.x, 1.0, "Sweet Home 3D's x is the unprefixed one");
    assert_eq!(&xml[p.values["x"].clone()], "1");
}

#[test]
fn a_home_xml_over_64_mb_is_refused_by_its_own_limit() {
    // 65 MiB of Home.xml, stored (no compression, so no zip-bomb ratio) and under the 128 MiB
    // entry cap: only the 64 MiB Home.xml limit can refuse it, before a byte is parsed.
    let dir = tempfile::tempdir().unwrap();
    let head = b"<?xml version='1.0'?><home><!-- ";
    let mut xml = Vec::with_capacity(65 << 20);
    xml.extend_from_slice(head);
    xml.resize((65 << 20) - 10, b'x');
    xml.extend_from_slice(b" --></home>");
    let path = dir.path().join("big.sh3d");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    z.start_file("Home.xml", zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored).large_file(false)).unwrap();
    z.write_all(&xml).unwrap();
    z.finish().unwrap();
    let e = open_err(&path);
    assert!(e.contains("big.sh3d!Home.xml is 68157441 bytes, over the 67108864-byte limit"), "{e}");
}
