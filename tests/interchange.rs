//! Sweet Home 3D homes in and out, and glTF scenes out, on homes made here piece by piece
//! (Sweet Home 3D's own reader and writer are checked in tests/sh3d_roundtrip.sh): exact unit
//! and angle conversion, room choice, what is not imported and why, byte-for-byte keeping of
//! everything an edit did not touch, hostile archives refused, and glTF boxes read back.

use std::io::Write;
use std::path::{Path, PathBuf};

use editroom::catalog::{Catalog, Limits};
use editroom::interchange::{glb, sh3d, sh3d_export};
use editroom::scene::RoomType;

/// A two-room home (`tests/data/homes/flat.Home.xml`): an L-shaped living room (cm) with a
/// sofa turned a quarter clockwise, a coffee table, a door and a plant; a bedroom with a bed
/// and a nightstand.
const HOME_XML: &str = include_str!("data/homes/flat.Home.xml");

fn zip_of(path: &Path, entries: &[(&str, &[u8])]) {
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in entries {
        z.start_file(*name, zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated)).unwrap();
        z.write_all(bytes).unwrap();
    }
    z.finish().unwrap();
}

fn home(dir: &Path) -> PathBuf {
    let path = dir.join("flat.sh3d");
    let obj: &[u8] = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    zip_of(&path, &[("Home", b"serialized java"), ("Home.xml", HOME_XML.as_bytes()), ("door.obj", obj), ("sofa.obj", obj), ("table.obj", obj)]);
    path
}

fn catalog() -> Catalog {
    Catalog::bundled()
}

fn entries(path: &Path) -> Vec<(String, Vec<u8>)> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut e = z.by_index(i).unwrap();
            let mut bytes = Vec::new();
            std::io::Read::read_to_end(&mut e, &mut bytes).unwrap();
            (e.name().unwrap().to_string(), bytes)
        })
        .collect()
}

#[test]
fn a_room_imports_with_exact_units_angles_and_reasons() {
    let dir = tempfile::tempdir().unwrap();
    let file = sh3d::open(&home(dir.path()), &Limits::default()).unwrap();
    let e = file.import(&sh3d::ImportOptions::default(), &catalog()).unwrap_err().to_string();
    assert!(e.contains("the home has 2 rooms; choose one with --room NAME|INDEX: 0 \"Living room\" (28.6 m²), 1 \"Bedroom\" (13.3 m²)"), "{e}");
    assert!(file.import(&sh3d::ImportOptions { room: Some("Kitchen".into()), ..Default::default() }, &catalog()).unwrap_err().to_string().contains("no room named \"Kitchen\""));
    assert!(file.import(&sh3d::ImportOptions { room: Some("7".into()), ..Default::default() }, &catalog()).unwrap_err().to_string().contains("no room 7"));

    let living = file.import(&sh3d::ImportOptions { room: Some("living ROOM".into()), ..Default::default() }, &catalog()).unwrap();
    let s = &living.scene;
    assert_eq!(s.room.room_type, RoomType::LivingRoom, "from the room's name");
    // The L, centred on its bounding box (300, 300) cm, counter-clockwise on (x, z), metres.
    assert_eq!(living.origin_cm, [300.0, 300.0]);
    assert_eq!(s.room.size, [5.9, 2.6, 5.9]);
    let floor = s.room.floor.as_ref().unwrap();
    assert_eq!(floor.len(), 6);
    assert!(floor.contains(&[0.45, 0.45]) && floor.contains(&[-2.95, -2.95]), "{floor:?}");
    assert!(editroom::scene::collision::point_in_polygon([-1.0, 1.0], floor) && !editroom::scene::collision::point_in_polygon([1.0, 1.0], floor));
    // The sofa: against the left wall, turned 270° clockwise in the plan = facing +x (yaw 90).
    let sofa = s.get("multi_seat_sofa-1").expect("a sofa is a multi-seat sofa in a living room");
    assert_eq!(sofa.position, [-2.5, 0.44, -1.0]);
    assert_eq!(sofa.size, [2.0, 0.88, 0.865]);
    assert!((sofa.yaw - 90.0).abs() < 1e-3, "{}", sofa.yaw);
    let table = s.get("coffee_table-1").unwrap();
    assert!((table.yaw + 90.0).abs() < 1e-3 && table.position == [-1.5, 0.2, -1.0], "{table:?}");
    assert_eq!(table.description, "Coffee table");
    assert_eq!(s.objects.len(), 2);
    assert_eq!(living.not_imported, vec![("Plant".to_string(), "no matching EditRoom category".to_string())], "the door stands in the wall, outside the floor");
    assert!(living.without_model.is_empty());

    let bedroom = file.import(&sh3d::ImportOptions { room: Some("1".into()), ..Default::default() }, &catalog()).unwrap();
    let stand = bedroom.scene.get("nightstand-1").unwrap();
    // Centre y = elevation + height / 2; the room's origin is (800, 175).
    assert_eq!(stand.position, [1.74, 0.275, -1.0]);
    assert_eq!(bedroom.without_model, vec!["double_bed-1".to_string(), "nightstand-1".to_string()], "{}", bedroom.summary(&file.home));
    assert!(bedroom.summary(&file.home).contains("without a model in the file: double_bed-1, nightstand-1"));
}

