//! The editor judged as a designer judges an edit, with the shipped models: numbers honoured
//! where the exact result is free, adds in the requested relation at a real size, replacements
//! on the old spot, conflicts resolved and reported (never silently), exit 3 when nothing is
//! free. On the bundled rooms and on the hand-made rooms of `tests/data/rooms` (not from our
//! generator).

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::geometry;

use editroom::eval::metrics::changed_object;
use editroom::eval::splits;
use editroom::model::bundle::{models_dir, Models};
use editroom::model::editor::EditOptions;
use editroom::ops::{EditOp, OpKind};
use editroom::scene::{Category, RoomType, Scene};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bundled(room: &str) -> Scene {
    editroom::scene::load(&root().join(format!("assets/scenes/{room}.room.json"))).unwrap()
}

fn edit(models: &mut Models, scene: &Scene, op: &EditOp) -> editroom::model::editor::EditOutcome {
    let editor = models.editor(scene.room.room_type).unwrap();
    editor.edit(scene, op, &EditOptions { seed: 3, ..Default::default() }, &mut |_| {}).unwrap()
}

#[test]
fn numeric_ops_on_hand_made_rooms_are_within_tolerance() {
    let mut models = Models::load(&models_dir()).unwrap();
    let mut n = 0;
    for room in RoomType::ALL {
        let pairs = splits::handmade(&root().join("tests/data/rooms"), room, 11).unwrap();
        // Every third op (a dozen per room type) keeps the test short in debug builds.
        for p in pairs.iter().filter(|p| matches!(p.op.kind(), OpKind::Translate | OpKind::Rotate | OpKind::Scale)).step_by(3).take(12) {
            let out = edit(&mut models, &p.source, &p.op);
            // The expected box from the op's definition, not from the code's own `ops::apply`.
            let want = geometry::expected_box(&p.source, &p.op).unwrap();
            let got = changed_object(&p.source, &p.op, &out.scene).unwrap();
            assert!(geometry::alike(got, &want), "{}: {:?}\nwant {want:?}\ngot  {got:?}", p.id, p.op);
            assert!(geometry::stands_free(&out.scene, got), "{}: {} collides or is outside", p.id, got.id);
            assert!(out.valid && out.report.feasible && out.report.obstacles.is_empty(), "{}: {}", p.id, out.report.message);
            for o in p.source.objects.iter().filter(|o| o.id != want.id) {
                assert_eq!(out.scene.get(&o.id), Some(o), "{}: {} moved", p.id, o.id);
            }
            n += 1;
        }
    }
    assert!(n >= 24, "only {n} numeric ops");
}

#[test]
fn adds_on_hand_made_rooms_hold_their_relation_at_a_real_size() {
    let mut models = Models::load(&models_dir()).unwrap();
    let (mut n, mut held) = (0, 0);
    for room in RoomType::ALL {
        for p in splits::handmade(&root().join("tests/data/rooms"), room, 11).unwrap().iter().filter(|p| p.op.kind() == OpKind::Add) {
            let EditOp::Add { category, relation, reference, description, .. } = &p.op else { unreachable!() };
            let out = edit(&mut models, &p.source, &p.op);
            let new = changed_object(&p.source, &p.op, &out.scene).unwrap();
            assert_eq!(new.category, *category);
            assert!(editroom::data::sizes::plausible_size(new.category, new.size), "{}: {:?}", p.id, new.size);
            assert_eq!(&new.description, description);
            assert!(geometry::stands_free(&out.scene, new), "{}: the new {} collides or is outside", p.id, new.id);
            // Every add passes the judge: nothing blocked, every piece still reachable.
            assert!(out.valid && editroom::layout::judge(&out.scene).is_usable() || !editroom::layout::judge(&p.source).is_usable(), "{}: {}", p.id, out.report.message);
            n += 1;
            if geometry::relation(new, out.scene.get(reference).unwrap()) == Some(relation.name()) {
                held += 1;
            } else {
                // Only where no free spot that keeps every way open meets it, and then said so.
                assert!(out.report.message.contains("no free spot is"), "{}: relation missed silently: {}", p.id, out.report.message);
            }
        }
    }
    assert!(n >= 16, "only {n} adds");
    assert!(held as f64 >= 0.85 * n as f64, "relation held for {held} of {n} adds");
}

