//! The scene editor pipeline (docs/ARCHITECTURE.md, "The edit pipeline"): one atomic op → the
//! paper's template command and the explicit op features → target graph diffusion → target layout
//! diffusion → a new scene, with retrieval of descriptions for new or replaced objects and a report
//! after every denoising step.
//!
//! Two modes. `Regenerate` is the paper's: every target box is denoised from noise (untouched
//! nodes keep their class, codes and relations, so an object never turns into another).
//! `Preserve` (the app's default) holds what the op does not touch: untouched objects keep
//! their boxes exactly too. In both, the op's own contract is held (`model::placement`): a
//! numeric op whose exact result is free is pinned there; one in conflict samples the box
//! dimensions it changes beside geometric alternatives, and the free one closest to the request
//! wins; an added or replacing object has the real size of the piece matching its description,
//! and an add stands where the relation holds. Every op ends in a conflict report.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use candle_core::{Device, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::command_encoder::CommandTokenizer;
use super::condition::{condition_from_parts, node_flags, op_vector_for};
use super::encode::{op_target_slots, slot_anchors, slot_boxes, slot_graph, untouched_slots};
use super::graph_diffusion::{GraphDiffusion, GraphMode, GraphSampleOptions, GraphTensors, SlotGraph};
use super::layout_diffusion::{boxes_tensor, BoxNormalizer, LayoutDiffusion, LayoutMeta, LayoutMode, LayoutSampleOptions, LayoutSamplerKind, BOX_DIM};
use super::object_codes::ObjectCodes;
use super::placement::{choose, Candidate, Pin, Plan};
use super::{Condition, StepReport};
use crate::ops::conflict::OpReport;
use crate::ops::{template, wrap_degrees, Direction, EditOp, OpKind};
use crate::scene::{Object, Scene};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum EditMode {
    /// Hold what the op does not touch (untouched objects come out bit-identical).
    #[default]
    Preserve,
    /// The paper: denoise the whole target layout from noise.
    Regenerate,
}

impl EditMode {
    pub fn name(self) -> &'static str {
        match self {
            EditMode::Preserve => "preserve",
            EditMode::Regenerate => "regenerate",
        }
    }
}

impl std::fmt::Display for EditMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for EditMode {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "preserve" => Ok(EditMode::Preserve),
            "regenerate" => Ok(EditMode::Regenerate),
            _ => Err(format!("unknown mode \"{s}\" (expected preserve or regenerate)")),
        }
    }
}

#[derive(Debug, Clone)]
pub struct EditOptions {
    pub mode: EditMode,
    pub seed: u64,
    /// Graph / layout sampling steps (`None`: the model's defaults).
    pub graph_steps: Option<usize>,
    pub layout_steps: Option<usize>,
    /// DDPM instead of the default DDIM for the layout.
    pub ddpm: bool,
    /// Candidates sampled for an op in conflict (in one batch), or in regenerate mode (one
    /// first, the rest when it is not free); the free one closest to the request is kept.
    pub candidates: usize,
    /// An edited object that pokes out of the room or into a neighbour by a little (a shift of
    /// ≤ `SETTLE_MAX_SHIFT` fixes it) is moved by the smallest such shift before the candidate is
    /// checked: a designer expects a wardrobe turned against a wall to stay in the room, not to
    /// fail on 2 cm.
    pub settle: bool,
    /// Set from another thread to stop the edit within one denoising step (the edit then
    /// fails with "cancelled" and changes nothing).
    pub cancel: Option<Arc<AtomicBool>>,
    /// Classifier-free guidance scales instead of the models' defaults.
    pub guidance: Option<Guidance>,
    /// Pull an added piece's layout sample toward a free spot that keeps its rule or relation
    /// while it is denoised (`model::guidance`); off, the geometric fix alone places it.
    pub constraint_guidance: bool,
}

/// Classifier-free guidance scales: the graph model's text and source conditions, the layout
/// model's condition (the models' defaults are 1.5, 2.0 and 1.2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Guidance {
    pub text: f32,
    pub source: f32,
    pub layout: f32,
}

/// The message of an edit stopped through `EditOptions::cancel`.
pub const CANCELLED: &str = "cancelled";

impl EditOptions {
    fn check_cancel(&self) -> Result<()> {
        match &self.cancel {
            Some(c) if c.load(Ordering::Relaxed) => Err(candle_core::Error::Msg(CANCELLED.into())),
            _ => Ok(()),
        }
    }
}

/// The largest shift `EditOptions::settle` makes (metres).
pub const SETTLE_MAX_SHIFT: f32 = 0.25;

impl Default for EditOptions {
    fn default() -> Self {
        EditOptions { mode: EditMode::Preserve, seed: 0, graph_steps: None, layout_steps: None, ddpm: false, candidates: 4, settle: true, cancel: None, guidance: None, constraint_guidance: true }
    }
}

/// One denoising step of the chosen candidate, as scenes: graph steps show the source boxes
/// with the current classes (slots still masked are listed in `masked`); layout steps show
/// the current boxes x_t (`scene`) and the model's clean estimate x̂0 (`predicted`).
#[derive(Debug, Clone)]
pub struct TraceStep {
    pub stage: &'static str,
    pub step: usize,
    pub total: usize,
    /// The step's noise level (see `StepReport::noise`).
    pub noise: f32,
    pub scene: Scene,
    pub predicted: Option<Scene>,
    /// Graph steps: the ids of objects whose class is still masked (drawn at their source box).
    pub masked: Vec<String>,
    /// A layout step the constraint guidance corrected (`model::guidance`).
    pub guided: bool,
}

