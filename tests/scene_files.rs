//! Scene file loading: every validation error names its JSON path, hostile files fail cleanly,
//! saving is atomic, and the CLI turns each bad file into one line on stderr and exit code 1.

use std::path::{Path, PathBuf};
use std::process::Command;

use editroom::scene::{self, SceneError};
use serde_json::{Value, json};

fn demo(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes").join(format!("{name}.room.json"))
}

fn good() -> Value {
    json!({
        "format": "editroom-scene", "version": 1,
        "room": { "type": "bedroom", "size": [4.2, 2.8, 3.6],
                  "floor": [[-2.1,-1.8],[2.1,-1.8],[2.1,1.8],[-2.1,1.8]] },
        "objects": [
            { "id": "double_bed-1", "category": "double_bed", "description": "a wooden double bed",
              "asset": null, "position": [0.0, 0.55, -0.75], "size": [1.9, 1.1, 2.15], "yaw": 0.0 },
            { "id": "nightstand-1", "category": "nightstand", "description": "a small nightstand",
              "position": [-1.3, 0.25, -1.5], "size": [0.5, 0.5, 0.4], "yaw": 0.0 }
        ]
    })
}

/// Applies `edit` to the good scene and returns the error's (path, message).
fn error_of(edit: impl FnOnce(&mut Value)) -> (String, String) {
    let mut v = good();
    edit(&mut v);
    match scene::from_json_str(&v.to_string()) {
        Err(SceneError::Invalid { path, message }) => (path, message),
        Err(e) => panic!("expected a validation error, got {e}"),
        Ok(_) => panic!("expected an error for {v}"),
    }
}

#[test]
fn the_good_scene_and_demo_rooms_load() {
    let s = scene::from_json_str(&good().to_string()).unwrap();
    assert_eq!(s.objects.len(), 2);
    assert_eq!(s.objects[1].yaw, 0.0);
    for name in ["bedroom", "living_room", "dining_room"] {
        let s = scene::load(&demo(name)).unwrap();
        assert!(s.objects.len() >= 8, "{name} has {} objects", s.objects.len());
        assert!(editroom::scene::collision::collisions(&s).is_empty(), "{name} collides");
        assert!(editroom::scene::collision::out_of_room(&s).is_empty(), "{name} leaves the room");
    }
}