fn median(mut v: Vec<f32>) -> f32 {
    v.sort_by(f32::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f32::NAN)
}

/// The models' own share of an add, apart from the geometric safety net: how far the net moves
/// the (guided) sample on the hand-made rooms of every type, and that the guidance shortens
/// it. A worse model or a weaker guidance fails here even when the net still places every
/// piece well.
#[test]
fn guided_samples_need_little_fixing_and_less_than_unguided_ones() {
    let mut models = Models::load(&models_dir()).unwrap();
    for room in RoomType::ALL {
        let pairs = splits::handmade(&root().join("tests/data/rooms"), room, 11).unwrap();
        let adds: Vec<_> = pairs.iter().filter(|p| p.op.kind() == OpKind::Add).collect();
        let moved = |models: &mut Models, guide: bool| -> Vec<f32> {
            let editor = models.editor(room).unwrap();
            let opts = EditOptions { seed: 3, constraint_guidance: guide, ..Default::default() };
            let outs: Vec<_> = adds.iter().map(|p| editor.edit(&p.source, &p.op, &opts, &mut |_| {}).unwrap()).collect();
            // The timeline marks the guided steps, and only when guided.
            assert_eq!(outs.iter().any(|o| o.trace.iter().any(|t| t.guided)), guide);
            outs.iter().filter_map(|o| o.report.moved_from_proposal).collect()
        };
        let (guided, unguided) = (moved(&mut models, true), moved(&mut models, false));
        assert!(guided.len() >= 8 && guided.len() == unguided.len(), "{room:?}: {} / {} adds with a proposal", guided.len(), unguided.len());
        let (g, u) = (median(guided), median(unguided));
        eprintln!("{room:?}: median moved from the proposal over {} adds: guided {g:.3} m, unguided {u:.3} m", adds.len());
        // The issue's target: a median of 0.15 m at most.
        assert!(g <= 0.15 && g < 0.5 * u, "{room:?}: median moved from the proposal: guided {g:.3} m, unguided {u:.3} m");
    }
}

/// A replacement on the hand-made rooms: every second piece of each room swapped for another
/// real piece of its class (a different size most times). What is written passes
/// `editroom check --strict`: no collision, nothing outside, no door blocked, every piece
/// reachable; where no spot does, the editor refuses and says so.
#[test]
fn replaces_on_hand_made_rooms_pass_check_strict() {
    let mut models = Models::load(&models_dir()).unwrap();
    let db = editroom::data::FurnitureDb::embedded().unwrap();
    let (mut written, mut refused) = (0, Vec::new());
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("tests/data/rooms")).unwrap().map(|e| e.unwrap().path()).filter(|p| p.to_string_lossy().ends_with(".room.json")).collect();
    files.sort();
    for path in files {
        let scene = editroom::scene::load(&path).unwrap();
        assert!(editroom::report::SceneSummary::of(&scene).is_usable(), "{}: the hand-made room itself", path.display());
        let editor = models.editor(scene.room.room_type).unwrap();
        for (k, o) in scene.objects.iter().enumerate().step_by(2) {
            let items = db.get(o.category);
            let Some(item) = items.get((7 * k + 3) % items.len().max(1)) else { continue };
            let op = EditOp::Replace { target: o.id.clone(), category: o.category, description: item.description.clone() };
            let out = editor.edit(&scene, &op, &EditOptions { seed: 3, ..Default::default() }, &mut |_| {}).unwrap();
            if !out.valid {
                refused.push(format!("{} {}: {}", path.display(), o.id, out.report.message));
                continue;
            }
            let summary = editroom::report::SceneSummary::of(&out.scene);
            assert!(summary.is_usable(), "{} {}: {:?} {:?} {:?} {:?}", path.display(), o.id, summary.collisions, summary.outside, summary.blocked, summary.unreachable);
            written += 1;
        }
    }
    eprintln!("{written} replaces written, {} refused: {refused:?}", refused.len());
    // Refused: only pieces far larger than the one they replace (a 4.1 m bookshelf for a 1.2 m
    // one, a 2.5 × 2.4 m kids bed in a 3.2 × 3.0 m room), and then with the reason.
    assert!(written >= 15 && refused.iter().all(|r| r.contains("no free result found: ")), "{written} written; refused: {refused:?}");
}

