//! The offline planner against a hand-written corpus of designer commands over the three demo
//! rooms (`tests/data/planner_corpus.jsonl`): every op kind, many phrasings, units in digits and
//! words, multi-op commands, and cases that must be reported as ambiguous or not found.
//!
//! Prints accuracy per op kind and per expected error kind, and asserts that every command is
//! planned as written (100 %) except the known misses: lines with a `"known_miss"` reason,
//! listed in the file itself, which must still miss (a fixed one fails the test until its mark
//! is dropped). No ambiguous mention is ever resolved silently.

use std::collections::BTreeMap;
use std::path::Path;

use editroom::ops::EditOp;
use editroom::planner::{Planner, RulesPlanner, check_ops};
use editroom::scene::{self, Scene};

const DIST_TOL: f32 = 0.011;
const ANGLE_TOL: f32 = 0.15;
const FACTOR_TOL: f32 = 0.002;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scenes() -> BTreeMap<String, Scene> {
    ["bedroom", "living_room", "dining_room"]
        .iter()
        .map(|n| {
            let path = root().join(format!("assets/scenes/{n}.room.json"));
            let s = scene::load(&path).unwrap_or_else(|e| panic!("demo room {}: {e}", path.display()));
            (n.to_string(), s)
        })
        .collect()
}

#[derive(Debug)]
struct Case {
    line: usize,
    scene: String,
    command: String,
    expected: Result<Vec<EditOp>, String>,
    /// Why the planner is known to get this one wrong, if it does.
    known_miss: Option<String>,
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(root().join("tests/data/planner_corpus.jsonl")).expect("corpus file");
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("line {}: {e}", i + 1));
            let expected = match (v.get("ops"), v.get("error")) {
                (Some(ops), None) => {
                    Ok(serde_json::from_value(ops.clone()).unwrap_or_else(|e| panic!("line {}: {e}", i + 1)))
                }
                (None, Some(e)) => Err(e.as_str().expect("error is a string").to_string()),
                _ => panic!("line {}: needs exactly one of ops / error", i + 1),
            };
            Case {
                line: i + 1,
                scene: v["scene"].as_str().expect("scene").to_string(),
                command: v["command"].as_str().expect("command").to_string(),
                expected,
                known_miss: v.get("known_miss").and_then(|k| k.as_str()).map(str::to_string),
            }
        })
        .collect()
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

fn same_op(a: &EditOp, b: &EditOp) -> bool {
    use EditOp::*;
    match (a, b) {
        (
            Translate { target: t1, direction: d1, distance: x1 },
            Translate { target: t2, direction: d2, distance: x2 },
        ) => t1 == t2 && d1 == d2 && close(*x1, *x2, DIST_TOL),
        (Rotate { target: t1, angle: a1 }, Rotate { target: t2, angle: a2 }) => t1 == t2 && close(*a1, *a2, ANGLE_TOL),
        (Scale { target: t1, factor: f1 }, Scale { target: t2, factor: f2 }) => t1 == t2 && close(*f1, *f2, FACTOR_TOL),
        _ => a == b,
    }
}

fn same_ops(a: &[EditOp], b: &[EditOp]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same_op(x, y))
}

