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