#[test]
fn every_validation_error_names_its_path() {
    let cases: Vec<(Box<dyn FnOnce(&mut Value)>, &str, &str)> = vec![
        (Box::new(|v| *v = json!([1, 2])), "$", "expected an object"),
        (Box::new(|v| { v.as_object_mut().unwrap().remove("format"); }), "$.format", "missing"),
        (Box::new(|v| v["format"] = json!("other")), "$.format", "expected \"editroom-scene\""),
        (Box::new(|v| v["version"] = json!(2)), "$.version", "unsupported version 2"),
        (Box::new(|v| v["version"] = json!("1")), "$.version", "unsupported version"),
        (Box::new(|v| v["extra"] = json!(1)), "$.extra", "unknown field"),
        (Box::new(|v| { v.as_object_mut().unwrap().remove("room"); }), "$.room", "missing"),
        (Box::new(|v| v["room"]["type"] = json!("kitchen")), "$.room.type", "unknown room type"),
        (Box::new(|v| v["room"]["type"] = json!(3)), "$.room.type", "expected a string"),
        (Box::new(|v| v["room"]["size"] = json!([4.2, 2.8])), "$.room.size", "expected 3 numbers"),
        (Box::new(|v| v["room"]["size"][1] = json!(-2.8)), "$.room.size[1]", "must be > 0"),
        (Box::new(|v| v["room"]["size"][2] = json!(0)), "$.room.size[2]", "must be > 0"),
        (Box::new(|v| v["room"]["size"][0] = json!("4")), "$.room.size[0]", "expected a number"),
        (Box::new(|v| v["room"]["size"][0] = json!(1e39)), "$.room.size[0]", "out of range"),
        (Box::new(|v| v["room"]["floor"] = json!([[0, 0], [1, 0]])), "$.room.floor", "at least 3 points"),
        (
            Box::new(|v| v["room"]["floor"] = json!([[-2.1,-1.8],[-2.1,1.8],[2.1,1.8],[2.1,-1.8]])),
            "$.room.floor",
            "counter-clockwise",
        ),
        (
            Box::new(|v| v["room"]["floor"] = json!([[0,0],[4,0],[4,4],[0,4],[2,-1]])),
            "$.room.floor",
            "crosses itself",
        ),
        (Box::new(|v| v["room"]["floor"][1] = json!([1.0])), "$.room.floor[1]", "expected 2 numbers"),
        (Box::new(|v| v["objects"] = json!({})), "$.objects", "expected an array"),
        (Box::new(|v| v["objects"][0] = json!("bed")), "$.objects[0]", "expected an object"),
        (Box::new(|v| { v["objects"][1].as_object_mut().unwrap().remove("id"); }), "$.objects[1].id", "missing"),
        (Box::new(|v| v["objects"][1]["id"] = json!("  ")), "$.objects[1].id", "must not be empty"),
        (Box::new(|v| v["objects"][1]["id"] = json!("double_bed-1")), "$.objects[1].id", "duplicate id"),
        (Box::new(|v| v["objects"][0]["category"] = json!("bed")), "$.objects[0].category", "unknown category"),
        (
            Box::new(|v| v["objects"][0]["category"] = json!("dining_table")),
            "$.objects[0].category",
            "not allowed in a bedroom",
        ),
        (Box::new(|v| v["objects"][0]["position"] = json!([0, 1])), "$.objects[0].position", "expected 3 numbers"),
        (Box::new(|v| v["objects"][0]["position"][2] = json!(null)), "$.objects[0].position[2]", "expected a number"),
        (Box::new(|v| v["objects"][1]["size"][0] = json!(-0.5)), "$.objects[1].size[0]", "must be > 0"),
        (Box::new(|v| v["objects"][1]["yaw"] = json!("90")), "$.objects[1].yaw", "expected a number"),
        (Box::new(|v| v["objects"][1]["description"] = json!(5)), "$.objects[1].description", "expected a string"),
        (Box::new(|v| v["objects"][1]["asset"] = json!([])), "$.objects[1].asset", "expected a string"),
        (Box::new(|v| v["objects"][1]["positon"] = json!([0, 0, 0])), "$.objects[1].positon", "unknown field"),
    ];
    for (edit, want_path, want_msg) in cases {
        let (path, message) = error_of(edit);
        assert_eq!(path, want_path, "message was: {message}");
        assert!(message.contains(want_msg), "{path}: \"{message}\" lacks \"{want_msg}\"");
    }
}

#[test]
fn hostile_files_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    // 100 MB (sparse) file: refused by size before it is read whole.
    let big = dir.path().join("big.room.json");
    std::fs::File::create(&big).unwrap().set_len(100 * 1024 * 1024).unwrap();
    assert!(matches!(scene::load(&big), Err(SceneError::TooLarge { .. })));
    // Deep nesting: serde_json's recursion limit, not a stack overflow.
    let deep = "[".repeat(200_000) + &"]".repeat(200_000);
    assert!(matches!(scene::from_json_str(&deep), Err(SceneError::Syntax(_))));
    // Binary data.
    let bin = dir.path().join("bin.room.json");
    std::fs::write(&bin, [0x89u8, b'P', b'N', b'G', 0, 0xff, 0xfe]).unwrap();
    assert!(matches!(scene::load(&bin), Err(SceneError::NotText(_))));
    assert!(matches!(scene::from_json_str("{\"a\":\0}"), Err(SceneError::NotText(_))));
    // Not JSON, truncated JSON, NaN literal, a number beyond f64.
    for text in ["hello", "{\"format\":", "{\"x\": NaN}", "[1e999]", ""] {
        assert!(matches!(scene::from_json_str(text), Err(SceneError::Syntax(_))), "{text}");
    }
    // A missing file and a folder.
    assert!(matches!(scene::load(&dir.path().join("nope.json")), Err(SceneError::Io { .. })));
    assert!(scene::load(dir.path()).is_err());
}