#[test]
fn saving_back_changes_only_what_the_edit_changed() {
    let dir = tempfile::tempdir().unwrap();
    let base = home(dir.path());
    let file = sh3d::open(&base, &Limits::default()).unwrap();
    let living = file.import(&sh3d::ImportOptions { room: Some("0".into()), ..Default::default() }, &catalog()).unwrap();

    // Unedited: Home.xml byte for byte, every other entry as it was, the stale `Home` dropped.
    let same = dir.path().join("same.sh3d");
    let r = sh3d_export::export(&base, &living.scene, Default::default(), &catalog(), &same, &Limits::default()).unwrap();
    assert_eq!((r.changed, r.added, r.removed, r.unchanged), (0, 0, 0, 2));
    let before = entries(&base);
    let after = entries(&same);
    assert_eq!(after, before.iter().filter(|(n, _)| n != "Home").cloned().collect::<Vec<_>>());

    // Moved 30 cm right and turned to face the front: two numbers change, an angle attribute
    // is inserted where there was none; the bed (another room) is untouched.
    let mut edited = living.scene.clone();
    let table = edited.objects.iter_mut().find(|o| o.id == "coffee_table-1").unwrap();
    table.position[0] += 0.3;
    table.yaw = 180.0;
    edited.objects.retain(|o| o.id != "multi_seat_sofa-1");
    let mut chair = edited.objects[0].clone();
    chair.id = "armchair-1".into();
    chair.category = editroom::scene::Category::Armchair;
    chair.description = "a green velvet armchair".into();
    chair.asset = None;
    chair.position = [0.5, 0.4, 0.2];
    chair.size = [0.8, 0.8, 0.8];
    chair.yaw = -90.0;
    edited.objects.push(chair);
    let out = dir.path().join("edited.sh3d");
    let r = sh3d_export::export(&base, &edited, Default::default(), &catalog(), &out, &Limits::default()).unwrap();
    assert_eq!((r.changed, r.added, r.removed, r.unchanged), (1, 1, 1, 0), "{r}");
    let xml = String::from_utf8(entries(&out).into_iter().find(|(n, _)| n == "Home.xml").unwrap().1).unwrap();
    let expected = HOME_XML
        .replace("name='Coffee table' model='table.obj' x='150' y='200' angle='1.5707964'", "name='Coffee table' model='table.obj' x='180.0' y='200' angle='3.1415927'")
        .replace("  <pieceOfFurniture id='p1' catalogId='eTeks#sofa2' name='Sofa' model='sofa.obj' x='50' y='200' angle='4.712389' width='200' depth='86.5' height='88'/>\n", "");
    let (kept, added) = xml.split_at(xml.find("  <pieceOfFurniture id='pieceOfFurniture-editroom-armchair-1'").expect("the armchair appended"));
    assert_eq!(kept, &expected[..expected.len() - "</home>\n".len()]);
    // The model entry is named by the mesh (one entry per mesh, shared by the pieces drawn with it).
    let model = added.split("model='").nth(1).and_then(|m| m.split('\'').next()).unwrap();
    assert!(model.starts_with("editroom-") && model.ends_with(".obj"), "{model}");
    assert!(added.contains(&format!("name='Armchair' description='a green velvet armchair' creator='EditRoom' model='{model}' x='350.0' y='320.0' elevation='0.0' angle='1.5707964' width='80.0' depth='80.0' height='80.0'")), "{added}");
    assert!(entries(&out).iter().any(|(n, b)| n == model && b.starts_with(b"# written by EditRoom\nv ")));
    // Read back, the edit is there exactly.
    let again = sh3d::open(&out, &Limits::default()).unwrap().import(&sh3d::ImportOptions { room: Some("0".into()), ..Default::default() }, &catalog()).unwrap();
    for o in &edited.objects {
        let got = again.scene.objects.iter().find(|g| g.category == o.category).unwrap();
        for k in 0..3 {
            assert!((got.position[k] - o.position[k]).abs() < 1e-5 && (got.size[k] - o.size[k]).abs() < 1e-5, "{got:?} vs {o:?}");
        }
        assert!((got.yaw - o.yaw).abs() < 1e-3 || (got.yaw - o.yaw).abs() > 359.99, "{got:?} vs {o:?}");
    }
    // A scene from elsewhere has no room in this home.
    let bedroom = editroom::scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    let e = sh3d_export::export(&base, &bedroom, Default::default(), &catalog(), &dir.path().join("x.sh3d"), &Limits::default()).unwrap_err().to_string();
    assert!(e.contains("none of the home's rooms has this scene's floor"), "{e}");
    assert!(!dir.path().join("x.sh3d").exists());
}