/// Progress for a live view: the stage, the step, and every candidate's state.
#[derive(Debug, Clone)]
pub struct EditProgress {
    pub stage: &'static str,
    pub report: StepReport,
    /// The step as scenes, for the first candidate of the first round (the live view).
    pub live: Option<TraceStep>,
}

#[derive(Debug, Clone)]
pub struct EditOutcome {
    pub scene: Scene,
    /// The edited or added object's id (None for remove).
    pub changed: Option<String>,
    pub notes: Vec<String>,
    pub trace: Vec<TraceStep>,
    /// Which candidate was kept (geometric alternatives first, then model samples), and
    /// whether it was free of collisions and inside the room.
    pub candidate: usize,
    pub valid: bool,
    /// What was asked, what was done, what stood in the way (`edit --report`).
    pub report: OpReport,
}

/// The slot form of a scene and an op, as both models read it.
struct Inputs {
    op: EditOp,
    /// Slots in use (the scene's objects plus one free slot) and source objects.
    n: usize,
    ns: usize,
    text: String,
    gopv: Vec<f32>,
    lopv: Vec<f32>,
    flags: Vec<f32>,
    /// Slots the op leaves as they are.
    keep: Vec<bool>,
    src_graph: SlotGraph,
    /// The room's doors and windows, for models that see them (`model::openings`).
    openings: Vec<[f32; super::openings::OPENING_DIM]>,
    src_rows: Vec<Option<[f32; BOX_DIM]>>,
    anchor_rows: Vec<Option<[f32; BOX_DIM]>>,
    tslot: Option<usize>,
}

/// The two diffusion models of one room type, with their tokenizers and the object codes.
pub struct RoomEditor {
    graph: GraphDiffusion,
    layout: LayoutDiffusion,
    layout_meta: LayoutMeta,
    graph_tok: CommandTokenizer,
    layout_tok: CommandTokenizer,
    codes: Arc<ObjectCodes>,
}

/// Which box dimensions an op regenerates for its target in preserve mode: a translate the
/// coordinate along its direction, a rotate the yaw, a scale the size and height, add and
/// replace everything.
fn changed_dims(op: &EditOp) -> [bool; BOX_DIM] {
    let mut d = [false; BOX_DIM];
    let idx: &[usize] = match op {
        EditOp::Translate { direction: Direction::Left | Direction::Right, .. } => &[0],
        EditOp::Translate { .. } => &[2],
        EditOp::Rotate { .. } => &[6, 7],
        EditOp::Scale { .. } => &[1, 3, 4, 5],
        EditOp::Add { .. } | EditOp::Replace { .. } => &[0, 1, 2, 3, 4, 5, 6, 7],
        EditOp::Remove { .. } => &[],
    };
    for &i in idx {
        d[i] = true;
    }
    d
}

impl RoomEditor {
    pub fn new(graph: GraphDiffusion, layout: LayoutDiffusion, layout_meta: LayoutMeta, codes: Arc<ObjectCodes>) -> Result<RoomEditor> {
        if graph.config().room_type != layout.config().room_type {
            candle_core::bail!("graph and layout models are for different room types");
        }
        if graph.config().code_len != codes.code_len() || layout.config().code_len != codes.code_len() {
            candle_core::bail!("the models and the VQ-VAE disagree on the number of codes");
        }
        Ok(RoomEditor {
            graph_tok: CommandTokenizer::for_config(graph.config())?,
            layout_tok: CommandTokenizer::for_config(layout.config())?,
            graph,
            layout,
            layout_meta,
            codes,
        })
    }

    pub fn graph_model(&self) -> &GraphDiffusion {
        &self.graph
    }
    pub fn layout_model(&self) -> &LayoutDiffusion {
        &self.layout
    }
    pub fn codes(&self) -> &ObjectCodes {
        &self.codes
    }

    fn condition(&self, tok: &CommandTokenizer, cfg_op: bool, text: &str, opv: &[f32], flags: &[f32], c: usize) -> Result<Condition> {
        let texts = vec![text; c];
        let tokens = tok.encode_batch(&texts)?;
        let vecs = vec![opv.to_vec(); c];
        let fl = vec![flags.to_vec(); c];
        let n = flags.len() / 2;
        condition_from_parts(&tokens, cfg_op.then_some((vecs.as_slice(), fl.as_slice())), n, &Device::Cpu)
    }