#[test]
fn the_issue_examples() {
    let mut models = Models::load(&models_dir()).unwrap();
    // "scale the coffee table by 1.3": ×1.3 on all three extents.
    let living = bundled("living_room");
    let table = living.objects.iter().find(|o| o.category == Category::CoffeeTable).unwrap().clone();
    let out = edit(&mut models, &living, &EditOp::Scale { target: table.id.clone(), factor: 1.3 });
    let got = out.scene.get(&table.id).unwrap();
    assert!(out.report.obstacles.is_empty() && out.valid, "{}", out.report.message);
    for k in 0..3 {
        let f = got.size[k] / table.size[k];
        assert!((f - 1.3).abs() <= 0.026, "extent {k}: ×{f}");
    }
    // "add a small round wooden stool in front of the armchair" (living room).
    let arm = living.objects.iter().find(|o| o.category == Category::Armchair).unwrap().id.clone();
    for (scene, relation, reference) in [
        (&living, editroom::scene::graph::Relation::InFrontOf, arm),
        (&bundled("dining_room"), editroom::scene::graph::Relation::CloselyLeftOf, "console_table-1".to_string()),
    ] {
        let op = EditOp::Add { frame: Default::default(), category: Category::Stool, description: "a small round wooden stool".into(), relation, reference: reference.clone() };
        let out = edit(&mut models, scene, &op);
        let stool = changed_object(scene, &op, &out.scene).unwrap();
        let s = editroom::data::sizes::sizes_of(Category::Stool).unwrap();
        assert!(stool.size[0] <= s.p95[0] && stool.size[1] <= s.p95[1], "a real stool, not {:?}", stool.size);
        assert!(out.valid, "{}", out.report.message);
        assert_eq!(geometry::relation(stool, out.scene.get(&reference).unwrap()), Some(relation.name()), "{:?} {reference}", stool.position);
        assert!(geometry::stands_free(&out.scene, stool), "the stool collides or is outside: {stool:?}");
    }
    // A replacement keeps the spot and takes the real size of the described piece.
    let bedroom = bundled("bedroom");
    let old = bedroom.get("desk-1").unwrap().clone();
    let op = EditOp::Replace { target: "desk-1".into(), category: Category::Desk, description: String::new() };
    let out = edit(&mut models, &bedroom, &op);
    let new = out.scene.get("desk-1").unwrap();
    assert!(out.valid, "{}", out.report.message);
    assert_eq!(new.yaw, old.yaw);
    let real = editroom::data::FurnitureDb::embedded().unwrap().get(Category::Desk).iter().any(|it| it.size_m == new.size && it.description == new.description);
    assert!(real, "a real desk's size and description: {new:?}");
    let moved = ((new.position[0] - old.position[0]).powi(2) + (new.position[2] - old.position[2]).powi(2)).sqrt();
    // It stands free, no farther from the old spot than the nearest free spot this test finds
    // itself (a 2 cm grid around the old spot; 0 when the old spot is free).
    let mut without = bedroom.clone();
    without.objects.retain(|x| x.id != "desk-1");
    assert!(geometry::stands_free(&without, new), "{new:?}");
    let mut at_old = new.clone();
    at_old.position = [old.position[0], new.size[1] / 2.0, old.position[2]];
    let nearest = geometry::nearest_free_distance(&without, &at_old, 3.0).expect("a free spot within 3 m");
    assert!(if nearest == 0.0 { moved < 1e-6 } else { moved <= nearest + 0.03 }, "moved {moved} m; a free spot is {nearest} m away");
}

