//! Project files from outside: `editroom history` prints the tree and exports a node's scene;
//! a save killed with SIGKILL at random points always leaves the old or the new whole file.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use editroom::project::{HistoryTree, NodeInfo, Origin, Project};
use editroom::scene::{self, Scene};

fn bedroom() -> Scene {
    scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json")).unwrap()
}

/// A project with a branch: root → 1 (desk back) → 2 (stool removed); root → 3 (chair turned).
fn project(nodes_per_branch: usize) -> Project {
    let s0 = bedroom();
    let mut t = HistoryTree::new(s0.clone());
    t.root_time(1_765_000_000);
    for k in 0..nodes_per_branch {
        let mut s = t.current().clone();
        s.get_mut("desk-1").unwrap().position[2] -= 0.01;
        let mut info = NodeInfo::new(Origin::Chat, format!("chat: move the desk 1 cm back ({k})"));
        info.command = Some("move the desk 1 cm back".into());
        // Fixed times: the parent and the child process must write the same bytes.
        info.time = 1_765_000_000 + k as u64;
        t.commit(s, info);
    }
    t.checkout(0);
    let mut s = s0.clone();
    s.get_mut("chair-1").unwrap().yaw += 45.0;
    let mut info = NodeInfo::new(Origin::Manual, "rotate chair-1");
    info.time = 1_765_000_000;
    assert!(t.commit(s, info));
    t.rename(t.current_id(), Some("chair turned".into()));
    Project::new(t)
}

#[test]
fn history_prints_the_tree_and_exports_a_node() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.editroom");
    project(2).save(&path).unwrap();
    let bin = env!("CARGO_BIN_EXE_editroom");
    let out = Command::new(bin).args(["history", path.to_str().unwrap(), "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["current"], 3);
    assert_eq!(v["branches"], 2);
    assert_eq!(v["nodes"].as_array().unwrap().len(), 4);
    assert_eq!(v["nodes"][2]["parent"], 1);
    assert_eq!(v["nodes"][3]["parent"], 0);
    assert_eq!(v["nodes"][3]["name"], "chair turned");
    assert_eq!(v["nodes"][1]["command"], "move the desk 1 cm back");
    assert_eq!(v["nodes"][0]["children"], serde_json::json!([1, 3]));

    let text = Command::new(bin).args(["history", path.to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.starts_with("4 nodes, 2 branch(es); current node 3\n") && text.contains(">   3 chair turned\n"), "{text}");

    let node = dir.path().join("node2.room.json");
    let out = Command::new(bin).args(["history", path.to_str().unwrap(), "--export", "2", "--out", node.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = scene::load(&node).unwrap();
    assert!((s.get("desk-1").unwrap().position[2] - (bedroom().get("desk-1").unwrap().position[2] - 0.02)).abs() < 1e-5);
    let bad = Command::new(bin).args(["history", path.to_str().unwrap(), "--export", "9", "--out", node.to_str().unwrap()]).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no node 9: the project has nodes 0 to 3"));
    // A broken project names the path of the problem.
    std::fs::write(&path, std::fs::read_to_string(&path).unwrap().replacen("\"parent\": 1", "\"parent\": 7", 1)).unwrap();
    let bad = Command::new(bin).args(["history", path.to_str().unwrap()]).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("$.nodes[2].parent: expected a node index below 2"), "{}", String::from_utf8_lossy(&bad.stderr));
}

/// Run by `a_killed_save_leaves_the_old_or_the_new_file` in a child process: saves two
/// versions of a project in turn, forever.
#[test]
#[ignore]
fn child_saves_forever() {
    let Some(path) = std::env::var_os("EDITROOM_TEST_SAVE_PATH") else { return };
    let (a, b) = (project(300), project(301));
    loop {
        a.save(Path::new(&path)).unwrap();
        b.save(Path::new(&path)).unwrap();
    }
}

#[test]
fn a_killed_save_leaves_the_old_or_the_new_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.editroom");
    let (a, b) = (project(300).to_json_string(), project(301).to_json_string());
    assert!(a.len() > 1_000_000, "big enough that a save takes a while: {} bytes", a.len());
    let mut seen = [0usize; 2];
    let mut rng = 12345u64;
    for round in 0..30 {
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--ignored", "--exact", "child_saves_forever", "--nocapture"])
            .env("EDITROOM_TEST_SAVE_PATH", &path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        std::thread::sleep(Duration::from_millis(150 + (rng >> 33) % 400));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let Ok(text) = std::fs::read_to_string(&path) else { continue };
        assert!(text == a || text == b, "round {round}: a partial file ({} bytes)", text.len());
        seen[(text == b) as usize] += 1;
        Project::from_json_str(&text).unwrap();
    }
    assert!(seen[0] + seen[1] >= 25, "the child saved in most rounds: {seen:?}");
    // The kills fell at different points of the alternating saves, not always after the same one.
    assert!(seen[0] > 0 && seen[1] > 0, "both versions were left by some kill: {seen:?}");
}

/// A scene file is named as one (its `format` is read before its other keys are refused), and
/// what a project says is printed on its own line, escaped: a label cannot fake a node or
/// clear the terminal.
#[test]
fn history_names_a_scene_file_and_prints_what_the_file_says_escaped() {
    let bin = env!("CARGO_BIN_EXE_editroom");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.room.json");
    let out = Command::new(bin).args(["history", scene.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&out.stderr), "error: $.format: this is a scene file (*.room.json): open it as a scene\n");

    let mut t = HistoryTree::new(bedroom());
    let mut s = t.current().clone();
    s.get_mut("desk-1").unwrap().position[2] -= 0.1;
    let mut info = NodeInfo::new(Origin::Chat, "open\n> 7 FAKE NODE *");
    info.command = Some("\u{1b}[2J move the desk".into());
    t.commit(s, info);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.editroom");
    Project::new(t).save(&path).unwrap();
    let out = Command::new(bin).args(["history", path.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text, "2 nodes, 1 branch(es); current node 1\n  0 open\n>   1 open\\n> 7 FAKE NODE *  \"\\u{1b}[2J move the desk\"\n");
}