#[test]
fn hostile_homes_are_refused_with_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let err = |name: &str, entries: &[(&str, &[u8])]| {
        let path = dir.path().join(name);
        zip_of(&path, entries);
        sh3d::open(&path, &Limits::default()).err().unwrap_or_else(|| panic!("{name} was accepted")).to_string()
    };
    let e = err("bomb.sh3d", &[("Home.xml", &vec![b' '; 300 * 1024 * 1024])]);
    assert!(e.contains("Home.xml is 314572800 bytes, over the 134217728-byte limit"), "{e}");
    let e = err("traversal.sh3d", &[("../../etc/passwd", b"x"), ("Home.xml", b"<home/>")]);
    assert!(e.contains("../../etc/passwd"), "{e}");
    let e = err("broken.sh3d", &[("Home.xml", b"<home><room name='a'>")]);
    assert!(e.contains("broken.sh3d: Home.xml") && !e.contains('\n'), "{e}");
    let laughs = format!(
        "<?xml version='1.0'?><!DOCTYPE home [<!ENTITY a0 'lol'>{}]><home><room name='&a9;'/></home>",
        (1..10).map(|i| format!("<!ENTITY a{i} '{}'>", format!("&a{};", i - 1).repeat(10))).collect::<String>()
    );
    let e = err("laughs.sh3d", &[("Home.xml", laughs.as_bytes())]);
    assert!(e.contains("Home.xml") && e.contains("declares an XML entity"), "{e}");
    let many: String = (0..2_100_000).map(|_| "<a/>").collect();
    let e = err("huge.sh3d", &[("Home.xml", format!("<home>{many}</home>").as_bytes())]);
    assert!(e.contains("huge.sh3d: Home.xml") && e.contains("more than 2000000 XML nodes"), "{e}");
    let e = err("old.sh3d", &[("Home", b"java")]);
    assert!(e.contains("before 5.3") && e.contains("save it again"), "{e}");
    let e = err("nothome.sh3d", &[("readme.txt", b"hi")]);
    assert!(e.contains("not a Sweet Home 3D home"), "{e}");
    let e = err("nan.sh3d", &[("Home.xml", b"<home><pieceOfFurniture name='x' x='NaN' y='0' width='1' depth='1' height='1'/></home>")]);
    assert!(e.contains("line 1: <pieceOfFurniture> x=\"NaN\" is not a number"), "{e}");
    std::fs::write(dir.path().join("text.sh3d"), "not a zip").unwrap();
    let e = sh3d::open(&dir.path().join("text.sh3d"), &Limits::default()).err().expect("a text file is no home").to_string();
    assert!(e.contains("text.sh3d") && !e.contains('\n'), "{e}");
    let fifo = dir.path().join("fifo.sh3d");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    assert!(sh3d::open(&fifo, &Limits::default()).err().unwrap().to_string().contains("not a regular file"));
}

