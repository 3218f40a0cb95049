//! The scene editor pipeline (DESIGN §1): one atomic op → the paper's template command and the
//! explicit op features → target graph diffusion → target layout diffusion → a new scene, with
//! retrieval of descriptions for new or replaced objects and a report after every denoising
//! step.
//!
//! Two modes. `Regenerate` is the paper's: every target node and box is denoised from noise.
//! `Preserve` (the app's default) holds what the op does not touch: untouched objects keep
//! their class, codes, mutual relations and boxes exactly; the edited object keeps the class
//! the op names, and only the box dimensions the op changes are generated (a translate the
//! coordinate along its direction, a rotate the yaw, a scale the size and height; add and
//! replace the whole box). Several candidates are sampled in one batch and the first without collision or
//! out-of-room parts is kept.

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
use super::{Condition, StepReport};
use crate::ops::{template, wrap_degrees, Direction, EditOp, OpKind};
use crate::scene::collision;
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
    /// Candidates sampled in one batch; the first valid one is kept.
    pub candidates: usize,
    /// An edited object that pokes out of the room or into a neighbour by a little (a shift of
    /// ≤ `SETTLE_MAX_SHIFT` fixes it) is moved by the smallest such shift before the candidate is
    /// checked: a designer expects a wardrobe turned against a wall to stay in the room, not to
    /// fail on 2 cm.
    pub settle: bool,
}

/// The largest shift `EditOptions::settle` makes (metres).
pub const SETTLE_MAX_SHIFT: f32 = 0.25;

impl Default for EditOptions {
    fn default() -> Self {
        EditOptions { mode: EditMode::Preserve, seed: 0, graph_steps: None, layout_steps: None, ddpm: false, candidates: 4, settle: true }
    }
}

/// One denoising step of the chosen candidate, as a scene (graph steps: the source boxes with
/// the current classes, masked slots left out; layout steps: the current boxes).
#[derive(Debug, Clone)]
pub struct TraceStep {
    pub stage: &'static str,
    pub step: usize,
    pub total: usize,
    pub scene: Scene,
}

/// Progress for a live view: the stage, the step, and every candidate's state.
#[derive(Debug, Clone)]
pub struct EditProgress {
    pub stage: &'static str,
    pub report: StepReport,
}