    /// Edits `scene` with one op. Fails on an invalid op or a scene with more objects than the
    /// model has slots; never changes `scene`. The outcome's report says what was asked, what
    /// was done and what stood in the way; `valid` is false when no candidate was free.
    pub fn edit(&self, scene: &Scene, op: &EditOp, opts: &EditOptions, progress: &mut dyn FnMut(EditProgress)) -> Result<EditOutcome> {
        // The models read the room frame; the plan keeps the op as asked for its rules and report.
        let inputs = self.inputs(scene, &op.in_room_frame(scene))?;
        let plan = Plan::new(scene, op);
        let c = opts.candidates.max(1);
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        // Preserve mode decides most ops with one sample: a free numeric result is pinned, a
        // replacement stands on the old spot, an add that misses its relation is moved to the
        // nearest spot where it holds (more samples bought nothing there: bedroom add edited
        // IOU 0.239 with one, 0.237 with four, at twice the time). A numeric op in conflict
        // samples every candidate at once beside the geometric alternatives. Regenerate mode
        // samples one first and the others only when it is not free.
        let rounds: Vec<usize> = match opts.mode {
            _ if plan.in_conflict() => vec![c],
            EditMode::Regenerate if c > 1 => vec![1, c - 1],
            _ => vec![1],
        };
        let mut candidates: Vec<Candidate> = plan.geometric(scene);
        // Per round: the index of its first candidate, and its graph and layout step reports.
        let mut rounds_run: Vec<(usize, Vec<StepReport>, Vec<StepReport>)> = Vec::new();
        let mut notes = Vec::new();
        for rc in rounds {
            let first = candidates.len();
            let (graph_reports, layout_reports) = self.sample_round(scene, &inputs, &plan, opts, rc, &mut rng, &mut notes, &mut candidates, progress)?;
            rounds_run.push((first, graph_reports, layout_reports));
            if candidates[first..].iter().any(|c| c.rejected.is_none()) {
                break;
            }
        }
        let kept = choose(&candidates).expect("at least one candidate");
        let report = plan.report(scene, &candidates, kept);
        // The trace of the kept sample (of the first sample when a geometric alternative won).
        let trace = match rounds_run.iter().rev().find(|r| kept >= r.0).or(rounds_run.first()) {
            Some((first, g, l)) => self.trace(scene, g, l, kept.saturating_sub(*first), &inputs.src_rows),
            None => Vec::new(),
        };
        if !report.feasible {
            notes.push(format!("all {} candidates collide or leave the room: {}", candidates.len(), report.message));
        }
        let Candidate { scene: out, changed, .. } = candidates.swap_remove(kept);
        Ok(EditOutcome { scene: out, changed, notes, trace, candidate: kept, valid: report.feasible, report })
    }

    /// The slot form of the scene and op that both models read.
    fn inputs(&self, scene: &Scene, op: &EditOp) -> Result<Inputs> {
        op.validate(scene).map_err(|e| candle_core::Error::Msg(e.to_string()))?;
        let (gcfg, lcfg) = (self.graph.config(), self.layout.config());
        let room = scene.room.room_type;
        if room != gcfg.room_type {
            candle_core::bail!("this editor is for {} rooms, the scene is a {}", gcfg.room_type.name(), room.name());
        }
        let max = gcfg.max_nodes;
        let ns = scene.objects.len();
        if ns > max || (op.kind() == OpKind::Add && ns >= max) {
            candle_core::bail!("the {} model holds at most {max} objects; the scene has {ns}", room.name());
        }
        // One op changes at most one slot, and an add fills slot `ns`: the slots after it would
        // stay empty, so they are left out (attention and edges cost the square of the slots).
        let n = (ns + 1).min(max);
        let slots: Vec<usize> = (0..ns).collect();
        let code_fn = |o: &Object| self.codes.codes(o);
        let src_graph = slot_graph(gcfg, scene, &slots, &code_fn).map_err(candle_core::Error::Msg)?.truncated(n);
        let src_rows = slot_boxes(n, scene, &slots, &self.layout_meta.normalizer);
        let anchor_rows = slot_anchors(&src_rows, op, scene, &slots);
        let (tslot, rslot) = op_target_slots(op, scene, &slots);
        Ok(Inputs {
            op: op.clone(),
            n,
            ns,
            text: template(op, scene),
            gopv: op_vector_for(gcfg, op),
            lopv: op_vector_for(lcfg, op),
            flags: node_flags(n, tslot, rslot),
            keep: untouched_slots(n, scene, &slots, op),
            src_graph,
            // Both models are trained on one dataset, so the layout's normaliser serves both.
            openings: super::openings::opening_rows(scene, &self.layout_meta.normalizer, gcfg.opening_nodes.max(lcfg.opening_nodes)),
            src_rows,
            anchor_rows,
            tslot,
        })
    }

    /// One batch of `rc` candidates through both models; each becomes a [`Candidate`].
    /// Returns the round's graph and layout step reports.
    #[allow(clippy::too_many_arguments)]
    fn sample_round(
        &self,
        scene: &Scene,
        inputs: &Inputs,
        plan: &Plan,
        opts: &EditOptions,
        rc: usize,
        rng: &mut ChaCha8Rng,
        notes: &mut Vec<String>,
        out: &mut Vec<Candidate>,
        progress: &mut dyn FnMut(EditProgress),
    ) -> Result<(Vec<StepReport>, Vec<StepReport>)> {
        let live = out.is_empty() || out.iter().all(|c| c.source != "model");
        let (graphs, graph_reports) = self.sample_graph(scene, inputs, opts, rc, rng, notes, live, progress)?;
        let k = self.graph.config().code_len;
        let pins: Vec<Pin> = graphs
            .iter()
            .map(|g| {
                let retrieved = inputs.tslot.and_then(|t| self.retrieved(g, t, k, plan));
                plan.pin(scene, plan.new_object(scene, retrieved).as_ref())
            })
            .collect();
        let norm = &self.layout_meta.normalizer;
        let guide = opts.constraint_guidance.then(|| super::guidance::AddGuide::new(plan, scene, norm, inputs.tslot, &pins)).flatten();
        let guide = guide.as_ref().map(|g| g as &dyn super::layout_diffusion::LayoutGuide);
        let (boxes, layout_reports) = self.sample_layout(scene, inputs, opts, (&graphs, &pins), guide, rng, live, progress)?;
        let settle = opts.settle.then_some(SETTLE_MAX_SHIFT);
        for (ci, g) in graphs.iter().enumerate() {
            let rows: Vec<[f32; BOX_DIM]> = (0..inputs.n).map(|s| boxes[(ci * inputs.n + s) * BOX_DIM..][..BOX_DIM].try_into().unwrap()).collect();
            let hold = self.assemble_hold(inputs, opts.mode, g, &pins[ci]);
            let (assembled, changed) = self.assemble(scene, &plan.op, g, &rows, &hold, norm, inputs.tslot);
            out.push(plan.finish(scene, assembled, changed, &pins[ci], settle, opts.mode == EditMode::Regenerate));
        }
        Ok((graph_reports, layout_reports))
    }