#[test]
fn glb_export_reads_back_the_same_boxes() {
    let catalog = Catalog::standard();
    for room in ["assets/scenes/bedroom.room.json", "assets/scenes/living_room.room.json", "tests/data/rooms/living_open.room.json"] {
        let scene = editroom::scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(room)).unwrap();
        let (bytes, report) = glb::to_glb(&scene, &catalog).unwrap();
        assert_eq!(&bytes[..4], b"glTF");
        assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize, bytes.len());
        assert_eq!(report.objects, scene.objects.len());
        let boxes = glb::read_boxes(&bytes).unwrap();
        assert_eq!(boxes.len(), scene.objects.len());
        for (b, o) in boxes.iter().zip(&scene.objects) {
            assert_eq!((b.id.as_str(), b.category.as_str()), (o.id.as_str(), o.category.name()));
            for k in 0..3 {
                assert!((b.position[k] - o.position[k]).abs() < 1e-3 && (b.size[k] - o.size[k]).abs() < 1e-3, "{room}: {b:?} vs {o:?}");
            }
            let d = (b.yaw - o.yaw).rem_euclid(360.0);
            assert!(d < 0.01 || d > 359.99, "{room}: {b:?} vs {o:?}");
        }
        // EditRoom's own model reader takes the whole file as one mesh spanning the room.
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("room.glb"), &bytes).unwrap();
        let src = editroom::catalog::archive::DirSource::new(dir.path(), &Limits::default());
        let mesh = editroom::catalog::gltf_import::load(&src, "room.glb", &Limits::default()).unwrap();
        let (lo, hi) = mesh.bounds().unwrap();
        assert!(hi[1] - lo[1] >= scene.room.height() - 1e-3 && hi[0] - lo[0] >= scene.room.size[0], "{room}: {lo:?} {hi:?}");
        assert!(mesh.parts.iter().any(|p| p.material.texture.is_some()), "{room}: textures come back");
    }
}

/// The home's own models: the sofa and the coffee table of the living room come with model
/// entries; as a library in the catalog, the objects are drawn with them (a box of 12
/// triangles here), not with the bundled meshes of their class.
#[test]
fn a_homes_own_models_draw_its_furniture() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("boxes.sh3d");
    let cube = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 5 1 4 8\n";
    zip_of(&path, &[("Home.xml", HOME_XML.as_bytes()), ("sofa.obj", cube.as_bytes()), ("table.obj", cube.as_bytes())]);
    let file = sh3d::open(&path, &Limits::default()).unwrap();
    let mut imported = file.import(&sh3d::ImportOptions { room: Some("0".into()), ..Default::default() }, &catalog()).unwrap();
    let (library, objects) = file.library(&imported);
    assert_eq!(objects, ["multi_seat_sofa-1", "coffee_table-1"]);
    assert_eq!(library.entries[0].model, "sofa.obj");
    let mut cat = catalog();
    let ids = cat.add_home_models(library);
    assert_eq!(ids[0], format!("home:{}#multi_seat_sofa-1", path.display()));
    for (object, id) in objects.iter().zip(&ids) {
        imported.scene.get_mut(object).unwrap().asset = Some(id.clone());
    }
    for o in &imported.scene.objects {
        let r = cat.resolve_object(o);
        assert_eq!(r.item.as_deref(), o.asset.as_deref(), "{} is drawn with its own model", o.id);
        assert_eq!(r.mesh.triangle_count(), 12, "{}", o.id);
    }
    // Opening the home again replaces its items (no duplicates).
    let (again, _) = file.library(&imported);
    let n = cat.len();
    cat.add_home_models(again);
    assert_eq!(cat.len(), n);
}

/// The door in the partition (x = 600 cm, between the rooms' edges at 595 and 605 cm) is an
/// opening of both rooms, at the same place; it stays a piece of the home on export.
#[test]
fn a_door_in_a_wall_becomes_an_opening_of_each_room_it_joins() {
    let dir = tempfile::tempdir().unwrap();
    let file = sh3d::open(&home(dir.path()), &Limits::default()).unwrap();
    for (room, x_edge) in [("Living room", 2.95), ("Bedroom", -1.95)] {
        let im = file.import(&sh3d::ImportOptions { room: Some(room.into()), ..Default::default() }, &catalog()).unwrap();
        let s = &im.scene;
        assert_eq!(s.room.openings.len(), 1, "{room}: {:?}", s.room.openings);
        let door = &s.room.openings[0];
        assert_eq!((door.id.as_str(), door.kind, door.sill), ("door-1", editroom::scene::OpeningKind::Door, 0.0));
        assert!((door.width - 0.915).abs() < 1e-4 && (door.height - 2.085).abs() < 1e-4, "{door:?}");
        assert_eq!(door.swing(), editroom::scene::Swing::Sliding, "no sash: no leaf sweeps the floor");
        let span = door.span(&s.room.floor_polygon()).unwrap();
        let c = span.centre();
        assert!((c[0] - x_edge).abs() < 1e-3 && (c[1] - (1.75 - im.origin_cm[1] / 100.0)).abs() < 1e-3, "{room}: centre {c:?}");
        assert!(im.summary(&file.home).contains("1 doors and windows (door-1)"), "{}", im.summary(&file.home));
        assert!(!im.not_imported.iter().any(|(n, _)| n == "Door"));
    }
}