#[derive(Debug, Clone)]
pub struct EditOutcome {
    pub scene: Scene,
    /// The edited or added object's id (None for remove).
    pub changed: Option<String>,
    pub notes: Vec<String>,
    pub trace: Vec<TraceStep>,
    /// Which candidate was kept, and whether it was free of collisions and inside the room.
    pub candidate: usize,
    pub valid: bool,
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
    /// model has slots; never changes `scene`.
    pub fn edit(&self, scene: &Scene, op: &EditOp, opts: &EditOptions, progress: &mut dyn FnMut(EditProgress)) -> Result<EditOutcome> {
        op.validate(scene).map_err(|e| candle_core::Error::Msg(e.to_string()))?;
        let gcfg = self.graph.config();
        let lcfg = self.layout.config();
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
        let dev = Device::Cpu;
        let c = opts.candidates.max(1);
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        let slots: Vec<usize> = (0..ns).collect();
        let code_fn = |o: &Object| self.codes.codes(o);
        let src_graph = slot_graph(gcfg, scene, &slots, &code_fn).map_err(candle_core::Error::Msg)?.truncated(n);
        let norm = &self.layout_meta.normalizer;
        let src_rows = slot_boxes(n, scene, &slots, norm);
        let anchor_rows = slot_anchors(&src_rows, op, scene, &slots);
        let text = template(op, scene);
        let (gopv, lopv) = (op_vector_for(gcfg, op), op_vector_for(lcfg, op));
        let (tslot, rslot) = op_target_slots(op, scene, &slots);
        let flags = node_flags(n, tslot, rslot);
        let preserve = opts.mode == EditMode::Preserve;
        let keep = untouched_slots(n, scene, &slots, op);
        let mut notes = Vec::new();
        // One candidate first (the common case: it is valid); if it collides or leaves the
        // room, the remaining candidates in one batch.
        let rounds: Vec<usize> = if c == 1 { vec![1] } else { vec![1, c - 1] };
        // (index over all candidates, index in its round, scene, changed id, problems, its round's reports)
        type Best = (usize, usize, Scene, Option<String>, usize, Vec<StepReport>, Vec<StepReport>);
        let mut best: Option<Best> = None;
        let mut tried = 0;
        let mut settled = 0;
        for rc in rounds {
            let source = GraphTensors::from_slots(&vec![src_graph.clone(); rc], &dev)?;
            let source_boxes = boxes_tensor(&vec![src_rows.clone(); rc], &dev)?;
            let anchors = boxes_tensor(&vec![anchor_rows.clone(); rc], &dev)?;

            // 1. Target graph.
            let mut graph_reports: Vec<StepReport> = Vec::new();
            let gopts = GraphSampleOptions {
                steps: opts.graph_steps.unwrap_or(gcfg.graph_sample_steps).clamp(1, gcfg.graph_steps),
                ..GraphSampleOptions::from_config(gcfg)
            };
            let gcond = self.condition(&self.graph_tok, gcfg.op_conditioning, &text, &gopv, &flags, rc)?;
            let keep_b = vec![keep.clone(); rc];
            let gmode = if preserve { GraphMode::Preserve(&keep_b) } else { GraphMode::Regenerate };
            let mut graphs = self.graph.sample(&source, &gcond, gmode, &gopts, &mut rng, &mut |r| {
                progress(EditProgress { stage: "graph", report: r.clone() });
                graph_reports.push(r);
            })?;
            if preserve {
                let fixed = graphs.iter_mut().map(|g| self.project_op(g, &src_graph, op, tslot)).filter(|&f| f).count();
                if fixed > 0 {
                    notes.push(format!("graph: the op's class was imposed on {fixed} of {rc} candidates"));
                }
            }

            // 2. Target layout.
            let mut layout_reports: Vec<StepReport> = Vec::new();
            let target = GraphTensors::from_slots(&graphs, &dev)?;
            let hold: Vec<Vec<[bool; BOX_DIM]>> = graphs
                .iter()
                .map(|g| {
                    (0..n)
                        .map(|s| {
                            let same_class = s < ns && g.classes[s] == src_graph.classes[s];
                            if preserve && keep[s] && same_class {
                                [true; BOX_DIM]
                            } else if preserve && Some(s) == tslot && same_class {
                                changed_dims(op).map(|ch| !ch)
                            } else {
                                [false; BOX_DIM]
                            }
                        })
                        .collect()
                })
                .collect();
            let boxes = if preserve && op.kind() == OpKind::Remove {
                source_boxes.clone()
            } else {
                let lopts = LayoutSampleOptions {
                    steps: opts.layout_steps.unwrap_or(lcfg.layout_sample_steps).clamp(1, lcfg.layout_train_steps),
                    sampler: if opts.ddpm { LayoutSamplerKind::Ddpm } else { LayoutSamplerKind::Ddim },
                    ..LayoutSampleOptions::from_config(lcfg)
                };
                let lcond = self.condition(&self.layout_tok, lcfg.op_conditioning, &text, &lopv, &flags, rc)?;
                let lmode = if preserve { LayoutMode::PreserveDims(&hold) } else { LayoutMode::Regenerate };
                self.layout.sample(&target, &source, &source_boxes, &anchors, &lcond, lmode, &lopts, &mut rng, &mut |r| {
                    progress(EditProgress { stage: "layout", report: r.clone() });
                    layout_reports.push(r);
                })?
            };
            let boxes: Vec<f32> = boxes.flatten_all()?.to_vec1::<f32>()?;

            // 3. Scenes; keep the first valid candidate, else the one with the fewest problems.
            for (ci, g) in graphs.iter().enumerate() {
                let rows: Vec<[f32; BOX_DIM]> = (0..n).map(|s| boxes[(ci * n + s) * BOX_DIM..][..BOX_DIM].try_into().unwrap()).collect();
                let (mut out, changed) = self.assemble(scene, op, g, &rows, &hold[ci], norm, tslot);
                if opts.settle {
                    if let Some(i) = changed.as_deref().and_then(|id| out.index_of(id)) {
                        if let Some(moved) = collision::settled(&out, i, SETTLE_MAX_SHIFT) {
                            out.objects[i] = moved;
                            settled += 1;
                        }
                    }
                }
                let bad = problems(&out, changed.as_deref());
                if best.as_ref().is_none_or(|b| bad < b.4) {
                    best = Some((tried + ci, ci, out, changed, bad, graph_reports.clone(), layout_reports.clone()));
                }
                if bad == 0 {
                    break;
                }
            }
            tried += rc;
            if best.as_ref().is_some_and(|b| b.4 == 0) {
                break;
            }
        }
        let (ci, local, out, changed, bad, graph_reports, layout_reports) = best.expect("at least one candidate");
        if settled > 0 {
            notes.push(format!("settle: {settled} candidate(s) moved clear of walls and furniture (≤ {SETTLE_MAX_SHIFT} m)"));
        }
        if bad > 0 {
            notes.push(format!("all {tried} candidates collide or leave the room; kept the one with the fewest problems ({bad})"));
        }
        let trace = self.trace(scene, &graph_reports, &layout_reports, local, &src_rows, norm);
        Ok(EditOutcome { scene: out, changed, notes, trace, candidate: ci, valid: bad == 0 })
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

    fn trace(&self, scene: &Scene, graph: &[StepReport], layout: &[StepReport], ci: usize, src_rows: &[Option<[f32; BOX_DIM]>], norm: &BoxNormalizer) -> Vec<TraceStep> {
        let cats = self.graph.config().room_type.categories();
        let mut out = Vec::new();
        let placeholder = |s: usize, class: u32, b: [f32; BOX_DIM]| -> Option<Object> {
            let cat = *cats.get(class as usize)?;
            let raw = norm.denormalize(&b);
            let mut o = scene.objects.get(s).cloned().unwrap_or(Object {
                id: format!("slot-{s}"),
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
        for r in graph {
            if let super::StepState::Graph { classes } = &r.state {
                let objects = classes[ci]
                    .iter()
                    .enumerate()
                    .filter_map(|(s, c)| c.and_then(|c| placeholder(s, c, src_rows.get(s).copied().flatten().unwrap_or([0.0; BOX_DIM]))))
                    .collect();
                out.push(TraceStep { stage: "graph", step: r.step, total: r.total, scene: Scene { objects, ..scene.clone() } });
            }
        }
        let last_classes: Vec<Option<u32>> = match graph.last().map(|r| &r.state) {
            Some(super::StepState::Graph { classes }) => classes[ci].clone(),
            _ => vec![None; src_rows.len()],
        };
        for r in layout {
            if let super::StepState::Layout { boxes, .. } = &r.state {
                let objects = boxes[ci]
                    .iter()
                    .enumerate()
                    .filter_map(|(s, b)| last_classes.get(s).copied().flatten().and_then(|c| placeholder(s, c, *b)))
                    .collect();
                out.push(TraceStep { stage: "layout", step: r.step, total: r.total, scene: Scene { objects, ..scene.clone() } });
            }
        }
        out
    }
}

/// Collisions involving the changed object plus objects outside the room (0 = valid).
fn problems(scene: &Scene, changed: Option<&str>) -> usize {
    let outside = collision::out_of_room(scene).len();
    let hits = match changed.and_then(|id| scene.index_of(id)) {
        Some(i) => collision::colliders_of(scene, i).len(),
        None => 0,
    };
    outside + hits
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

    fn bedroom() -> Scene {
        crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    fn ops() -> Vec<EditOp> {
        vec![
            EditOp::Translate { target: "desk-1".into(), direction: Direction::Left, distance: 0.5 },
            EditOp::Rotate { target: "wardrobe-1".into(), angle: 90.0 },
            EditOp::Scale { target: "nightstand-1".into(), factor: 1.2 },
            EditOp::Replace { target: "chair-1".into(), category: Category::Stool, description: String::new() },
            EditOp::Add {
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
                    let (a, b) = (s.get(target).unwrap(), out.scene.get(target).unwrap());
                    assert_eq!((a.size, a.yaw, a.position[1], a.position[2]), (b.size, b.yaw, b.position[1], b.position[2]), "a left move only changes x");
                }
                EditOp::Rotate { target, .. } => {
                    let (a, b) = (s.get(target).unwrap(), out.scene.get(target).unwrap());
                    assert_eq!((a.size, a.position), (b.size, b.position), "a rotate only turns");
                    // Settling on (it may also change which candidate wins): a rotate still keeps
                    // the size and height, moves at most SETTLE_MAX_SHIFT, and a valid outcome is
                    // inside the room.
                    let r = ed.edit(&s, &op, &EditOptions { settle: true, ..opts.clone() }, &mut |_| {}).unwrap();
                    let c = r.scene.get(target).unwrap();
                    let shift = ((c.position[0] - a.position[0]).powi(2) + (c.position[2] - a.position[2]).powi(2)).sqrt();
                    assert_eq!((c.size, c.position[1]), (a.size, a.position[1]));
                    assert!(shift <= SETTLE_MAX_SHIFT + 1e-4, "{shift}");
                    assert!(!r.valid || crate::scene::collision::inside_room(&r.scene.room, c));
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
