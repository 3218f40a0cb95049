//! `editroom plan`: the op JSON on stdout, messages on stderr, exit 0 / 2 (ambiguous) / 1.

use std::path::{Path, PathBuf};
use std::process::Command;

use editroom::ops::EditOp;
use editroom::planner::cli::plan_file;

fn demo(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{name}.room.json"))
}

#[test]
fn library_entry_point() {
    let out = plan_file(&demo("bedroom"), "move the bed left", "rules", false);
    assert_eq!(out.code, 0);
    let ops: Vec<EditOp> = serde_json::from_str(out.stdout.as_deref().unwrap()).unwrap();
    assert_eq!(ops.len(), 1);
    assert!(out.stderr.iter().any(|l| l.starts_with("note:") && l.contains("default")), "{:?}", out.stderr);

    let out = plan_file(&demo("bedroom"), "remove the nightstand", "rules", false);
    assert_eq!(out.code, 2);
    assert!(out.stdout.is_none());
    assert!(out.stderr[0].starts_with("error:"));
    assert!(out.stderr.iter().any(|l| l.contains("candidate nightstand-1")), "{:?}", out.stderr);

    let out = plan_file(&demo("bedroom"), "remove the piano", "rules", false);
    assert_eq!(out.code, 1);
    let out = plan_file(Path::new("/nonexistent/room.json"), "move the bed left", "rules", false);
    assert_eq!(out.code, 1);
    let out = plan_file(&demo("bedroom"), "move the bed left", "magic", false);
    assert_eq!(out.code, 1);
    assert!(out.stderr[0].contains("unknown planner"));
}

#[test]
fn binary_prints_ops_and_exits_with_the_right_code() {
    let exe = env!("CARGO_BIN_EXE_editroom");
    let run = |cmd: &str| {
        Command::new(exe)
            .args(["plan", "--scene"])
            .arg(demo("living_room"))
            .args(["--command", cmd])
            .env_remove("EDITROOM_LLM_URL")
            .output()
            .expect("run editroom")
    };
    let out = run("replace the sofa with an l-shaped sofa and remove the lounge chair");
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let ops: Vec<EditOp> = serde_json::from_slice(&out.stdout).expect("stdout is the op JSON array");
    // The ops themselves, written by hand: the sofa replaced by an L-shaped one, the lounge
    // chair removed, nothing else.
    let want: Vec<EditOp> = serde_json::from_str(
        r#"[{"op":"replace","target":"multi_seat_sofa-1","category":"l_shaped_sofa","description":"an l-shaped sofa"},{"op":"remove","target":"lounge_chair-1"}]"#,
    )
    .unwrap();
    assert_eq!(ops, want);
    let out = run("rotate the armchair 30 degrees");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("armchair-1") && err.contains("armchair-2"), "{err}");
    let out = run("");
    assert_eq!(out.status.code(), Some(1));
    // --planner llm with no server configured is a clear error, not a hang.
    let out = Command::new(exe)
        .args(["plan", "--planner", "llm", "--scene"])
        .arg(demo("bedroom"))
        .args(["--command", "move the bed left"])
        .env_remove("EDITROOM_LLM_URL")
        .env_remove("OPENAI_API_KEY")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("EDITROOM_LLM_URL"));
}

