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

/// Times `runs` single-op edits after one warm-up: planning "move the X 0.3 m to the D" with the
/// rules planner, then both diffusions. X and D: the first object of a unique category and
/// direction for which the exact move is valid (a move into a neighbour would time the
/// all-candidates-fail case, not a typical edit).
pub fn bench_room(models: &mut Models, room: RoomType, scene: &Scene, opts: &EditOptions, runs: usize) -> candle_core::Result<EditBench> {
    let editor = models.editor(room)?;
    let valid = |o: &crate::scene::Object, d: Direction| {
        let op = EditOp::Translate { target: o.id.clone(), direction: d, distance: 0.3 };
        crate::ops::apply(scene, &op, None).is_ok_and(|r| {
            let i = r.scene.index_of(&o.id).expect("moved object");
            collision::colliders_of(&r.scene, i).is_empty() && collision::out_of_room(&r.scene).is_empty()
        })
    };
    let (unique, direction) = scene
        .objects
        .iter()
        .filter(|o| scene.count(o.category) == 1)
        .find_map(|o| Direction::ALL.into_iter().find(|&d| valid(o, d)).map(|d| (o, d)))
        .ok_or_else(|| candle_core::Error::Msg("the demo room has no object of a unique category that can move 0.3 m".into()))?;
    let command = format!("move the {} 0.3 m to the {}", unique.category.label(), direction.name());
    let planner = crate::planner::RulesPlanner::new();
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
        let plan = crate::planner::Planner::plan(&planner, scene, &command).map_err(|e| candle_core::Error::Msg(format!("{command:?}: {e}")))?;
        let op = plan.ops.first().ok_or_else(|| candle_core::Error::Msg(format!("{command:?} planned no op")))?;
        editor.edit(scene, op, &EditOptions { seed: run as u64, ..opts.clone() }, &mut on_step)?;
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
    let _ = writeln!(s, "single-op edit (rules plan of a translate + both diffusions; up to {candidates} candidates, one first), medians; GFLOP per step of one candidate:");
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
