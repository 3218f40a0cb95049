//! `editroom bench edit`: wall time per denoising step and per single-op edit for each room
//! type's shipped models on its demo room, and the models' FLOPs per step.

use std::fmt::Write as _;
use std::time::Instant;

use super::bundle::Models;
use super::editor::{EditOptions, EditProgress};
use crate::ops::{Direction, EditOp};
use crate::scene::{collision, RoomType, Scene};

#[derive(Debug, Clone)]
pub struct EditBench {
    pub room: RoomType,
    pub objects: usize,
    pub runs: usize,
    /// Medians, milliseconds.
    pub graph_step_ms: f64,
    pub layout_step_ms: f64,
    pub edit_ms: f64,
    pub graph_steps: usize,
    pub layout_steps: usize,
    /// Per sampling step of one candidate, all guidance passes included.
    pub graph_gflops: f64,
    pub layout_gflops: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}

/// The object the benchmark edits: the first of a unique category that can move 0.3 m some way
/// clear of everything (a move into a neighbour would time the all-candidates-fail case, not a
/// typical edit), with that way.
fn subject(scene: &Scene) -> candle_core::Result<(&crate::scene::Object, Direction)> {
    scene
        .objects
        .iter()
        .filter(|o| scene.count(o.category) == 1)
        .find_map(|o| Direction::ALL.into_iter().find(|&d| free_result(scene, &EditOp::Translate { target: o.id.clone(), direction: d, distance: 0.3 })).map(|d| (o, d)))
        .ok_or_else(|| candle_core::Error::Msg("the demo room has no object of a unique category that can move 0.3 m".into()))
}

/// Whether `op`'s exact result collides with nothing and stays in the room.
fn free_result(scene: &Scene, op: &EditOp) -> bool {
    let Some(id) = op.target() else { return false };
    crate::ops::apply(scene, op, None).is_ok_and(|r| {
        let i = r.scene.index_of(id).expect("edited object");
        collision::colliders_of(&r.scene, i).is_empty() && collision::out_of_room(&r.scene).is_empty()
    })
}

/// The add every room's benchmark samples: a stool next to the subject.
fn bench_add(subject: &crate::scene::Object) -> EditOp {
    EditOp::Add {
        frame: Default::default(),
        category: crate::scene::Category::Stool,
        description: String::new(),
        relation: crate::scene::graph::Relation::LeftOf,
        reference: subject.id.clone(),
    }
}

/// Times `runs` single adds after one warm-up (an add samples both diffusions; a free move
/// is exact and samples nothing, see [`bench_commands`]), with the time of every step.
pub fn bench_room(models: &mut Models, room: RoomType, scene: &Scene, opts: &EditOptions, runs: usize) -> candle_core::Result<EditBench> {
    let editor = models.editor(room)?;
    let op = bench_add(subject(scene)?.0);
    let (mut graph_steps, mut layout_steps, mut edits) = (Vec::new(), Vec::new(), Vec::new());
    let (mut ng, mut nl) = (0, 0);
    for run in 0..=runs {
        let mut last = Instant::now();
        let start = last;
        let mut on_step = |p: EditProgress| {
            let dt = last.elapsed().as_secs_f64() * 1e3;
            last = Instant::now();
            if run > 0 && p.report.step > 1 {
                if p.stage == "graph" { graph_steps.push(dt) } else { layout_steps.push(dt) }
            }
            if p.stage == "graph" { ng = p.report.total } else { nl = p.report.total }
        };
        editor.edit(scene, &op, &EditOptions { seed: run as u64, ..opts.clone() }, &mut on_step)?;
        if run > 0 {
            edits.push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    let gcfg = editor.graph_model().config();
    let lcfg = editor.layout_model().config();
    // Per step of the first round: one candidate (see `RoomEditor::edit`).
    let c = 1.0;
    // Source and target slots: the scene's objects and one free slot (see `RoomEditor::edit`).
    let nodes = 2 * (scene.objects.len() + 1).min(gcfg.max_nodes);
    let text = 24; // a typical template command's length in tokens
    // Graph: three guidance passes (unconditional, source only, full); layout: two.
    let graph_gflops = 3.0 * c * gcfg.trunk_dims(true).flops(nodes, text) / 1e9;
    let layout_gflops = 2.0 * c * lcfg.trunk_dims(false).flops(nodes, text) / 1e9;
    Ok(EditBench {
        room,
        objects: scene.objects.len(),
        runs,
        graph_step_ms: median(graph_steps),
        layout_step_ms: median(layout_steps),
        edit_ms: median(edits),
        graph_steps: ng,
        layout_steps: nl,
        graph_gflops,
        layout_gflops,
    })
}

pub fn render_table(rows: &[EditBench], candidates: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "single add (a stool left of the room's first unique piece, both diffusions; up to {candidates} candidates, one first), medians; GFLOP per step of one candidate:");
    let _ = writeln!(s, "| room | objects | runs | graph step ms | layout step ms | steps (graph/layout) | edit ms | graph GFLOP/step | layout GFLOP/step |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {:.2} | {}/{} | {:.1} | {:.3} | {:.3} |",
            r.room, r.objects, r.runs, r.graph_step_ms, r.layout_step_ms, r.graph_steps, r.layout_steps, r.edit_ms, r.graph_gflops, r.layout_gflops
        );
    }
    s
}