fn editroom(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_editroom")).args(args).output().unwrap()
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn a_blocked_move_stops_short_names_the_obstacle_and_an_impossible_one_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    let scene = root().join("assets/scenes/bedroom.room.json");
    let (out, report) = (dir.path().join("out.room.json"), dir.path().join("report.json"));
    let run = |command: &str, extra: &[&str]| {
        let mut args = vec!["edit", "--scene", scene.to_str().unwrap(), "--command", command, "--out", out.to_str().unwrap(), "--report", report.to_str().unwrap()];
        args.extend_from_slice(extra);
        editroom(&args)
    };
    // The stool stands 0.15 m left of where the TV stand's left end can go.
    let o = run("move the TV stand 0.4 m left", &[]);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("stool-1") && stderr.contains("short"), "{stderr}");
    let r = read_json(&report);
    let op = &r["ops"][0];
    assert_eq!(r["feasible"], true);
    assert_eq!(op["obstacles"], serde_json::json!(["stool-1"]));
    let short = op["shortfall"].as_f64().unwrap();
    assert!((short - 0.15).abs() <= 0.03, "shortfall {short}");
    assert!(op["candidates"].as_array().unwrap().iter().any(|c| c["accepted"] == true));
    assert_eq!(op["requested"]["op"], "translate");
    let x = op["achieved"]["position"][0].as_f64().unwrap();
    assert!((-0.27..=-0.2).contains(&x), "achieved x {x}");
    let edited = editroom::scene::load(&out).unwrap();
    assert!(editroom::scene::collision::collisions(&edited).is_empty() && editroom::scene::collision::out_of_room(&edited).is_empty());

    // The nightstand already touches the back wall: nothing of "1 m back" is free.
    std::fs::remove_file(&out).unwrap();
    let o = run("move the left nightstand 1 m back", &[]);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.exists(), "nothing written on exit 3");
    let r = read_json(&report);
    assert_eq!(r["feasible"], false);
    assert!(r["ops"][0]["obstacles"].as_array().unwrap().contains(&serde_json::json!("wall")));
    let o = run("move the left nightstand 1 m back", &["--allow-collisions"]);
    assert!(o.status.success() && out.exists(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The oracle itself, on boxes placed by hand (docs/FORMATS.md's rules): touching is not
/// colliding, 2 mm of overlap is; a box turned 45° reaches further; the relation's sides and
/// "closely" band.
#[test]
fn the_independent_geometry_follows_the_documented_rules() {
    use editroom::scene::Object;
    let boxed = |id: &str, x: f32, z: f32, yaw: f32| Object { id: id.into(), category: Category::Cabinet, description: String::new(), asset: None, position: [x, 0.5, z], size: [1.0, 1.0, 1.0], yaw };
    let a = boxed("a", 0.0, 0.0, 0.0);
    assert!(!geometry::collide(&a, &boxed("b", 1.0, 0.0, 0.0)), "touching");
    assert!(geometry::collide(&a, &boxed("b", 0.998, 0.0, 0.0)), "2 mm of overlap");
    // Turned 45°, a unit box reaches √2/2 ≈ 0.707 m from its centre along x.
    assert!(geometry::collide(&a, &boxed("b", 1.15, 0.0, 45.0)) && !geometry::collide(&a, &boxed("b", 1.25, 0.0, 45.0)));
    assert_eq!(geometry::relation(&boxed("b", -1.5, 0.0, 0.0), &a), Some("left of"));
    assert_eq!(geometry::relation(&boxed("b", -0.9, 0.3, 0.0), &a), Some("closely left of"));
    assert_eq!(geometry::relation(&boxed("b", 0.0, 2.0, 0.0), &a), Some("in front of"));
    assert_eq!(geometry::relation(&boxed("b", 0.0, -3.5, 0.0), &a), None);
    let turned = geometry::expected_box(&Scene { objects: vec![a.clone()], ..bundled("bedroom") }, &EditOp::Rotate { target: "a".into(), angle: 90.0 }).unwrap();
    assert!(geometry::alike(&turned, &Object { yaw: -270.0, ..a.clone() }) && !geometry::alike(&turned, &a));
}
