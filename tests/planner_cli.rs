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
    assert_eq!(ops.len(), 2);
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