/// One kind of edit timed on a room: its median wall time over the runs.
#[derive(Debug, Clone)]
pub struct CommandBench {
    pub room: RoomType,
    pub edit: &'static str,
    pub ops: usize,
    pub runs: usize,
    /// With one and with two workers for the guidance passes (`model::parallel`).
    pub median_ms: [f64; 2],
}

/// The edits a designer waits for, each as the command line runs it (`Models::edit_all`):
/// a free move (exact, no sampling), an add with and without the constraint guidance, a
/// replace, and five free numeric ops at once. Medians of `runs` after one warm-up.
pub fn bench_commands(models: &mut Models, room: RoomType, scene: &Scene, opts: &EditOptions, runs: usize) -> candle_core::Result<Vec<CommandBench>> {
    let (o, d) = subject(scene)?;
    let unguided = EditOptions { constraint_guidance: false, ..opts.clone() };
    let replace = EditOp::Replace { target: o.id.clone(), category: o.category, description: String::new() };
    let cases: Vec<(&'static str, Vec<EditOp>, &EditOptions)> = vec![
        ("free move", vec![EditOp::Translate { target: o.id.clone(), direction: d, distance: 0.3 }], opts),
        ("add", vec![bench_add(o)], opts),
        ("add, unguided", vec![bench_add(o)], &unguided),
        ("replace", vec![replace], opts),
        ("five numeric ops", five_free_ops(scene), opts),
    ];
    let before = super::parallel::workers();
    let mut out = Vec::new();
    for (edit, ops, opts) in cases {
        // One and two workers interleaved, run by run, so both see the same machine.
        let mut times = [Vec::new(), Vec::new()];
        for run in 0..=runs {
            for (w, t) in times.iter_mut().enumerate() {
                super::parallel::set_workers(w + 1);
                let start = Instant::now();
                models.edit_all(scene, &ops, &EditOptions { seed: run as u64, ..opts.clone() }, &mut |_| {})?;
                if run > 0 {
                    t.push(start.elapsed().as_secs_f64() * 1e3);
                }
            }
        }
        let [one, two] = times;
        out.push(CommandBench { room, edit, ops: ops.len(), runs, median_ms: [median(one), median(two)] });
    }
    super::parallel::set_workers(before);
    Ok(out)
}

/// Five free numeric ops on different pieces (a 10 cm move, a turn or a 5 % scale, whichever
/// is free first), as "move the bed 10 cm left, turn the chair 90°, …" plans.
fn five_free_ops(scene: &Scene) -> Vec<EditOp> {
    let mut current = scene.clone();
    let mut ops = Vec::new();
    for o in &scene.objects {
        let t = o.id.clone();
        let tries = Direction::ALL
            .into_iter()
            .map(|d| EditOp::Translate { target: t.clone(), direction: d, distance: 0.1 })
            .chain([EditOp::Rotate { target: t.clone(), angle: 90.0 }, EditOp::Scale { target: t.clone(), factor: 0.95 }]);
        if let Some(op) = tries.into_iter().find(|op| free_result(&current, op)) {
            current = crate::ops::apply(&current, &op, None).expect("free").scene;
            ops.push(op);
        }
        if ops.len() == 5 {
            break;
        }
    }
    ops
}

pub fn render_commands(rows: &[CommandBench]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "edits as the command line runs them (plan given, models loaded), median ms with 1 and 2 workers for the guidance passes:");
    let _ = writeln!(s, "| room | edit | ops | runs | 1 worker ms | 2 workers ms |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(s, "| {} | {} | {} | {} | {:.1} | {:.1} |", r.room, r.edit, r.ops, r.runs, r.median_ms[0], r.median_ms[1]);
    }
    s
}
