//! Doors and windows in scene files (docs/FORMATS.md, "Openings", "Usable rooms"): read,
//! validated with the path of each problem, written back unchanged, and judged by `check`
//! (blocked doors, covered windows, unreachable pieces, the walkable share; `--strict`, `--json`).

use serde_json::{Value, json};

const BIN: &str = env!("CARGO_BIN_EXE_editroom");

/// A 4 × 3.6 m bedroom: a door in the left wall (wall 3), a window in the back wall (wall 0),
/// a bed against the right wall and a wardrobe on the back wall beside the window.
fn bedroom() -> Value {
    json!({
        "format": "editroom-scene", "version": 1,
        "room": {"type": "bedroom", "size": [4.0, 2.6, 3.6], "openings": [
            {"id": "door-1", "kind": "door", "wall": 3, "offset": 0.8, "width": 0.9, "height": 2.05},
            {"id": "window-1", "kind": "window", "wall": 0, "offset": 2.0, "width": 1.2, "height": 1.2, "sill": 0.9}
        ]},
        "objects": [
            {"id": "double_bed-1", "category": "double_bed", "position": [1.0, 0.3, 0.3], "size": [1.6, 0.6, 2.0], "yaw": -90.0},
            {"id": "wardrobe-1", "category": "wardrobe", "position": [-1.3, 1.0, -1.5], "size": [1.0, 2.0, 0.6], "yaw": 0.0}
        ]
    })
}