/// `editroom plan --scene bedroom --command COMMAND`: (exit code, stdout, stderr).
fn plan_bedroom(command: &str) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_editroom"))
        .args(["plan", "--scene"])
        .arg(demo("bedroom"))
        .args(["--command", command])
        .env_remove("EDITROOM_LLM_URL")
        .output()
        .expect("run editroom");
    (out.status.code(), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// A 41-digit number does not fit the op JSON's f32 and used to read as no number at all (the
/// default 0.5 m, 90°, ×1.2 with exit 0); now it is one error line quoting the words.
#[test]
fn a_41_digit_number_is_a_clear_error_not_a_default() {
    let big = format!("1{}", "0".repeat(40));
    assert_eq!(big.len(), 41);
    for (command, quoted) in [
        (format!("move the bed {big} cm left"), format!("{big} cm")),
        (format!("rotate the bed {big} degrees"), format!("{big} degrees")),
        (format!("make the bed {big} times bigger"), big.clone()),
        (format!("scale the bed by {big}"), big.clone()),
    ] {
        let (code, stdout, stderr) = plan_bedroom(&command);
        assert_eq!(code, Some(1), "{command}: {stderr}");
        assert!(stdout.is_empty(), "{command}: {stdout}");
        assert_eq!(stderr, format!("error: “{quoted}” is out of range for a room\n"), "{command}");
    }
}

/// `plan` refuses a command making more ops than `edit` runs, in `edit`'s own words, for the
/// command and for an op file of that length; the limit itself still plans.
#[test]
fn a_command_making_40_ops_is_refused_by_plan_as_by_edit() {
    let exe = env!("CARGO_BIN_EXE_editroom");
    let command = |n: usize| vec!["rotate the bed 10 degrees"; n].join(" and ");
    let (code, stdout, stderr) = plan_bedroom(&command(editroom::ops::MAX_OPS));
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(serde_json::from_str::<Vec<EditOp>>(&stdout).expect("op JSON").len(), editroom::ops::MAX_OPS);

    let (code, stdout, stderr) = plan_bedroom(&command(40));
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    assert_eq!(stderr, "error: 40 ops, more than the limit of 32 per command\n");

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.room.json");
    let edit = Command::new(exe)
        .args(["edit", "--scene"])
        .arg(demo("bedroom"))
        .args(["--command", &command(40), "--out"])
        .arg(&out)
        .env_remove("EDITROOM_LLM_URL")
        .output()
        .expect("run editroom edit");
    assert_eq!(edit.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&edit.stderr), stderr, "edit --command says what plan says");
    assert!(!out.exists());

    let ops_file = dir.path().join("ops.json");
    let one = r#"{"op":"rotate","target":"double_bed-1","angle":10}"#;
    std::fs::write(&ops_file, format!("[{}]", vec![one; 40].join(","))).unwrap();
    let edit = Command::new(exe)
        .args(["edit", "--scene"])
        .arg(demo("bedroom"))
        .arg("--ops")
        .arg(&ops_file)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run editroom edit");
    assert_eq!(edit.status.code(), Some(1));
    let edit_err = String::from_utf8_lossy(&edit.stderr);
    assert_eq!(edit_err, format!("error: {}: 40 ops, more than the limit of 32 per command\n", ops_file.display()));
    assert!(!out.exists());
}

// ---------------------------------------------------------------------------------------------
// Doors and windows as places and references (docs/FORMATS.md, "Openings").

use serde_json::{Value, json};

/// A 4 × 3.6 m bedroom: a door in the left wall (wall 3, centre x −2, z 1.0), a window in the
/// back wall (wall 0, centre x 0, z −1.8), a bed on the right, a wardrobe in the back-left
/// corner and a chair near the door.
fn bedroom_with_openings() -> Value {
    json!({
        "format": "editroom-scene", "version": 1,
        "room": {"type": "bedroom", "size": [4.0, 2.6, 3.6], "openings": [
            {"id": "door-1", "kind": "door", "wall": 3, "offset": 0.8, "width": 0.9, "height": 2.05},
            {"id": "window-1", "kind": "window", "wall": 0, "offset": 2.0, "width": 1.2, "height": 1.2, "sill": 0.9}
        ]},
        "objects": [
            {"id": "double_bed-1", "category": "double_bed", "position": [1.0, 0.3, 0.3], "size": [1.6, 0.6, 2.0], "yaw": -90.0},
            {"id": "wardrobe-1", "category": "wardrobe", "position": [-1.3, 1.0, -1.5], "size": [1.0, 2.0, 0.6], "yaw": 0.0},
            {"id": "chair-1", "category": "chair", "position": [-0.5, 0.45, 1.3], "size": [0.5, 0.9, 0.5], "yaw": 0.0}
        ]
    })
}