#[test]
fn corpus_accuracy() {
    let scenes = scenes();
    let cases = cases();
    assert!(cases.len() >= 300, "the corpus has only {} commands", cases.len());
    let planner = RulesPlanner::new();
    // kind → (correct, total)
    let mut per_kind: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut correct = 0;
    let mut failures = Vec::new();
    let (mut known, mut fixed) = (Vec::new(), Vec::new());
    let mut silent_guesses = Vec::new();
    for c in &cases {
        let scene = scenes.get(&c.scene).unwrap_or_else(|| panic!("line {}: unknown scene {}", c.line, c.scene));
        let got = planner.plan(scene, &c.command);
        if let Ok(plan) = &got {
            assert!(
                check_ops(scene, &plan.ops).is_ok(),
                "line {}: the planner returned ops that do not validate",
                c.line
            );
        }
        let ok = match (&c.expected, &got) {
            (Ok(want), Ok(plan)) => same_ops(want, &plan.ops),
            (Err(kind), Err(e)) => e.kind() == kind,
            _ => false,
        };
        if matches!(&c.expected, Err(k) if k == "ambiguous") && got.is_ok() {
            silent_guesses.push(format!("line {}: {:?} → {:?}", c.line, c.command, got));
        }
        let kinds: Vec<String> = match &c.expected {
            Ok(ops) if ops.is_empty() => vec!["no-op".into()],
            Ok(ops) => {
                let mut k: Vec<String> = ops.iter().map(|o| o.kind().name().to_string()).collect();
                k.sort();
                k.dedup();
                if ops.len() > 1 {
                    k.push("(multi-op)".into());
                }
                k
            }
            Err(e) => vec![format!("error: {e}")],
        };
        for k in kinds {
            let e = per_kind.entry(k).or_default();
            e.1 += 1;
            if ok {
                e.0 += 1;
            }
        }
        if ok {
            correct += 1;
            if let Some(why) = &c.known_miss {
                fixed.push(format!("line {} {:?} (was: {why})", c.line, c.command));
            }
        } else {
            let got_s = match &got {
                Ok(p) => serde_json::to_string(&p.ops).unwrap_or_default(),
                Err(e) => format!("error {}: {e}", e.kind()),
            };
            let want_s = match &c.expected {
                Ok(ops) => serde_json::to_string(ops).unwrap_or_default(),
                Err(k) => format!("error {k}"),
            };
            let line = format!("line {} [{}] {:?}\n    want {want_s}\n    got  {got_s}", c.line, c.scene, c.command);
            match &c.known_miss {
                Some(why) => known.push(format!("{line}\n    known miss: {why}")),
                None => failures.push(line),
            }
        }
    }
    println!("planner corpus: {} commands over {} rooms", cases.len(), scenes.len());
    for (k, (ok, n)) in &per_kind {
        println!("  {k:<22} {ok:>4}/{n:<4} {:6.1}%", 100.0 * *ok as f64 / *n as f64);
    }
    let overall = correct as f64 / cases.len() as f64;
    println!("  {:<22} {correct:>4}/{:<4} {:6.1}%", "overall", cases.len(), 100.0 * overall);
    for k in &known {
        println!("KNOWN MISS {k}");
    }
    assert!(silent_guesses.is_empty(), "ambiguous mentions resolved silently:\n{}", silent_guesses.join("\n"));
    assert!(failures.is_empty(), "{} of {} commands planned wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
    assert!(fixed.is_empty(), "known misses now planned right; drop their known_miss mark:\n{}", fixed.join("\n"));
}

/// Defaults are announced in the notes, never applied silently.
#[test]
fn defaults_are_noted() {
    let scenes = scenes();
    let bedroom = &scenes["bedroom"];
    let p = RulesPlanner::new();
    for (cmd, needle) in [
        ("move the bed left", "default step"),
        ("rotate the chair", "default"),
        ("make the desk bigger", "1.2"),
        ("make the desk smaller", "0.8"),
        ("add a cabinet", "no place given"),
        ("add a nightstand next to the bed", "more free space"),
        ("move the desk left 40", "centimetres"),
    ] {
        let plan = p.plan(bedroom, cmd).unwrap_or_else(|e| panic!("{cmd}: {e}"));
        assert!(plan.notes.iter().any(|n| n.contains(needle)), "{cmd}: notes {:?} lack {needle:?}", plan.notes);
    }
    let plan = p.plan(bedroom, "move the bed 30 cm left").unwrap();
    assert!(plan.notes.is_empty(), "{:?}", plan.notes);
}

/// Error messages name the candidates so the designer can pick one.
#[test]
fn ambiguity_lists_candidates() {
    let scenes = scenes();
    let p = RulesPlanner::new();
    match p.plan(&scenes["bedroom"], "remove the nightstand") {
        Err(editroom::planner::PlanError::Ambiguous { candidates, .. }) => {
            assert_eq!(candidates, ["nightstand-1", "nightstand-2"]);
        }
        other => panic!("{other:?}"),
    }
    let e = p.plan(&scenes["dining_room"], "rotate the chair 30 degrees").unwrap_err();
    let msg = e.to_string();
    for id in ["dining_chair-1", "dining_chair-6"] {
        assert!(msg.contains(id), "{msg}");
    }
    assert_eq!(e.exit_code(), 2);
    let e = p.plan(&scenes["living_room"], "remove the orange armchair").unwrap_err();
    assert_eq!(e.kind(), "not_found");
    assert!(e.to_string().contains("armchair-1"), "{e}");
}

/// Any input, however odd, gives a plan or an error, never a panic.
#[test]
fn never_panics_on_odd_input() {
    let scenes = scenes();
    let p = RulesPlanner::new();
    let mut inputs: Vec<String> = vec![
        String::new(),
        " ".into(),
        "\0\0\0".into(),
        "move".into(),
        "move the".into(),
        "move the bed by".into(),
        "rotate -".into(),
        "½½½ ¼ °°° %% '' \"\"".into(),
        "move the bed 1e40 m left".into(),
        "move the bed 0.0000001 m left".into(),
        "rotate the chair nan degrees".into(),
        "scale the bed by 0".into(),
        "add a a a a a".into(),
        "remove it it it them both".into(),
        "move the chair to the left of the left of the left of".into(),
        "移动床 向左 30厘米".into(),
        "ДВИГАЙ кровать".into(),
        "🛏️🛏️🛏️ → ← ↑".into(),
        "move the bed left ".repeat(100),
        "x".repeat(5000),
        "and and and then then , , ; ; .".into(),
        "double_bed-1 double_bed-1-1 -1-1-1".into(),
        "add a nightstand on each side of each side of the bed".into(),
        "replace with with with".into(),
        format!("remove the chair{}", " left of the chair".repeat(40)),
        format!("add a chair{}", " next to the chair behind the table".repeat(30)),
        "turn into into".into(),
    ];
    // A cheap deterministic fuzz over the planner's own vocabulary and punctuation.
    let vocab = [
        "move",
        "the",
        "bed",
        "left",
        "30",
        "cm",
        "and",
        "then",
        "rotate",
        "it",
        "90",
        "°",
        "add",
        "a",
        "nightstand",
        "next",
        "to",
        "of",
        "remove",
        "chair",
        "bigger",
        "twice",
        "as",
        "big",
        ",",
        "half",
        "metre",
        "swap",
        "for",
        "one",
        "on",
        "its",
        "right",
        "-",
        "½",
        "table",
        "both",
        "all",
        "with",
        "face",
        "toward",
        "wall",
        "%",
    ];
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..2000 {
        let mut s = String::new();
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let n = (x % 14) as usize;
        for _ in 0..n {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            s.push_str(vocab[(x % vocab.len() as u64) as usize]);
            s.push(if x.is_multiple_of(5) { '-' } else { ' ' });
        }
        inputs.push(s);
    }
    for scene in scenes.values() {
        for input in &inputs {
            let t = std::time::Instant::now();
            if let Ok(plan) = p.plan(scene, input) {
                assert!(check_ops(scene, &plan.ops).is_ok(), "{input:?}");
            }
            // Generous for a debug build on a busy machine; release is ~100 µs.
            assert!(t.elapsed() < std::time::Duration::from_millis(500), "{input:?} took {:?}", t.elapsed());
        }
    }
}

/// Doors and windows change nothing for commands that do not name them: every corpus command
/// without "door" or "window" in it plans the same ops (or the same kind of error) in each demo
/// room with and without openings (docs/FORMATS.md, "Openings"; a room that has none gets a door
/// in its left wall and a window in its right wall for the comparison).
#[test]
fn openings_change_nothing_for_commands_that_do_not_name_them() {
    use editroom::scene::{Opening, OpeningKind};
    let planner = RulesPlanner::new();
    let mut compared = 0;
    for (name, mut with) in scenes() {
        if with.room.openings.is_empty() {
            let side = with.room.size[2];
            let op = |id: &str, kind, wall, sill| Opening {
                id: id.into(),
                kind,
                wall,
                offset: side / 2.0,
                width: 0.8,
                height: 1.2,
                sill,
                swing: None,
                hinge: None,
            };
            with.room.openings = vec![op("door-1", OpeningKind::Door, 3, 0.0), op("window-1", OpeningKind::Window, 1, 0.9)];
        }
        let mut without = with.clone();
        without.room.openings.clear();
        for c in cases().iter().filter(|c| c.scene == name) {
            let lower = c.command.to_lowercase();
            if lower.contains("door") || lower.contains("window") {
                continue;
            }
            let (a, b) = (planner.plan(&with, &c.command), planner.plan(&without, &c.command));
            match (&a, &b) {
                (Ok(x), Ok(y)) => assert_eq!(x.ops, y.ops, "line {}: {:?}", c.line, c.command),
                (Err(x), Err(y)) => assert_eq!(x.kind(), y.kind(), "line {}: {:?}", c.line, c.command),
                _ => panic!("line {}: {:?}: {a:?} with openings, {b:?} without", c.line, c.command),
            }
            compared += 1;
        }
    }
    assert!(compared >= 500, "only {compared} commands compared");
}
