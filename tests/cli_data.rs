//! `editroom data generate` and `data stats` end to end through the binary.

use std::process::Command;

fn editroom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap()
}

#[test]
fn generate_then_stats_then_check_every_scene() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ds");
    let o = editroom(&["data", "generate", "--room", "dining_room", "--scenes", "20", "--seed", "7", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let scenes: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".room.json"))
        .collect();
    assert_eq!(scenes.len(), 20);
    for s in &scenes {
        let c = editroom(&["check", "--strict", s.to_str().unwrap()]);
        assert!(c.status.success(), "{}: {}", s.display(), String::from_utf8_lossy(&c.stderr));
    }
    let pairs = std::fs::read_to_string(out.join("pairs.jsonl")).unwrap();
    let first: serde_json::Value = serde_json::from_str(pairs.lines().next().unwrap()).unwrap();
    for key in ["source", "target", "op", "command"] {
        assert!(first.get(key).is_some(), "pair lacks {key}");
    }
    let st = editroom(&["data", "stats", out.to_str().unwrap()]);
    assert!(st.status.success());
    let text = String::from_utf8(st.stdout).unwrap();
    assert!(text.contains("20 rooms") && text.contains("dining_table"), "{text}");
    // Bad arguments: an unknown room type and a folder that is not a dataset.
    let bad = editroom(&["data", "generate", "--room", "garage", "--scenes", "1", "--out", out.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    let missing = editroom(&["data", "stats", dir.path().join("nope").to_str().unwrap()]);
    assert_eq!(missing.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&missing.stderr).trim_end().lines().count(), 1);
}