fn check(scene: &Value, args: &[&str]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.room.json");
    std::fs::write(&path, serde_json::to_string(scene).unwrap()).unwrap();
    let out = std::process::Command::new(BIN).arg("check").arg(&path).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn openings_read_back_exactly_and_old_files_open_unchanged() {
    let s = editroom::scene::io::from_json_str(&bedroom().to_string()).unwrap();
    assert_eq!(s.room.openings.len(), 2);
    assert_eq!((s.room.openings[0].swing(), s.room.openings[0].sill), (editroom::scene::Swing::In, 0.0));
    let text = editroom::scene::to_json_string(&s);
    assert_eq!(editroom::scene::io::from_json_str(&text).unwrap(), s);
    assert!(!text.contains("\"swing\""), "defaults are not written: {text}");
    let mut old = bedroom();
    old["room"].as_object_mut().unwrap().remove("openings");
    let s = editroom::scene::io::from_json_str(&old.to_string()).unwrap();
    assert!(s.room.openings.is_empty() && !editroom::scene::to_json_string(&s).contains("openings"), "a file without openings is written without them");
    // Every bundled room has a door and a window now, and is usable.
    for room in ["bedroom", "living_room", "dining_room"] {
        let demo = editroom::scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{room}.room.json"))).unwrap();
        let kinds: Vec<_> = demo.room.openings.iter().map(|o| o.kind).collect();
        assert_eq!(kinds, [editroom::scene::OpeningKind::Door, editroom::scene::OpeningKind::Window], "{room}");
        let v = editroom::layout::judge(&demo);
        assert!(v.is_usable() && v.covered.is_empty(), "{room}: {v:?}");
    }
}

#[test]
fn every_opening_error_names_its_path() {
    let cases: Vec<(Box<dyn Fn(&mut Value)>, &str, &str)> = vec![
        (Box::new(|v| v["room"]["openings"][0]["offset"] = json!(0.3)), "$.room.openings[0]", "the whole width must be on its wall"),
        (Box::new(|v| v["room"]["openings"][0]["wall"] = json!(4)), "$.room.openings[0].wall", "the floor has walls 0 to 3, not 4"),
        (Box::new(|v| v["room"]["openings"][0]["sill"] = json!(0.2)), "$.room.openings[0].sill", "a door stands on the floor"),
        (Box::new(|v| v["room"]["openings"][1]["height"] = json!(2.0)), "$.room.openings[1]", "above the room's 2.60 m"),
        (Box::new(|v| v["room"]["openings"][1]["swing"] = json!("in")), "$.room.openings[1].swing", "is for doors only"),
        (Box::new(|v| v["room"]["openings"][0]["kind"] = json!("arch")), "$.room.openings[0].kind", "\"arch\" is not one of door, window"),
        (Box::new(|v| v["room"]["openings"][1]["id"] = json!("door-1")), "$.room.openings[1].id", "duplicate id \"door-1\""),
        (Box::new(|v| v["objects"][0]["id"] = json!("window-1")), "$.objects[0].id", "is the id of an opening too"),
        (Box::new(|v| v["room"]["openings"][0]["width"] = json!(-1)), "$.room.openings[0].width", "must be > 0"),
        (Box::new(|v| v["room"]["openings"][0]["hue"] = json!(1)), "$.room.openings[0].hue", "unknown field"),
        (
            Box::new(|v| v["room"]["openings"].as_array_mut().unwrap().push(json!({"id": "window-2", "kind": "window", "wall": 0, "offset": 2.5, "width": 1.0, "height": 1.0, "sill": 1.0}))),
            "$.room.openings[2]",
            "window-2 overlaps window-1 on wall 0 by 0.60 m",
        ),
    ];
    for (mutate, path, message) in cases {
        let mut v = bedroom();
        mutate(&mut v);
        let e = editroom::scene::io::from_json_str(&v.to_string()).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{path}: ")) && e.contains(message) && !e.contains('\n'), "{path}: {e}");
    }
}

#[test]
fn check_names_a_blocked_door_a_covered_window_and_an_unreachable_piece() {
    let (code, out, _) = check(&bedroom(), &["--strict"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("ok: every door free, every piece reachable") && out.contains("walkable floor:"), "{out}");

    // The wardrobe moved in front of the door and turned against the window.
    let mut v = bedroom();
    v["objects"][1]["position"] = json!([-1.6, 1.0, 1.0]);
    v["objects"][1]["yaw"] = json!(90.0);
    v["objects"].as_array_mut().unwrap().push(json!({"id": "bookshelf-1", "category": "bookshelf", "position": [0.0, 1.0, -1.6], "size": [1.0, 2.0, 0.4], "yaw": 0.0}));
    let (code, out, err) = check(&v, &[]);
    assert_eq!(code, 0, "without --strict a problem is a warning: {err}");
    assert!(out.contains("warning: door-1 blocked by wardrobe-1"), "{out}");
    assert!(out.contains("warning: window-1 covered by bookshelf-1"), "{out}");
    assert!(out.contains("warning: unreachable: double_bed-1: "), "the way in is closed: {out}");
    let (code, _, err) = check(&v, &["--strict"]);
    assert_eq!(code, 1);
    assert!(err.contains("1 door(s) blocked") && err.contains("piece(s) unreachable"), "{err}");

    let (code, out, _) = check(&v, &["--json"]);
    assert_eq!(code, 0);
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["blocked"], json!([{"opening": "door-1", "by": ["wardrobe-1"]}]));
    assert_eq!(j["covered"], json!([{"opening": "window-1", "by": ["bookshelf-1"]}]));
    assert!(j["unreachable"].as_array().unwrap().iter().any(|u| u["id"] == "double_bed-1" && u["reason"].as_str().unwrap().starts_with("double_bed-1: ")), "{j}");
    let walkable = j["walkable"].as_f64().unwrap();
    assert!((0.0..0.2).contains(&walkable), "the blocked door leaves almost nothing reachable: {walkable}");
    assert_eq!(j["collisions"], json!([]));
}

#[test]
fn a_room_without_a_door_says_reachability_is_not_checked() {
    let mut v = bedroom();
    v["room"]["openings"].as_array_mut().unwrap().remove(0);
    let (code, out, _) = check(&v, &["--strict"]);
    assert_eq!(code, 0);
    assert!(out.contains("no door: reachability not checked"), "{out}");
}

/// Runs `edit --ops` on `scene`; returns the exit code, stderr, the scene written (if any) and
/// the report.
fn edit(scene: &Value, ops: &str, extra: &[&str]) -> (i32, String, Option<Value>, Value) {
    let dir = tempfile::tempdir().unwrap();
    let (s, o, out, report) = (dir.path().join("in.room.json"), dir.path().join("ops.json"), dir.path().join("out.room.json"), dir.path().join("report.json"));
    std::fs::write(&s, scene.to_string()).unwrap();
    std::fs::write(&o, ops).unwrap();
    let p = |x: &std::path::Path| x.to_str().unwrap().to_string();
    let mut args = vec!["edit".to_string(), "--scene".into(), p(&s), "--ops".into(), p(&o), "--out".into(), p(&out), "--report".into(), p(&report), "--seed".into(), "3".into()];
    args.extend(extra.iter().map(|a| a.to_string()));
    let r = std::process::Command::new(BIN).args(&args).output().unwrap();
    let written = std::fs::read_to_string(&out).ok().map(|t| serde_json::from_str(&t).unwrap());
    let report = std::fs::read_to_string(&report).ok().map(|t| serde_json::from_str(&t).unwrap()).unwrap_or(Value::Null);
    (r.status.code().unwrap_or(-1), String::from_utf8_lossy(&r.stderr).into_owned(), written, report)
}

fn object<'a>(scene: &'a Value, id: &str) -> &'a Value {
    scene["objects"].as_array().unwrap().iter().find(|o| o["id"] == id).unwrap()
}

