//! Every file the CLI writes: checked before anything is written, never replacing a read-only
//! file without --force (and then keeping its mode), written through symlinks, and an
//! unsupported picture format refused before an empty file could be left.
#![cfg(all(unix, feature = "gui"))]

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Command;

fn bedroom() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json").display().to_string()
}

fn editroom(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn outputs_are_checked_first_read_only_files_kept_and_symlinks_followed() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n).display().to_string();
    let ops = d("ops.json");
    std::fs::write(&ops, r#"[{"op":"translate","target":"desk-1","direction":"back","distance":0.2}]"#).unwrap();

    // A read-only output: refused, untouched; with --force replaced and still read-only.
    std::fs::write(d("ro.room.json"), "keep me").unwrap();
    std::fs::set_permissions(d("ro.room.json"), std::fs::Permissions::from_mode(0o444)).unwrap();
    let (code, err) = editroom(&["edit", "--scene", &bedroom(), "--ops", &ops, "--out", &d("ro.room.json")]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("read-only") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(d("ro.room.json")).unwrap(), "keep me");
    let (code, err) = editroom(&["edit", "--scene", &bedroom(), "--ops", &ops, "--out", &d("ro.room.json"), "--force"]);
    assert_eq!(code, 0, "{err}");
    assert!(editroom::scene::load(Path::new(&d("ro.room.json"))).is_ok());
    assert_eq!(std::fs::metadata(d("ro.room.json")).unwrap().permissions().mode() & 0o777, 0o444, "the mode is kept");

    // Through a symlink: the link stays, its target gets the scene.
    std::fs::write(d("real.room.json"), "old").unwrap();
    std::os::unix::fs::symlink("real.room.json", d("link.room.json")).unwrap();
    let (code, err) = editroom(&["edit", "--scene", &bedroom(), "--ops", &ops, "--out", &d("link.room.json")]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::symlink_metadata(d("link.room.json")).unwrap().file_type().is_symlink());
    assert!(editroom::scene::load(Path::new(&d("real.room.json"))).is_ok());

    // --trace onto a file: refused before --out is written.
    std::fs::write(d("trace"), "a file").unwrap();
    let (code, err) = editroom(&["edit", "--scene", &bedroom(), "--ops", &ops, "--out", &d("new.room.json"), "--trace", &d("trace")]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--trace needs a folder"), "{err}");
    assert!(!Path::new(&d("new.room.json")).exists(), "nothing written");

    // render --out photo.jpg: refused before rendering; the old photo stays.
    std::fs::write(d("photo.jpg"), "a photo").unwrap();
    let (code, err) = editroom(&["render", &bedroom(), "--out", &d("photo.jpg")]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("only PNG output is supported"), "{err}");
    assert_eq!(std::fs::read_to_string(d("photo.jpg")).unwrap(), "a photo");
}

/// A valid scene whose edit's result is not one: an add whose description (kept as given,
/// whatever the models sample) is longer than a scene file allows. The edit's own result is
/// checked, named as the edit's doing, and nothing is written.
#[test]
fn an_edit_whose_result_is_not_a_valid_scene_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n).display().to_string();
    let long = format!("a {}long stool", "very ".repeat(200));
    assert!(long.len() > editroom::scene::io::MAX_DESCRIPTION);
    let ops = serde_json::json!([{"op": "add", "category": "stool", "description": long, "relation": "left of", "reference": "desk-1"}]);
    std::fs::write(d("ops.json"), ops.to_string()).unwrap();
    let (code, err) = editroom(&["edit", "--scene", &bedroom(), "--ops", &d("ops.json"), "--out", &d("out.room.json"), "--allow-collisions"]);
    assert_eq!(code, 1, "{err}");
    let last = err.lines().last().unwrap();
    assert!(last.starts_with("error: the edit's result is not a valid scene ($.objects[9].description: longer than"), "{err}");
    assert!(last.ends_with(&format!("nothing written to {}", d("out.room.json"))), "{err}");
    assert!(!Path::new(&d("out.room.json")).exists());
}