    /// What the graph model's codes retrieve for the op's target slot: a real description and
    /// its size (used when the op gives no description).
    fn retrieved(&self, g: &SlotGraph, t: usize, k: usize, plan: &Plan) -> Option<(String, [f32; 3])> {
        let category = match &plan.op {
            EditOp::Add { category, .. } | EditOp::Replace { category, .. } => *category,
            _ => return None,
        };
        let hint = crate::data::sizes::sizes_of(category).map(|s| s.median).unwrap_or([0.5; 3]);
        self.codes.retrieve(category, &g.codes[t * k..(t + 1) * k], hint).map(|o| (o.description.clone(), o.size))
    }

    /// The target graph of `rc` candidates (preserve mode: the op's class imposed). Untouched
    /// nodes keep their class, codes and relations in both modes: regenerate changes only the
    /// layout of what the op does not name.
    #[allow(clippy::too_many_arguments)]
    fn sample_graph(
        &self,
        scene: &Scene,
        inputs: &Inputs,
        opts: &EditOptions,
        rc: usize,
        rng: &mut ChaCha8Rng,
        notes: &mut Vec<String>,
        live: bool,
        progress: &mut dyn FnMut(EditProgress),
    ) -> Result<(Vec<SlotGraph>, Vec<StepReport>)> {
        let gcfg = self.graph.config();
        let dev = Device::Cpu;
        let source = GraphTensors::from_slots(&vec![inputs.src_graph.clone(); rc], &dev)?.with_openings(&vec![inputs.openings.clone(); rc], inputs.openings.len())?;
        let mut gopts = GraphSampleOptions { steps: opts.graph_steps.unwrap_or(gcfg.graph_sample_steps).clamp(1, gcfg.graph_steps), ..GraphSampleOptions::from_config(gcfg) };
        if let Some(g) = opts.guidance {
            (gopts.text_guidance, gopts.source_guidance) = (g.text, g.source);
        }
        let gcond = self.condition(&self.graph_tok, gcfg.op_conditioning, &inputs.text, &inputs.gopv, &inputs.flags, rc)?;
        let keep_b = vec![inputs.keep.clone(); rc];
        let mut reports = Vec::new();
        let no_classes = vec![None; inputs.n];
        let mut graphs = self.graph.sample(&source, &gcond, GraphMode::Preserve(&keep_b), &gopts, rng, &mut |r| {
            let live = live.then(|| self.trace_step(scene, &r, 0, &inputs.src_rows, &no_classes)).flatten();
            progress(EditProgress { stage: "graph", report: r.clone(), live });
            reports.push(r);
            opts.check_cancel()
        })?;
        let fixed = graphs.iter_mut().map(|g| self.project_op(g, &inputs.src_graph, &inputs.op, inputs.tslot)).filter(|&f| f).count();
        if fixed > 0 {
            notes.push(format!("graph: the op's class was imposed on {fixed} of {rc} candidates"));
            // The last graph step shows the graph the layout stage gets (the trace's layout
            // steps draw the objects of these classes, the imposed one included).
            if let Some(StepReport { state: super::StepState::Graph { classes }, .. }) = reports.last_mut() {
                for (row, g) in classes.iter_mut().zip(&graphs) {
                    *row = g.classes.iter().map(|&c| Some(c)).collect();
                }
            }
        }
        Ok((graphs, reports))
    }

    /// The target layout of the candidates `graphs`, each held as its pin says (see
    /// [`Self::layout_hold`]). Returns the flat boxes `[rc × n × 8]` and the step reports.
    #[allow(clippy::too_many_arguments)]
    fn sample_layout(
        &self,
        scene: &Scene,
        inputs: &Inputs,
        opts: &EditOptions,
        (graphs, pins): (&[SlotGraph], &[Pin]),
        guide: Option<&dyn super::layout_diffusion::LayoutGuide>,
        rng: &mut ChaCha8Rng,
        live: bool,
        progress: &mut dyn FnMut(EditProgress),
    ) -> Result<(Vec<f32>, Vec<StepReport>)> {
        let (rc, dev, lcfg) = (graphs.len(), Device::Cpu, self.layout.config());
        let source_boxes = boxes_tensor(&vec![inputs.src_rows.clone(); rc], &dev)?;
        if opts.mode == EditMode::Preserve && inputs.op.kind() == OpKind::Remove {
            return Ok((source_boxes.flatten_all()?.to_vec1::<f32>()?, Vec::new()));
        }
        let source = GraphTensors::from_slots(&vec![inputs.src_graph.clone(); rc], &dev)?.with_openings(&vec![inputs.openings.clone(); rc], inputs.openings.len())?;
        let anchors = boxes_tensor(&vec![inputs.anchor_rows.clone(); rc], &dev)?;
        let target = GraphTensors::from_slots(graphs, &dev)?;
        let (dims, values): (Vec<_>, Vec<_>) = graphs.iter().zip(pins).map(|(g, p)| self.layout_hold(inputs, opts.mode, g, p)).unzip();
        let values = boxes_tensor(&values, &dev)?;
        let mut lopts = LayoutSampleOptions {
            steps: opts.layout_steps.unwrap_or(lcfg.layout_sample_steps).clamp(1, lcfg.layout_train_steps),
            sampler: if opts.ddpm { LayoutSamplerKind::Ddpm } else { LayoutSamplerKind::Ddim },
            ..LayoutSampleOptions::from_config(lcfg)
        };
        if let Some(g) = opts.guidance {
            lopts.guidance = g.layout;
        }
        let lcond = self.condition(&self.layout_tok, lcfg.op_conditioning, &inputs.text, &inputs.lopv, &inputs.flags, rc)?;
        let mut reports = Vec::new();
        let mode = LayoutMode::Inpaint { dims: &dims, values: &values };
        let classes: Vec<Option<u32>> = graphs[0].classes.iter().map(|&c| (c < self.graph.config().node_empty()).then_some(c)).collect();
        let boxes = self.layout.sample_guided(&target, &source, &source_boxes, &anchors, &lcond, mode, &lopts, guide, rng, &mut |r| {
            let live = live.then(|| self.trace_step(scene, &r, 0, &inputs.src_rows, &classes)).flatten();
            progress(EditProgress { stage: "layout", report: r.clone(), live });
            reports.push(r);
            opts.check_cancel()
        })?;
        Ok((boxes.flatten_all()?.to_vec1::<f32>()?, reports))
    }