/// Doors and windows in the glTF export: a node per opening named by its id, the door mesh
/// written once for both doors, each frame in its hole, the walls holed behind it; the
/// object boxes read back exactly as before (docs/FORMATS.md, "glTF scenes").
#[test]
fn glb_export_has_the_openings_in_holes_in_the_walls() {
    use editroom::scene::{Opening, OpeningKind};
    let mut scene = editroom::scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    // A second door, on the front wall (z = 1.8, from x = 2.2 toward −2.2).
    let door2 = Opening { id: "door-2".into(), offset: 1.0, wall: 2, ..scene.room.opening("door-1").unwrap().clone() };
    scene.room.openings.push(door2);
    let (bytes, report) = glb::to_glb(&scene, &Catalog::standard()).unwrap();
    assert_eq!((report.objects, report.openings), (scene.objects.len(), 3));
    assert_eq!(glb::read_boxes(&bytes).unwrap().len(), scene.objects.len(), "opening nodes are not object boxes");
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let raw: serde_json::Value = serde_json::from_slice(&gltf::Glb::from_slice(&bytes).unwrap().json).unwrap();
    let node = |id: &str| gltf.document.nodes().find(|n| raw["nodes"][n.index()]["name"] == id).unwrap_or_else(|| panic!("no node {id}"));
    let mesh_name = |id: &str| raw["meshes"][node(id).mesh().unwrap().index()]["name"].as_str().unwrap().to_string();
    assert_eq!(node("door-1").mesh().unwrap().index(), node("door-2").mesh().unwrap().index(), "the doors share one mesh");
    assert_eq!((mesh_name("door-1"), mesh_name("window-1")), ("opening-door".to_string(), "opening-window".to_string()));
    let names: Vec<&str> = raw["meshes"].as_array().unwrap().iter().filter_map(|m| m["name"].as_str()).collect();
    assert_eq!(names.iter().filter(|n| n.starts_with("opening-")).count(), 2, "{names:?}");
    for o in &scene.room.openings {
        let extras = &raw["nodes"][node(&o.id).index()]["extras"];
        assert_eq!(serde_json::from_value::<Opening>(extras["opening"].clone()).unwrap(), *o);
        assert!(extras.get("category").is_none());
    }
    let kept: Vec<Opening> = serde_json::from_value(raw["scenes"][0]["extras"]["room"]["openings"].clone()).unwrap();
    assert_eq!(kept, scene.room.openings);
    // door-1 is on wall 3 (x = −2.2), centred at z = −0.9: the frame fills its hole, centred
    // in the 10 cm wall outside the floor.
    let (t, _, s) = node("door-1").transform().decomposed();
    let want = ([-2.25, 2.05 / 2.0, -0.9], [0.8, 2.05, 0.1]);
    assert!((0..3).all(|k| (t[k] - want.0[k]).abs() < 1e-4 && (s[k] - want.1[k]).abs() < 1e-4), "{t:?} {s:?}");
    assert_eq!(scene.room.opening("window-1").unwrap().kind, OpeningKind::Window);
    // The walls have a hole there: no wall triangle crosses the line through the door's middle.
    let walls = node("walls").mesh().unwrap();
    let blob = gltf::Glb::from_slice(&bytes).unwrap().bin.unwrap().into_owned();
    let mut tris = Vec::new();
    for p in walls.primitives() {
        let r = p.reader(|_| Some(&blob));
        let pos: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
        let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
        tris.extend(idx.chunks_exact(3).map(|c| [pos[c[0] as usize], pos[c[1] as usize], pos[c[2] as usize]]));
    }
    let crosses = |y: f32, z: f32| tris.iter().any(|t| segment_crosses_triangle([-2.0, y, z], [-2.5, y, z], t));
    assert!(!crosses(1.0, -0.9), "the exported wall has no hole for the door");
    assert!(crosses(2.5, -0.9) && crosses(1.0, 0.5), "the wall above and beside the door is missing");
}

/// Whether the segment `p → q` crosses the triangle `t` (Möller–Trumbore).
fn segment_crosses_triangle(p: [f32; 3], q: [f32; 3], t: &[[f32; 3]; 3]) -> bool {
    let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f32; 3], b: [f32; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (d, e1, e2) = (sub(q, p), sub(t[1], t[0]), sub(t[2], t[0]));
    let h = cross(d, e2);
    let det = dot(e1, h);
    if det.abs() < 1e-9 {
        return false;
    }
    let s = sub(p, t[0]);
    let u = dot(s, h) / det;
    let qv = cross(s, e1);
    let v = dot(d, qv) / det;
    let w = dot(e2, qv) / det;
    (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && (0.0..=1.0).contains(&w)
}