#[test]
fn save_is_atomic_and_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.room.json");
    let s = scene::load(&demo("living_room")).unwrap();
    scene::save(&path, &s).unwrap();
    assert_eq!(scene::load(&path).unwrap(), s);
    // An invalid scene is refused and the previous file is left untouched.
    let before = std::fs::read(&path).unwrap();
    let mut bad = s.clone();
    bad.objects[0].size[0] = f32::NAN;
    assert!(scene::save(&path, &bad).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 1, "no temporary files left: {names:?}");
}

fn editroom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap()
}

#[test]
fn cli_check_reports_one_line_and_exit_1_for_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let mut files: Vec<(PathBuf, &str)> = Vec::new();
    let mut write = |name: &str, bytes: Vec<u8>, expect: &'static str| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        files.push((p, expect));
    };
    write("empty.json", vec![], "not valid JSON");
    write("binary.json", vec![0, 159, 146, 150, 255], "not a text file");
    write("syntax.json", b"{\"format\": \"editroom-scene\",".to_vec(), "not valid JSON");
    let mut v = good();
    v["objects"][0]["size"][1] = json!(0);
    write("zero.json", v.to_string().into_bytes(), "$.objects[0].size[1]: must be > 0");
    let mut v = good();
    v["room"]["type"] = json!("garage");
    write("room.json", v.to_string().into_bytes(), "$.room.type");
    write("deep.json", ("[".repeat(5000) + &"]".repeat(5000)).into_bytes(), "recursion limit");
    files.push((dir.path().join("missing.json"), "No such file"));
    for (path, expect) in &files {
        let out = editroom(&["check", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{}: {stderr}", path.display());
        assert_eq!(stderr.trim_end().lines().count(), 1, "one line for {}: {stderr}", path.display());
        assert!(stderr.contains(expect), "{}: {stderr}", path.display());
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn cli_check_and_graph_on_demo_rooms() {
    let bed = demo("bedroom");
    let out = editroom(&["check", "--strict", bed.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("double_bed-1") && text.contains("ok: no collisions"));
    let out = editroom(&["graph", "--json", bed.to_str().unwrap()]);
    assert!(out.status.success());
    let edges: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert!(!edges.is_empty());
    let s = scene::load(&bed).unwrap();
    for e in &edges {
        let (a, b) = (e["subject"].as_str().unwrap(), e["object"].as_str().unwrap());
        assert!(s.get(a).is_some() && s.get(b).is_some());
    }
    // The pendant lamp hangs over the bed.
    assert!(edges.iter().any(|e| e["subject"] == "pendant_lamp-1" && e["relation"] == "above" && e["object"] == "double_bed-1"));
    assert!(edges.iter().any(|e| e["subject"] == "double_bed-1" && e["relation"] == "below" && e["object"] == "pendant_lamp-1"));
    assert!(edges.iter().any(|e| e["subject"] == "nightstand-1" && e["relation"] == "left of" && e["object"] == "double_bed-1"));
}

/// Runs the CLI with a deadline: a command that blocks (on a FIFO, say) fails the test.
fn cli_within(args: &[&str], seconds: u64) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(seconds);
    while child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            child.kill().unwrap();
            panic!("editroom {args:?} did not finish in {seconds} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn special_files_duplicate_keys_a_bom_and_control_characters() {
    let dir = tempfile::tempdir().unwrap();
    // A FIFO, a device and a folder are refused at once, each error said once.
    let fifo = dir.path().join("pipe.room.json");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    for (path, want) in [(fifo.to_str().unwrap(), "not a regular file (a FIFO)"), ("/dev/zero", "not a regular file (a device)"), (dir.path().to_str().unwrap(), "not a regular file (a directory)")] {
        for cmd in ["check", "graph"] {
            let out = cli_within(&[cmd, path], 20);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{cmd} {path}: {err}");
            assert!(err.contains(want) && err.matches(want).count() == 1, "{cmd} {path}: {err}");
        }
    }
    // A FIFO named like a model in the furniture folder, and one as a dataset's manifest.
    let furniture = dir.path().join("furniture/wardrobe");
    std::fs::create_dir_all(&furniture).unwrap();
    let mk = |p: &Path| {
        let c = std::ffi::CString::new(p.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    };
    mk(&furniture.join("pipe.obj"));
    let mut catalog = editroom::catalog::Catalog::empty();
    assert_eq!(catalog.add_user_folder(&dir.path().join("furniture")), 0);
    assert!(catalog.warnings.iter().any(|w| w.contains("not a regular file (a FIFO)")), "{:?}", catalog.warnings);
    let data = dir.path().join("data");
    std::fs::create_dir_all(&data).unwrap();
    mk(&data.join("dataset.json"));
    std::fs::copy(demo("bedroom"), data.join("scene-00000.room.json")).unwrap();
    let out = cli_within(&["data", "stats", data.to_str().unwrap()], 20);
    assert_eq!(out.status.code(), Some(0), "the stats without the manifest's figures, not a hang: {}", String::from_utf8_lossy(&out.stderr));
    let out = cli_within(&["check", dir.path().join("missing.room.json").to_str().unwrap()], 20);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("No such file or directory").count(), 1, "the I/O error once: {err}");
    // A second "objects" key would empty the room: refused.
    let text = good().to_string();
    let dup = text.replacen("\"objects\":", "\"objects\": [], \"objects\":", 1);
    let e = scene::from_json_str(&dup).unwrap_err().to_string();
    assert!(e.contains("the key \"objects\" appears twice in one object"), "{e}");
    let op_dup = r#"{"op":"remove","target":"a-1","target":"b-1"}"#;
    assert!(editroom::ops::parse_ops(op_dup).unwrap_err().contains("appears twice"));
    // A byte-order mark is fine.
    let bom = dir.path().join("bom.room.json");
    std::fs::write(&bom, format!("\u{feff}{text}")).unwrap();
    assert_eq!(scene::load(&bom).unwrap().objects.len(), 2);
    // An ANSI escape in an id is refused (it would be echoed to the terminal).
    let (path, message) = error_of(|v| v["objects"][0]["id"] = json!("bed\u{1b}[31m-1"));
    assert_eq!(path, "$.objects[0].id");
    assert!(message.contains("must be printable") && message.contains("U+001B"), "{message}");
}

#[test]
fn physical_bounds_and_caps() {
    let (path, message) = error_of(|v| v["objects"][0]["size"][0] = json!(1e20));
    assert_eq!(path, "$.objects[0].size[0]");
    assert_eq!(message, "1e20 m is not a physical size (at most 100 m)");
    let (path, message) = error_of(|v| v["objects"][1]["position"][2] = json!(5000.0));
    assert_eq!((path.as_str(), message.as_str()), ("$.objects[1].position[2]", "5000 m is not a position in a room (at most 1000 m from its centre)"));
    let (_, message) = error_of(|v| v["objects"][1]["yaw"] = json!(1e308));
    assert_eq!(message, "1e308 is out of range", "scientific notation, not 309 digits");
    let (path, message) = error_of(|v| {
        let one = v["objects"][1].clone();
        v["objects"] = json!((0..1001).map(|i| { let mut o = one.clone(); o["id"] = json!(format!("nightstand-{i}")); o }).collect::<Vec<_>>());
    });
    assert_eq!(path, "$.objects");
    assert!(message.starts_with("1001 objects, more than the limit of 1000"), "{message}");
    let many: Vec<_> = (0..33).map(|_| json!({"op": "remove", "target": "nightstand-1"})).collect();
    let e = editroom::ops::parse_ops(&json!(many).to_string()).unwrap_err();
    assert_eq!(e, "33 ops, more than the limit of 32 per command");
    // Op numbers out of range are quoted short too.
    let bedroom = scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap();
    let op = &editroom::ops::parse_ops(r#"[{"op":"scale","target":"double_bed-1","factor":1e30}]"#).unwrap()[0];
    assert_eq!(op.validate(&bedroom).unwrap_err().to_string(), "scale factor must be in [0.05, 20] and not 1, got 1e30");
}