    /// Per slot, which box dimensions the layout holds and at what (normalised) values: in
    /// preserve mode every untouched object at its source box; the op's target as its pin
    /// says (the whole box, or a new object's size and height), or, unpinned, everything the
    /// op does not change. Regenerate mode holds only the pin.
    fn layout_hold(&self, inputs: &Inputs, mode: EditMode, g: &SlotGraph, pin: &Pin) -> (Vec<[bool; BOX_DIM]>, Vec<Option<[f32; BOX_DIM]>>) {
        let norm = &self.layout_meta.normalizer;
        let preserve = mode == EditMode::Preserve;
        let mut dims = vec![[false; BOX_DIM]; inputs.n];
        let mut values = inputs.src_rows.clone();
        for s in 0..inputs.n {
            let same_class = s < inputs.ns && g.classes[s] == inputs.src_graph.classes[s];
            if Some(s) == inputs.tslot {
                match pin {
                    Pin::Whole(o) => (dims[s], values[s]) = ([true; BOX_DIM], Some(norm.normalize(&BoxNormalizer::raw_box(o)))),
                    Pin::Size(o) => (dims[s], values[s]) = ([false, true, false, true, true, true, false, false], Some(norm.normalize(&BoxNormalizer::raw_box(o)))),
                    Pin::Free if preserve && same_class => dims[s] = changed_dims(&inputs.op).map(|ch| !ch),
                    Pin::Free => {}
                }
            } else if preserve && inputs.keep[s] && same_class {
                dims[s] = [true; BOX_DIM];
            }
        }
        (dims, values)
    }

    /// Which dimensions assembly copies from the source object: the layout's held ones, but
    /// none for a pinned target (its box comes from the pin when the candidate is finished).
    fn assemble_hold(&self, inputs: &Inputs, mode: EditMode, g: &SlotGraph, pin: &Pin) -> Vec<[bool; BOX_DIM]> {
        let (mut dims, _) = self.layout_hold(inputs, mode, g, pin);
        if let (Some(t), Pin::Whole(_) | Pin::Size(_)) = (inputs.tslot, pin) {
            dims[t] = [false; BOX_DIM];
        }
        dims
    }

    /// Makes a sampled graph agree with what the op states (preserve mode): the target slot's
    /// class (and, for translate/rotate/scale, its codes), an empty slot for remove. Returns
    /// whether anything had to change.
    fn project_op(&self, g: &mut SlotGraph, src: &SlotGraph, op: &EditOp, tslot: Option<usize>) -> bool {
        let cfg = self.graph.config();
        let Some(t) = tslot else { return false };
        let k = cfg.code_len;
        let before = g.clone();
        let class_of = |c| cfg.room_type.class_index(c).map(|i| i as u32);
        match op {
            EditOp::Translate { .. } | EditOp::Rotate { .. } | EditOp::Scale { .. } => {
                g.classes[t] = src.classes[t];
                g.codes[t * k..(t + 1) * k].copy_from_slice(&src.codes[t * k..(t + 1) * k]);
            }
            EditOp::Remove { .. } => g.classes[t] = cfg.node_empty(),
            EditOp::Replace { category, .. } | EditOp::Add { category, .. } => {
                if let Some(c) = class_of(*category) {
                    g.classes[t] = c;
                }
                // An add fills exactly one slot: any other new node is dropped.
                if matches!(op, EditOp::Add { .. }) {
                    for s in 0..g.n {
                        if s != t && src.classes[s] == cfg.node_empty() {
                            g.classes[s] = cfg.node_empty();
                        }
                    }
                }
                for c in &mut g.codes[t * k..(t + 1) * k] {
                    if *c >= cfg.codebook_size as u32 {
                        *c = 0;
                    }
                }
            }
        }
        g.clear_empty_nodes(cfg);
        g.classes != before.classes || g.codes != before.codes
    }