#[test]
fn a_move_into_a_doors_zone_stops_short_and_names_the_door() {
    // The wardrobe (back wall, z from −1.8 to −1.2) moved 2.5 m forward would stand across the
    // door's zone (x −2 to −1.1, z 0.55 to 1.45).
    let (code, err, out, report) = edit(&bedroom(), r#"[{"op":"translate","target":"wardrobe-1","direction":"front","distance":2.5}]"#, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("door-1"), "the door is named: {err}");
    let op = &report["ops"][0];
    assert!(op["obstacles"].as_array().unwrap().contains(&json!("door-1")), "{op}");
    let w = object(out.as_ref().unwrap(), "wardrobe-1");
    let z = w["position"][2].as_f64().unwrap();
    assert!(z > -1.5 && z + 0.3 <= 0.55 + 1e-3, "moved toward the door and stopped before its zone: z = {z}");
    let s = editroom::scene::io::from_json_str(&out.unwrap().to_string()).unwrap();
    assert!(editroom::layout::judge(&s).blocked.is_empty());
}

#[test]
fn an_add_next_to_the_door_or_under_the_window_keeps_the_door_free() {
    let ops = r#"[{"op":"add","category":"cabinet","description":"a small white cabinet","relation":"closely behind","reference":"door-1"},
                  {"op":"add","category":"desk","description":"a wooden desk","relation":"closely in front of","reference":"window-1"}]"#;
    let (code, err, out, _) = edit(&bedroom(), ops, &[]);
    assert_eq!(code, 0, "{err}");
    let out = out.unwrap();
    let s = editroom::scene::io::from_json_str(&out.to_string()).unwrap();
    let v = editroom::layout::judge(&s);
    assert!(v.blocked.is_empty() && v.collisions.is_empty() && v.unreachable.is_empty(), "{v:?}");
    let desk = s.objects.iter().find(|o| o.category == editroom::scene::Category::Desk).unwrap();
    assert!(desk.position[0].abs() < 0.6 && desk.position[2] < -0.8, "under the window (x −0.6 to 0.6 on the back wall): {desk:?}");
    let cabinet = s.objects.iter().find(|o| o.category == editroom::scene::Category::Cabinet).unwrap();
    let door = s.reference("door-1").unwrap();
    assert_eq!(editroom::scene::graph::relation(cabinet, &door), Some(editroom::scene::graph::Relation::CloselyBehind), "{cabinet:?}");
}

/// An add whose relation holds only near its reference's corner: a stool closely left of a tall
/// cabinet whose side stands 0.4 m from the left wall (too narrow for the stool straight
/// left), with free floor in front of that gap. The placement searches the whole free floor.
#[test]
fn an_add_finds_the_free_spot_where_its_relation_holds() {
    let scene = json!({
        "format": "editroom-scene", "version": 1,
        "room": {"type": "bedroom", "size": [4.0, 2.6, 3.6], "openings": [
            {"id": "door-1", "kind": "door", "wall": 1, "offset": 3.0, "width": 0.9, "height": 2.05}]},
        "objects": [
            {"id": "cabinet-1", "category": "cabinet", "position": [-1.1, 0.9, -1.55], "size": [1.0, 1.8, 0.5], "yaw": 0.0},
            {"id": "double_bed-1", "category": "double_bed", "position": [0.9, 0.3, -0.6], "size": [1.6, 0.6, 2.0], "yaw": 0.0}
        ]
    });
    let (code, err, out, _) = edit(&scene, r#"[{"op":"add","category":"stool","description":"a small round stool","relation":"closely left of","reference":"cabinet-1"}]"#, &[]);
    assert_eq!(code, 0, "{err}");
    let s = editroom::scene::io::from_json_str(&out.unwrap().to_string()).unwrap();
    let stool = s.objects.iter().find(|o| o.category == editroom::scene::Category::Stool).unwrap();
    assert_eq!(editroom::scene::graph::relation(stool, s.get("cabinet-1").unwrap()), Some(editroom::scene::graph::Relation::CloselyLeftOf), "{stool:?}");
    let v = editroom::layout::judge(&s);
    assert!(v.collisions.is_empty() && v.outside.is_empty() && v.blocked.is_empty(), "{v:?}");
}

/// An add whose relation cannot hold anywhere free (behind a wardrobe that stands against the
/// back wall) goes to the free spot nearest its reference, says so, and keeps the room usable.
#[test]
fn an_add_with_no_place_in_its_relation_stands_at_the_nearest_free_spot() {
    let (code, err, out, report) = edit(&bedroom(), r#"[{"op":"add","category":"stool","description":"a small round stool","relation":"closely behind","reference":"wardrobe-1"}]"#, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("no free spot is closely behind wardrobe-1"), "{err}");
    assert_eq!(report["feasible"], true);
    let s = editroom::scene::io::from_json_str(&out.unwrap().to_string()).unwrap();
    let stool = s.objects.iter().find(|o| o.category == editroom::scene::Category::Stool).unwrap();
    let w = s.get("wardrobe-1").unwrap();
    assert!((stool.position[0] - w.position[0]).hypot(stool.position[2] - w.position[2]) < 1.2, "near the wardrobe: {stool:?}");
    assert!(editroom::layout::judge(&s).is_usable(), "{:?}", editroom::layout::judge(&s));
}