/// `editroom plan --scene S --command C` on the scene `scene` written to a file: (exit code,
/// stdout, stderr).
fn plan_scene(scene: &Value, command: &str) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.room.json");
    std::fs::write(&path, scene.to_string()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_editroom"))
        .args(["plan", "--scene"])
        .arg(&path)
        .args(["--command", command])
        .env_remove("EDITROOM_LLM_URL")
        .output()
        .expect("run editroom");
    (out.status.code(), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn add(category: &str, relation: &str, reference: &str) -> Value {
    json!({"op": "add", "category": category, "description": format!("a {category}"), "relation": relation, "reference": reference})
}

fn translate(direction: &str, distance: f64) -> Value {
    json!({"op": "translate", "target": "chair-1", "direction": direction, "distance": distance})
}

/// Every phrase prints the ops the editor runs: an add's relation into the room from the
/// window's wall ("under", "in front of"), along the door's wall ("next to", "beside"), moves
/// in room directions, and a turn that points the chair's front at the window.
#[test]
fn doors_and_windows_as_places_print_the_ops_the_editor_runs() {
    let scene = bedroom_with_openings();
    let cases: Vec<(&str, Value)> = vec![
        ("add a desk under the window", json!([add("desk", "closely in front of", "window-1")])),
        ("add a desk in front of the window", json!([add("desk", "closely in front of", "window-1")])),
        // The door's wall is free for 1.75 m toward the back (up to the wardrobe), 0.35 m toward the front.
        ("add a cabinet next to the door", json!([add("cabinet", "closely behind", "door-1")])),
        ("add a cabinet beside the door", json!([add("cabinet", "closely behind", "door-1")])),
        // Next to the bed, on its side toward the door (3 m away: not "closely").
        ("add a chair between the door and the bed", json!([add("chair", "left of", "double_bed-1")])),
        // Under the window for a piece lower than the sill, beside it for one that would cover it.
        ("add a desk against the wall with the window", json!([add("desk", "closely in front of", "window-1")])),
        ("add a wardrobe against the wall with the window", json!([add("wardrobe", "closely right of", "window-1")])),
        ("add a desk under the left window", json!([add("desk", "closely in front of", "window-1")])),
        ("add a desk under the window on the left", json!([add("desk", "closely in front of", "window-1")])),
        ("add a desk under window-1", json!([add("desk", "closely in front of", "window-1")])),
        // The door is left of the chair: away is right, the default step 0.5 m; toward is left,
        // stopping 5 cm before the door's zone (x −2 to −1.1), 0.35 m from the chair.
        ("move the chair away from the door", json!([translate("right", 0.5)])),
        ("move the chair toward the door", json!([translate("left", 0.3)])),
        ("move the chair between the door and the bed", json!([translate("back", 0.65)])),
        // Right first would stop it halfway on a taken spot, so it goes back first.
        ("move the chair under the window", json!([translate("back", 2.8), translate("right", 0.5)])),
        ("push the chair against the wall with the window", json!([translate("back", 2.85)])),
    ];
    for (command, want) in cases {
        let (code, stdout, stderr) = plan_scene(&scene, command);
        assert_eq!(code, Some(0), "{command}: {stderr}");
        let got: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{command}: {e}: {stdout}"));
        assert_eq!(got, want, "{command}: {stderr}");
    }
    // "turn the chair to face the window": its front (sin yaw, cos yaw) points at the window's
    // centre (x 0, z −1.8) from the chair (x −0.5, z 1.3).
    let (code, stdout, stderr) = plan_scene(&scene, "turn the chair to face the window");
    assert_eq!(code, Some(0), "{stderr}");
    let got: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!((got[0]["op"].as_str(), got[0]["target"].as_str(), got.as_array().map(Vec::len)), (Some("rotate"), Some("chair-1"), Some(1)));
    let yaw = got[0]["angle"].as_f64().unwrap().to_radians();
    let (to_x, to_z) = (0.5, -1.8 - 1.3);
    let cos = (yaw.sin() * to_x + yaw.cos() * to_z) / f64::hypot(to_x, to_z);
    assert!(cos > 0.9999, "{got}: the chair would face ({}, {})", yaw.sin(), yaw.cos());
    assert!((got[0]["angle"].as_f64().unwrap() - 170.8).abs() < 0.05, "{got}");
}

/// Several windows are told apart like objects (room-frame position, order); "the window" with
/// two of them is the same "which one?" question (exit 2) naming both; "move the door" is one
/// line saying doors are part of the room; a room without a door says what it has.
#[test]
fn which_window_the_door_is_not_a_target_and_a_room_without_a_door() {
    let mut scene = bedroom_with_openings();
    let openings = scene["room"]["openings"].as_array_mut().unwrap();
    openings.push(json!({"id": "window-2", "kind": "window", "wall": 1, "offset": 1.8, "width": 1.0, "height": 1.2, "sill": 0.9}));
    openings.push(json!({"id": "door-2", "kind": "door", "wall": 2, "offset": 1.0, "width": 0.8, "height": 2.05}));

    let (code, stdout, stderr) = plan_scene(&scene, "add a desk under the window");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    assert!(stderr.starts_with("error: “the window” could mean window-1 or window-2. Say which one, e.g. “the left window” or “the right window”.\n"), "{stderr}");
    assert!(stderr.contains("  candidate window-1 at x=0.00 z=-1.80: window, 1.20 m wide, wall 0\n"), "{stderr}");
    assert!(stderr.contains("  candidate window-2 at x=2.00 z=0.00: window, 1.00 m wide, wall 1\n"), "{stderr}");

    for (command, want) in [
        ("add a desk under the left window", add("desk", "closely in front of", "window-1")),
        // The right wall's inward normal is −x: into the room is "left of".
        ("add a desk under the window on the right", add("desk", "closely left of", "window-2")),
        ("add a desk under the second window", add("desk", "closely left of", "window-2")),
        // door-2 is in the front wall (z 1.8): in front of it is −z, past its zone.
        ("add a desk in front of the second door", add("desk", "behind", "door-2")),
    ] {
        let (code, stdout, stderr) = plan_scene(&scene, command);
        assert_eq!(code, Some(0), "{command}: {stderr}");
        assert_eq!(serde_json::from_str::<Value>(&stdout).unwrap(), json!([want]), "{command}");
    }

    for command in ["move the door", "move the door 30 cm left", "remove the window on the left", "rotate door-2 90 degrees"] {
        let (code, stdout, stderr) = plan_scene(&scene, command);
        assert_eq!(code, Some(1), "{command}: {stderr}");
        assert!(stdout.is_empty());
        assert_eq!(stderr.lines().count(), 1, "{command}: {stderr}");
        assert!(stderr.starts_with("error: “") && stderr.contains("” is part of the room, not furniture") && stderr.contains("edit them in the Inspector"), "{command}: {stderr}");
    }

    let mut no_door = bedroom_with_openings();
    no_door["room"]["openings"].as_array_mut().unwrap().remove(0);
    let (code, _, stderr) = plan_scene(&no_door, "add a chair next to the door");
    assert_eq!(code, Some(1));
    assert_eq!(stderr, "error: this scene has no door; its room has window-1 (window, 1.20 m wide, wall 0)\n");
    no_door["room"]["openings"] = json!([]);
    let (code, _, stderr) = plan_scene(&no_door, "move the chair toward the door");
    assert_eq!(code, Some(1));
    assert_eq!(stderr, "error: this scene has no door (its room has no doors or windows); refer to furniture or to left/right/front/back instead\n");
}

/// `edit --command "add a desk under the window"`: the editor places the desk on the window's
/// inner side, across its span, as the relation says.
#[test]
fn edit_puts_the_desk_under_the_window() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, out) = (dir.path().join("in.room.json"), dir.path().join("out.room.json"));
    std::fs::write(&scene, bedroom_with_openings().to_string()).unwrap();
    let r = Command::new(env!("CARGO_BIN_EXE_editroom"))
        .args(["edit", "--scene"])
        .arg(&scene)
        .args(["--command", "add a desk under the window", "--seed", "3", "--out"])
        .arg(&out)
        .env_remove("EDITROOM_LLM_URL")
        .output()
        .expect("run editroom edit");
    assert_eq!(r.status.code(), Some(0), "{}", String::from_utf8_lossy(&r.stderr));
    let s = editroom::scene::load(&out).expect("the edited scene");
    let desk = s.objects.iter().find(|o| o.category == editroom::scene::Category::Desk).expect("a desk was added");
    let window = s.reference("window-1").unwrap();
    assert_eq!(editroom::scene::graph::relation(desk, &window), Some(editroom::scene::graph::Relation::CloselyInFrontOf), "{desk:?}");
    assert!(desk.position[0].abs() < 0.6 && desk.position[2] < -0.5, "in front of the window (x −0.6 to 0.6 on the back wall): {desk:?}");
    assert_eq!(s.objects.len(), 4);
}