    /// The scene of one candidate: untouched objects copied verbatim, the others from their
    /// boxes, with ids and descriptions as exact application would give them (kept objects
    /// keep theirs; a new object or a replacement of another category gets the first free
    /// `category-N`). Returns the scene and the changed object's id.
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        &self,
        scene: &Scene,
        op: &EditOp,
        g: &SlotGraph,
        rows: &[[f32; BOX_DIM]],
        hold: &[[bool; BOX_DIM]],
        norm: &BoxNormalizer,
        tslot: Option<usize>,
    ) -> (Scene, Option<String>) {
        let cfg = self.graph.config();
        let cats = cfg.room_type.categories();
        let k = cfg.code_len;
        let mut objects: Vec<(usize, Object)> = Vec::new();
        for s in 0..g.n {
            let Some(&category) = cats.get(g.classes[s] as usize) else { continue };
            let old = scene.objects.get(s);
            if let Some(old) = old.filter(|_| hold[s].iter().all(|&h| h)) {
                objects.push((s, old.clone()));
                continue;
            }
            let raw = norm.denormalize(&rows[s]);
            let mut o = Object {
                id: String::new(),
                category,
                description: String::new(),
                asset: None,
                position: [raw[0], raw[1], raw[2]],
                size: [raw[3], raw[4], raw[5]],
                yaw: wrap_degrees(BoxNormalizer::yaw_degrees(&raw)),
            };
            if let Some(old) = old {
                // Held dimensions are copied exactly, not through the normaliser.
                for i in 0..3 {
                    if hold[s][i] {
                        o.position[i] = old.position[i];
                    }
                    if hold[s][3 + i] {
                        o.size[i] = old.size[i];
                    }
                }
                if hold[s][6] && hold[s][7] {
                    o.yaw = old.yaw;
                }
                let replaced = Some(s) == tslot && matches!(op, EditOp::Replace { .. });
                if category == old.category && !replaced {
                    (o.id, o.description, o.asset) = (old.id.clone(), old.description.clone(), old.asset.clone());
                    objects.push((s, o));
                    continue;
                }
                if category == old.category {
                    o.id = old.id.clone();
                }
            }
            // New or replaced: the op's own words if it has them, else the closest real one.
            let given = match op {
                EditOp::Add { description, .. } | EditOp::Replace { description, .. } if Some(s) == tslot => description.trim(),
                _ => "",
            };
            o.description = if given.is_empty() {
                self.codes.retrieve(category, &g.codes[s * k..(s + 1) * k], o.size).map(|k| k.description.clone()).unwrap_or_default()
            } else {
                given.to_string()
            };
            objects.push((s, o));
        }
        let mut out = Scene { objects: Vec::new(), ..scene.clone() };
        let mut taken: Vec<String> = scene.objects.iter().map(|o| o.id.clone()).collect();
        let mut changed = None;
        // Slot order puts source objects first, in their order, and added ones after them.
        for (s, mut o) in objects {
            if o.id.is_empty() {
                o.id = (1..).map(|i| format!("{}-{i}", o.category.name())).find(|id| !taken.contains(id)).expect("a free id");
                taken.push(o.id.clone());
            }
            if Some(s) == tslot {
                changed = Some(o.id.clone());
            }
            out.objects.push(o);
        }
        if matches!(op, EditOp::Remove { .. }) {
            changed = None;
        }
        (out, changed)
    }

    /// The trace of candidate `ci`: every graph step, then every layout step, as scenes.
    fn trace(&self, scene: &Scene, graph: &[StepReport], layout: &[StepReport], ci: usize, src_rows: &[Option<[f32; BOX_DIM]>]) -> Vec<TraceStep> {
        let last_classes: Vec<Option<u32>> = match graph.last().map(|r| &r.state) {
            Some(super::StepState::Graph { classes }) => classes[ci].clone(),
            _ => vec![None; src_rows.len()],
        };
        graph.iter().chain(layout).filter_map(|r| self.trace_step(scene, r, ci, src_rows, &last_classes)).collect()
    }

    /// One step of candidate `ci` as scenes: a graph step shows the source boxes with the
    /// current classes (masked slots listed apart); a layout step the boxes x_t and the
    /// estimate x̂0 of the slots whose class the graph gave (`classes`).
    fn trace_step(&self, scene: &Scene, r: &StepReport, ci: usize, src_rows: &[Option<[f32; BOX_DIM]>], classes: &[Option<u32>]) -> Option<TraceStep> {
        let cats = self.graph.config().room_type.categories();
        let norm = &self.layout_meta.normalizer;
        let placeholder = |s: usize, class: u32, b: [f32; BOX_DIM]| -> Option<Object> {
            let cat = *cats.get(class as usize)?;
            let raw = norm.denormalize(&b);
            let mut o = scene.objects.get(s).cloned().unwrap_or(Object {
                id: format!("new-{}", cat.name()),
                category: cat,
                description: String::new(),
                asset: None,
                position: [0.0; 3],
                size: [0.1; 3],
                yaw: 0.0,
            });
            o.category = cat;
            if src_rows.get(s).copied().flatten() != Some(b) || s >= scene.objects.len() {
                o.position = [raw[0], raw[1], raw[2]];
                o.size = [raw[3], raw[4], raw[5]];
                o.yaw = wrap_degrees(BoxNormalizer::yaw_degrees(&raw));
            }
            Some(o)
        };
        let with = |objects: Vec<Object>| Scene { objects, ..scene.clone() };
        match &r.state {
            super::StepState::Graph { classes } => {
                let src_box = |s: usize| src_rows.get(s).copied().flatten().unwrap_or([0.0; BOX_DIM]);
                let row = classes.get(ci)?;
                let objects = row.iter().enumerate().filter_map(|(s, c)| c.and_then(|c| placeholder(s, c, src_box(s)))).collect();
                let masked = row.iter().enumerate().filter(|(s, c)| c.is_none() && *s < scene.objects.len()).map(|(s, _)| scene.objects[s].id.clone()).collect();
                Some(TraceStep { stage: "graph", step: r.step, total: r.total, noise: r.noise, scene: with(objects), predicted: None, masked, guided: false })
            }
            super::StepState::Layout { boxes, predicted } => {
                let scene_of = |rows: &[[f32; BOX_DIM]]| with(rows.iter().enumerate().filter_map(|(s, b)| classes.get(s).copied().flatten().and_then(|c| placeholder(s, c, *b))).collect());
                let (now, clean) = (scene_of(boxes.get(ci)?), scene_of(predicted.get(ci)?));
                Some(TraceStep { stage: "layout", step: r.step, total: r.total, noise: r.noise, scene: now, predicted: Some(clean), masked: Vec::new(), guided: r.guided })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::config::{EditorConfig, VqVaeConfig};
    use crate::model::object_codes::KnownObject;
    use crate::model::vqvae::VqVae;
    use crate::ops::Direction;
    use crate::scene::{Category, RoomType};
    use candle_core::DType;
    use candle_nn::{VarBuilder, VarMap};

    /// An untrained tiny editor: enough to check the pipeline's invariants, which hold for any
    /// weights.
    fn tiny_editor() -> RoomEditor {
        let dev = Device::Cpu;
        let cfg = EditorConfig { graph_sample_steps: 6, layout_sample_steps: 6, layout_ddim: true, ..EditorConfig::tiny(RoomType::Bedroom) };
        let vm = VarMap::new();
        let graph = GraphDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev).pp("g"), &cfg).unwrap();
        let layout = LayoutDiffusion::new(VarBuilder::from_varmap(&vm, DType::F32, &dev).pp("l"), &cfg).unwrap();
        let vcfg = VqVaeConfig::tiny();
        let vq = VqVae::new(VarBuilder::from_varmap(&vm, DType::F32, &dev).pp("v"), &vcfg).unwrap();
        let known = RoomType::Bedroom
            .categories()
            .iter()
            .enumerate()
            .map(|(i, &c)| KnownObject {
                description: format!("a {}", c.name()),
                category: c,
                size: [0.5, 0.5, 0.5],
                feature: (0..vcfg.in_dim).map(|j| ((i + j) % 3) as f32).collect(),
            })
            .collect();
        let meta = LayoutMeta { config: cfg.clone(), normalizer: BoxNormalizer::for_room(RoomType::Bedroom) };
        RoomEditor::new(graph, layout, meta, Arc::new(ObjectCodes::new(vq, known).unwrap())).unwrap()
    }

    /// The demo bedroom without its door and window: these tests are about the conflict
    /// alternatives and the models (walkways are tested in `layout` and tests/openings.rs; with
    /// the door, a wardrobe turned a quarter against the wall closes the way to the TV stand).
    fn bedroom() -> Scene {
        let mut s = crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap();
        s.room.openings.clear();
        s
    }

    /// An add whose class the graph model left out has the class imposed after the graph
    /// stage; the trace's layout steps still draw the new object (the live view and the
    /// timeline showed the room without it before). The untrained graph model leaves it out at
    /// most seeds.
    #[test]
    fn an_imposed_class_shows_in_the_trace() {
        let ed = tiny_editor();
        let scene = bedroom();
        let op = EditOp::Add { frame: Default::default(), category: Category::Nightstand, description: "a nightstand".into(), relation: crate::scene::graph::Relation::CloselyRightOf, reference: "wardrobe-1".into() };
        let opts = EditOptions { candidates: 1, ..Default::default() };
        let out = (0..20)
            .map(|seed| ed.edit(&scene, &op, &EditOptions { seed, ..opts.clone() }, &mut |_| {}).unwrap())
            .find(|o| o.notes.iter().any(|n| n.contains("class was imposed")))
            .expect("the untrained graph model leaves the class out at some seed");
        let layout: Vec<_> = out.trace.iter().filter(|t| t.stage == "layout").collect();
        assert!(!layout.is_empty());
        for t in layout {
            let new: Vec<_> = t.scene.objects.iter().filter(|o| scene.get(&o.id).is_none()).collect();
            assert!(new.len() == 1 && new[0].category == Category::Nightstand, "layout step {}: {:?}", t.step, t.scene.objects.iter().map(|o| &o.id).collect::<Vec<_>>());
            assert!(t.predicted.as_ref().is_some_and(|p| p.objects.iter().any(|o| scene.get(&o.id).is_none())), "x̂0 has it too");
        }
        let last_graph = out.trace.iter().rfind(|t| t.stage == "graph").unwrap();
        assert!(last_graph.scene.objects.iter().any(|o| scene.get(&o.id).is_none()), "the last graph step shows the imposed class");
    }

    fn ops() -> Vec<EditOp> {
        vec![
            EditOp::Translate { target: "desk-1".into(), direction: Direction::Left, distance: 0.5 },
            EditOp::Rotate { target: "wardrobe-1".into(), angle: 90.0 },
            EditOp::Scale { target: "nightstand-1".into(), factor: 1.2 },
            EditOp::Replace { target: "chair-1".into(), category: Category::Stool, description: String::new() },
            EditOp::Add {
            frame: Default::default(),
                category: Category::Nightstand,
                description: "a small oak nightstand".into(),
                relation: crate::scene::graph::Relation::LeftOf,
                reference: "double_bed-1".into(),
            },
            EditOp::Remove { target: "stool-1".into() },
        ]
    }

    #[test]
    fn preserve_mode_keeps_untouched_objects_bit_identical_and_follows_the_op() {
        let ed = tiny_editor();
        let s = bedroom();
        for op in ops() {
            let mut steps = (0, 0);
            // Settling off: the held dimensions are exactly the source's (settling may shift).
            let opts = EditOptions { seed: 3, candidates: 2, settle: false, ..Default::default() };
            let out = ed
                .edit(&s, &op, &opts, &mut |p| match p.stage {
                    "graph" => steps.0 += 1,
                    _ => steps.1 += 1,
                })
                .unwrap();
            let target = op.target();
            for o in s.objects.iter().filter(|o| Some(o.id.as_str()) != target) {
                assert_eq!(out.scene.get(&o.id), Some(o), "{op:?}: {} must come out unchanged", o.id);
            }
            assert!(steps.0 > 0 && steps.0 % 6 == 0, "{op:?}: a report per graph step of each round, got {}", steps.0);
            match &op {
                EditOp::Translate { target, .. } => {
                    // The chair stands in the way of the desk's exact move: the kept result
                    // keeps size, yaw and height, moves left, and says what was in the way.
                    let (a, b) = (s.get(target).unwrap(), out.scene.get(target).unwrap());
                    assert_eq!((a.size, a.yaw, a.position[1]), (b.size, b.yaw, b.position[1]));
                    assert_eq!(out.report.obstacles, vec!["chair-1".to_string()]);
                    assert!(b.position[0] < a.position[0] - 0.01 && out.valid, "{}", out.report.message);
                }
                EditOp::Rotate { target, .. } => {
                    // The wardrobe stands against the left wall: turned a quarter it pokes out,
                    // so the exact result is not free and the kept one is shifted clear (≤ the
                    // conflict shift) or turned less, inside the room, at the same size.
                    let (a, b) = (s.get(target).unwrap(), out.scene.get(target).unwrap());
                    assert_eq!(out.report.obstacles, vec!["wall".to_string()]);
                    assert_eq!((a.size, a.position[1]), (b.size, b.position[1]), "a rotate keeps size and height");
                    let shift = ((b.position[0] - a.position[0]).powi(2) + (b.position[2] - a.position[2]).powi(2)).sqrt();
                    assert!(shift <= crate::ops::conflict::MAX_CONFLICT_SHIFT + SETTLE_MAX_SHIFT + 1e-4, "{shift}");
                    assert!(out.valid && crate::scene::collision::inside_room(&out.scene.room, b), "{}", out.report.message);
                    assert!(out.report.candidates.iter().filter(|c| c.accepted).count() == 1);
                }
                EditOp::Remove { target } => {
                    assert!(out.scene.get(target).is_none());
                    assert_eq!(out.scene.objects.len(), s.objects.len() - 1);
                    assert_eq!(steps.1, 0, "nothing to denoise in the layout for a remove");
                }
                EditOp::Add { category, .. } => {
                    assert_eq!(out.scene.objects.len(), s.objects.len() + 1);
                    let new = out.scene.get(out.changed.as_deref().unwrap()).unwrap();
                    assert_eq!((new.category, new.description.as_str()), (*category, "a small oak nightstand"));
                    assert_eq!(new.id, s.next_id(*category));
                }
                EditOp::Replace { target, category, .. } => {
                    assert!(out.scene.get(target).is_none());
                    let new = out.scene.get(out.changed.as_deref().unwrap()).unwrap();
                    assert_eq!(new.category, *category);
                    assert!(new.description.starts_with("a "), "retrieved description: {:?}", new.description);
                }
                _ => {}
            }
            assert!(out.trace.len() >= 6);
        }
    }

    #[test]
    fn cancel_stops_within_one_step_and_traces_carry_both_estimates() {
        let ed = tiny_editor();
        let s = bedroom();
        let flag = Arc::new(AtomicBool::new(false));
        let opts = EditOptions { seed: 1, cancel: Some(flag.clone()), ..Default::default() };
        let mut steps = 0;
        let r = ed.edit(&s, &ops()[2], &opts, &mut |_| {
            steps += 1;
            flag.store(true, Ordering::Relaxed);
        });
        assert_eq!(steps, 1, "stopped after the step that saw the flag");
        assert_eq!(r.err().map(|e| e.to_string()).as_deref(), Some(CANCELLED));
        // Uncancelled: graph steps lose noise toward 0, layout steps carry x_t and x̂0.
        let out = ed.edit(&s, &ops()[4], &EditOptions { seed: 1, ..Default::default() }, &mut |_| {}).unwrap();
        let graph: Vec<&TraceStep> = out.trace.iter().filter(|t| t.stage == "graph").collect();
        let layout: Vec<&TraceStep> = out.trace.iter().filter(|t| t.stage == "layout").collect();
        assert!(!graph.is_empty() && !layout.is_empty());
        assert!(graph.windows(2).all(|w| w[0].noise >= w[1].noise) && graph.last().unwrap().noise == 0.0);
        assert!(layout.iter().all(|t| t.predicted.as_ref().is_some_and(|p| p.objects.len() == t.scene.objects.len())));
        assert!(layout.first().unwrap().noise > layout.last().unwrap().noise);
    }

    #[test]
    fn the_same_seed_gives_the_same_edit_and_regenerate_runs() {
        let ed = tiny_editor();
        let s = bedroom();
        let op = &ops()[0];
        let opts = EditOptions { seed: 11, candidates: 2, ..Default::default() };
        let a = ed.edit(&s, op, &opts, &mut |_| {}).unwrap();
        let b = ed.edit(&s, op, &opts, &mut |_| {}).unwrap();
        assert_eq!(a.scene, b.scene);
        let r = ed.edit(&s, op, &EditOptions { mode: EditMode::Regenerate, ..opts }, &mut |_| {}).unwrap();
        assert!(r.trace.iter().any(|t| t.stage == "layout"));
        assert!(ed.edit(&s, &EditOp::Remove { target: "nope".into() }, &EditOptions::default(), &mut |_| {}).is_err());
    }
}
