//! `editroom eval` end to end through the binary: the two reference editors on a bedroom split.

use std::process::Command;

fn editroom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap()
}

fn row<'a>(report: &'a serde_json::Value, editor: &str, kind: &str) -> &'a serde_json::Value {
    let e = report["editors"].as_array().unwrap().iter().find(|e| e["editor"] == editor).unwrap();
    e["rows"].as_array().unwrap().iter().find(|r| r["kind"] == kind).unwrap_or_else(|| panic!("{editor} has no {kind} row"))
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {v}"))
}

#[test]
fn references_on_a_bedroom_split() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eval");
    let o = editroom(&["eval", "--room", "bedroom", "--pairs", "60", "--editors", "identity,exact", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("| **overall** | exact |") && stdout.contains("| translate | identity |"), "{stdout}");
    assert_eq!(std::fs::read_to_string(out.join("eval.md")).unwrap(), stdout);
    assert!(out.join("test-data/pairs.jsonl").exists() && out.join("test-data/dataset.json").exists());
    // The forced-conflict split: the exact op collides or leaves the room by construction,
    // doing nothing never does.
    assert!(stdout.contains("## Forced conflicts"), "{stdout}");
    let conflicts: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("conflicts.json")).unwrap()).unwrap();
    let exact = conflicts["editors"].as_array().unwrap().iter().find(|e| e["editor"] == "exact").unwrap();
    let pairs = exact["pairs"].as_array().unwrap();
    assert!(pairs.len() >= 10, "{} forced conflicts", pairs.len());
    assert!(pairs.iter().all(|p| p["collision"] == true || p["out_of_room"] == true || p["unusable"] == true), "{pairs:?}");
    assert!(pairs.iter().any(|p| p["unusable"] == true), "the generated rooms have doors: some forced conflicts block one or cut a piece off");
    assert_eq!(num(row(&conflicts, "identity", "overall"), "collision_rate"), 0.0);

    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("eval.json")).unwrap()).unwrap();
    assert_eq!(report["pairs"], 60);
    // The exact editor returns each pair's target, so its rows say only that the pipeline
    // (pairs, matching, aggregation) scores a perfect edit as perfect; the identity rows below
    // say it scores doing nothing as poor, so a metric stuck at 1 fails here. The models' own
    // numbers are checked op by op in tests/edit_quality.rs.
    let kinds = ["translate", "rotate", "scale", "replace", "add", "remove"];
    let mut total = 0;
    for kind in kinds {
        let ex = row(&report, "exact", kind);
        total += ex["count"].as_u64().unwrap();
        assert!(ex["count"].as_u64().unwrap() >= 5, "{kind}: {ex}");
        assert_eq!(ex["failed"], 0);
        assert!(num(ex, "edited_iou") > 0.99, "exact {kind}: {ex}");
        assert_eq!(num(ex, "untouched_iou"), 1.0, "exact {kind}: {ex}");
        assert!(num(ex, "iou") > 0.99 && num(ex, "symmetric_iou") > 0.99, "exact {kind}: {ex}");
        assert_eq!(num(ex, "collision_rate"), 0.0, "exact {kind}: {ex}");
        assert_eq!(num(ex, "out_of_room_rate"), 0.0, "exact {kind}: {ex}");
        // Every test-split description is in the bundled MiniLM table, so S-IOU is always there.
        assert!(num(ex, "s_iou") > 0.99, "exact {kind}: {ex}");

        let id = row(&report, "identity", kind);
        assert_eq!(num(id, "untouched_iou"), 1.0, "identity {kind}: {id}");
        assert_eq!(num(id, "collision_rate"), 0.0);
        eprintln!(
            "identity {kind:9} n {:2}  paper IOU {:.3}  symmetric {:.3}  edited {:.3}",
            id["count"],
            num(id, "iou"),
            num(id, "symmetric_iou"),
            num(id, "edited_iou")
        );
    }
    assert_eq!(total, 60);
    assert!(num(row(&report, "identity", "translate"), "edited_iou") < 0.9);
    assert!(num(row(&report, "identity", "scale"), "edited_iou") < 0.95, "an unscaled object is not its scaled target");
    assert_eq!(num(row(&report, "identity", "remove"), "edited_iou"), 0.0);
    assert_eq!(num(row(&report, "identity", "add"), "edited_iou"), 0.0);
    // "Do nothing" keeps every object of a remove pair's target in place, so the paper IOU is 1.
    assert_eq!(num(row(&report, "identity", "remove"), "iou"), 1.0);
    assert!(num(row(&report, "identity", "remove"), "symmetric_iou") < 1.0);
    // S-IOU from the MiniLM features: exact keeps descriptions, so S-IOU equals IOU; a replace
    // by identity keeps the old description, so its S-IOU falls below its IOU.
    assert!(stdout.contains("S-IOU: MiniLM embeddings"), "{stdout}");
    let ex = row(&report, "exact", "overall");
    assert!((num(ex, "s_iou") - num(ex, "iou")).abs() < 1e-3, "{ex}");
    let id = row(&report, "identity", "replace");
    assert!(num(id, "s_iou") < num(id, "iou"), "{id}");
}

#[test]
fn bad_arguments_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eval");
    let o = editroom(&["eval", "--room", "bedroom", "--pairs", "4", "--editors", "identity,oracle", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown editor \"oracle\"") && err.trim_end().lines().count() == 1, "{err}");
    let o = editroom(&["eval", "--room", "bedroom", "--mode", "fast", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let o = editroom(&["eval", "--room", "bedroom", "--pairs", "0", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
}

/// Living rooms include L-shaped floors; the report gives their edit quality beside the
/// rectangles', from the same pairs.
#[test]
fn l_shaped_floors_are_reported_beside_rectangles() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eval");
    let o = editroom(&["eval", "--room", "living_room", "--pairs", "180", "--editors", "identity,exact", "--conflicts", "0", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let count = |title: &str| -> u64 {
        let rest = stdout.split_once(&format!("## {title} (")).unwrap_or_else(|| panic!("no {title} section:\n{stdout}")).1;
        rest.split_once(" ops)").unwrap().0.parse().unwrap()
    };
    let (shaped, rectangular) = (count("L-shaped floors"), count("Rectangular floors"));
    assert!(shaped > 0 && shaped + rectangular == 180, "{shaped} + {rectangular}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("floor_shaped.json")).unwrap()).unwrap();
    assert_eq!(report["pairs"], shaped);
    assert_eq!(num(row(&report, "exact", "overall"), "out_of_room_rate"), 0.0);
}
