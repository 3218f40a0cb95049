//! No command replaces the file it reads: an output (`--out`, `--report`) that is an input, by
//! the same path, a symbolic link or a hard link, is refused with exit 1 before anything is
//! written, and the input stays byte for byte as it was.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bedroom() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")
}

/// A folder with a scene, a project of it, an op file and a (stand-in) home, each its own copy.
fn inputs() -> (tempfile::TempDir, [PathBuf; 4]) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("room.room.json");
    std::fs::copy(bedroom(), &scene).unwrap();
    let project = dir.path().join("room.editroom");
    editroom::project::Project::new(editroom::project::HistoryTree::new(editroom::scene::load(&scene).unwrap())).save(&project).unwrap();
    let ops = dir.path().join("ops.json");
    std::fs::write(&ops, r#"[{"op":"translate","target":"desk-1","direction":"left","distance":0.1}]"#).unwrap();
    let home = dir.path().join("flat.sh3d");
    std::fs::write(&home, b"PK\x03\x04 not really a home").unwrap();
    (dir, [scene, project, ops, home])
}

/// Runs editroom; expects it refused because `input` would be replaced, and `input` unchanged.
fn refused(args: &[&Path], input: &Path) {
    let before = std::fs::read(input).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    assert!(stderr.starts_with("error: ") && stderr.contains(" is the input file") && stderr.contains("choose another output file"), "{args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert_eq!(std::fs::read(input).unwrap(), before, "{args:?} left {} as it was", input.display());
}

fn p(s: &str) -> &Path {
    Path::new(s)
}

#[test]
fn history_export_never_replaces_the_project() {
    let (dir, [_, project, _, _]) = inputs();
    refused(&[p("history"), &project, p("--export"), p("0"), p("--out"), &project], &project);
    let link = dir.path().join("link.room.json");
    std::os::unix::fs::symlink(&project, &link).unwrap();
    refused(&[p("history"), &project, p("--export"), p("0"), p("--out"), &link], &project);
    let hard = dir.path().join("hard.room.json");
    std::fs::hard_link(&project, &hard).unwrap();
    refused(&[p("history"), &project, p("--export"), p("0"), p("--out"), &hard], &project);
    let relative = dir.path().join(".").join("room.editroom");
    refused(&[p("history"), &project, p("--export"), p("0"), p("--out"), &relative], &project);
    // Another file is written as before.
    let other = dir.path().join("node0.room.json");
    let out = Command::new(env!("CARGO_BIN_EXE_editroom")).args([p("history"), &project, p("--export"), p("0"), p("--out"), &other]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(editroom::scene::load(&other).unwrap(), editroom::scene::load(&bedroom()).unwrap());
}

#[test]
fn export_never_replaces_its_scene_or_its_base() {
    let (dir, [scene, _, _, home]) = inputs();
    refused(&[p("export"), &scene, p("--format"), p("glb"), p("--out"), &scene], &scene);
    refused(&[p("export"), &scene, p("--format"), p("sh3d"), p("--out"), &scene], &scene);
    refused(&[p("export"), &scene, p("--format"), p("sh3d"), p("--base"), &home, p("--out"), &home], &home);
    let link = dir.path().join("link.sh3d");
    std::os::unix::fs::symlink("flat.sh3d", &link).unwrap();
    refused(&[p("export"), &scene, p("--format"), p("sh3d"), p("--base"), &home, p("--out"), &link], &home);
}

#[test]
fn import_never_replaces_its_home() {
    let (dir, [_, _, _, home]) = inputs();
    refused(&[p("import"), &home, p("--out"), &home], &home);
    let hard = dir.path().join("hard.room.json");
    std::fs::hard_link(&home, &hard).unwrap();
    refused(&[p("import"), &home, p("--out"), &hard], &home);
}

#[test]
fn edit_never_replaces_its_scene_or_its_ops() {
    let (_dir, [scene, _, ops, _]) = inputs();
    refused(&[p("edit"), p("--scene"), &scene, p("--ops"), &ops, p("--out"), &scene], &scene);
    refused(&[p("edit"), p("--scene"), &scene, p("--ops"), &ops, p("--out"), &ops], &ops);
    let other = scene.with_file_name("edited.room.json");
    refused(&[p("edit"), p("--scene"), &scene, p("--ops"), &ops, p("--out"), &other, p("--report"), &scene], &scene);
    assert!(!other.exists(), "nothing written");
}

#[cfg(feature = "gui")]
#[test]
fn render_never_replaces_its_scene() {
    let (_dir, [scene, _, _, _]) = inputs();
    refused(&[p("render"), &scene, p("--out"), &scene], &scene);
}
