//! Evaluation of scene editors on held-out edit pairs (docs/FORMATS.md, "Measures"; issue 3 "Evaluation").
//!
//! * [`metrics`]: 3D IOU of yaw-rotated boxes, the paper's greedy matching, and the per-pair
//!   measures (IOU, S-IOU, symmetric IOU, edited-object IOU, untouched-object IOU, new
//!   collisions, new objects outside the room).
//! * [`Editor`]: anything that turns an edit pair's source into an output scene. Two references
//!   ship here: [`Identity`] (no edit at all) and [`Exact`] (the op applied geometrically with its
//!   true parameters). [`build_editor`] makes one by name; the model editor and the
//!   [`placer`] baseline plug in there.
//! * [`splits`]: the forced-conflict and hand-made-room splits beside the generated one.
//! * [`evaluate`]: runs editors over pairs and aggregates per op kind and overall into an
//!   [`EvalReport`] (markdown table and JSON).
//! * [`run`]: the `editroom eval` command: held-out split, editors, report files.

pub mod metrics;
pub mod placer;
pub mod report;
pub mod splits;

pub use metrics::{BoxedSimilarity, SceneScores, Similarity, greedy_match, iou_3d, score_pair};
pub use report::{EditorReport, EvalReport, PairScore, Row};

use std::path::{Path, PathBuf};
use std::time::Instant;



use crate::data::dataset::{self, GenerateOptions};
use crate::data::pairs::{DEFAULT_PAIRS_PER_SCENE, EditPair};
use crate::ops::{OpKind, Placement};
use crate::scene::{RoomType, Scene};

/// The seed of the held-out test split: training data uses small seeds (1, 2, …), never this.
pub const DEFAULT_TEST_SEED: u64 = 0x7E57_5EED;

/// The editors [`build_editor`] knows, in the order they are listed in help and errors.
pub const EDITOR_NAMES: &[&str] = &["identity", "exact", "placer", "model"];

/// A scene editor under evaluation: the pair's source scene and op/command in, a scene out.
pub trait Editor {
    fn name(&self) -> String;
    fn edit(&mut self, pair: &EditPair) -> Result<Scene, String>;
    /// The last edit's own sample of an add or replace, before any geometric fix (editors that
    /// sample; `None` for the rest).
    fn last_proposal(&self) -> Option<metrics::ProposalScore> {
        None
    }
}

/// The `identity` reference: returns the source unchanged (what "do nothing" scores).
#[derive(Debug, Clone, Default)]
pub struct Identity;

impl Editor for Identity {
    fn name(&self) -> String {
        "identity".into()
    }

    fn edit(&mut self, pair: &EditPair) -> Result<Scene, String> {
        Ok(pair.source.clone())
    }
}

/// The `exact` reference: the op applied geometrically with its true parameters; add and replace
/// take the new object's box from the target (an oracle: the best any editor can do).
#[derive(Debug, Clone, Default)]
pub struct Exact;

impl Editor for Exact {
    fn name(&self) -> String {
        "exact".into()
    }

    fn edit(&mut self, pair: &EditPair) -> Result<Scene, String> {
        let placement = match pair.kind {
            OpKind::Add | OpKind::Replace => {
                let id = pair.edited.as_deref().ok_or_else(|| format!("pair {}: no edited object", pair.id))?;
                let o = pair.target.get(id).ok_or_else(|| format!("pair {}: \"{id}\" is not in the target", pair.id))?;
                Some(Placement::of(o))
            }
            _ => None,
        };
        crate::ops::apply(&pair.source, &pair.op, placement.as_ref()).map(|r| r.scene).map_err(|e| e.to_string())
    }
}

/// How the model editor treats objects the op does not touch (see `model::editor`).
pub use crate::model::editor::EditMode;

/// What an editor is built with. The references ignore it; the model editor reads the room type
/// (which weights), the mode and the sampling seed.
#[derive(Debug, Clone, PartialEq)]
pub struct EditorOptions {
    pub room: RoomType,
    pub mode: EditMode,
    pub seed: u64,
    /// The model editor's weights (`assets/models` layout).
    pub models: PathBuf,
    /// Candidates per edit for the model editor.
    pub candidates: usize,
    /// `EditOptions::settle` for the model editor.
    pub settle: bool,
    /// `EditOptions::constraint_guidance` for the model editor.
    pub guide: bool,
}

impl EditorOptions {
    pub fn new(room: RoomType) -> EditorOptions {
        EditorOptions { room, mode: EditMode::default(), seed: 0, models: crate::model::bundle::models_dir(), candidates: 4, settle: true, guide: true }
    }
}

/// The diffusion editor (`model`): each pair's op, as the planner would hand it over, through
/// the target-graph and target-layout models. Pair `i` is sampled with seed `seed + i`.
pub struct ModelEditor {
    models: crate::model::bundle::Models,
    opts: crate::model::editor::EditOptions,
    count: u64,
    proposal: Option<metrics::ProposalScore>,
}

impl ModelEditor {
    pub fn new(opts: &EditorOptions) -> Result<ModelEditor, String> {
        let mut models = crate::model::bundle::Models::load(&opts.models).map_err(|e| e.to_string())?;
        models.editor(opts.room).map_err(|e| e.to_string())?;
        let e = crate::model::editor::EditOptions { mode: opts.mode, seed: opts.seed, candidates: opts.candidates, settle: opts.settle, constraint_guidance: opts.guide, ..Default::default() };
        Ok(ModelEditor { models, opts: e, count: 0, proposal: None })
    }
}

impl Editor for ModelEditor {
    fn name(&self) -> String {
        "model".into()
    }

    fn edit(&mut self, pair: &EditPair) -> Result<Scene, String> {
        let opts = crate::model::editor::EditOptions { seed: self.opts.seed.wrapping_add(self.count), ..self.opts.clone() };
        self.count += 1;
        // A failed edit has no proposal: never the previous pair's.
        self.proposal = None;
        let out = self.models.edit_all(&pair.source, std::slice::from_ref(&pair.op), &opts, &mut |_| {}).map_err(|e| e.to_string())?;
        let last = out.into_iter().last().ok_or_else(|| "no outcome".to_string())?;
        let r = &last.report;
        let category = match &pair.op {
            crate::ops::EditOp::Add { category, .. } | crate::ops::EditOp::Replace { category, .. } => Some(*category),
            _ => None,
        };
        self.proposal = r.proposal.as_ref().zip(r.moved_from_proposal).zip(category).map(|((p, moved), category)| {
            let proposal = crate::scene::Object { id: "proposal".into(), category, description: String::new(), asset: None, position: p.position, size: p.size, yaw: p.yaw };
            metrics::ProposalScore { proposal, moved }
        });
        // As `editroom edit` does: no free result is no result (exit 3).
        if !last.valid {
            return Err(format!("no feasible result: {}", last.report.message));
        }
        Ok(last.scene)
    }

    fn last_proposal(&self) -> Option<metrics::ProposalScore> {
        self.proposal.clone()
    }
}

/// Makes the editor called `name` (one of [`EDITOR_NAMES`]).
pub fn build_editor(name: &str, opts: &EditorOptions) -> Result<Box<dyn Editor>, String> {
    match name {
        "identity" => Ok(Box::new(Identity)),
        "exact" => Ok(Box::new(Exact)),
        "placer" => Ok(Box::new(placer::Placer)),
        "model" => Ok(Box::new(ModelEditor::new(opts)?)),
        _ => Err(format!("unknown editor \"{name}\" (expected one of: {})", EDITOR_NAMES.join(", "))),
    }
}

/// The description similarity for S-IOU: the cosine of the two descriptions' all-MiniLM-L6-v2
/// embeddings. Known descriptions (every furniture and catalog description) come from the
/// bundled feature table, which MiniLM computed; others need the MiniLM encoder installed
/// (`EDITROOM_MINILM_DIR`), else that pair's similarity is absent. Returns the similarity and a
/// note saying which was used.
pub fn description_similarity() -> (BoxedSimilarity, String) {
    use crate::model::features::{cosine, DescriptionFeatures};
    use std::cell::RefCell;
    use std::collections::HashMap;
    let table = DescriptionFeatures::embedded();
    let encoder = crate::model::minilm::MiniLm::load_installed().ok().flatten();
    let note = match &encoder {
        Some(m) => format!("S-IOU: MiniLM embeddings (bundled table of {} descriptions; others encoded by the MiniLM in {})", table.len(), m.dir().display()),
        None => format!(
            "S-IOU: MiniLM embeddings from the bundled table of {} descriptions; the MiniLM encoder is not installed, so pairs with other descriptions have no S-IOU",
            table.len()
        ),
    };
    let cache: RefCell<HashMap<String, Option<Vec<f32>>>> = RefCell::new(HashMap::new());
    let feature = move |text: &str| -> Option<Vec<f32>> {
        if let Some(f) = table.get(text) {
            return Some(f.to_vec());
        }
        let enc = encoder.as_ref()?;
        cache.borrow_mut().entry(text.to_string()).or_insert_with(|| enc.embed_one(text).ok()).clone()
    };
    (Box::new(move |a: &str, b: &str| Some(cosine(&feature(a)?, &feature(b)?))), note)
}

/// Runs every editor on every pair and aggregates the measures per op kind and overall. An
/// editor error counts in `failed` and the pair is scored with the source scene as the output.
/// `progress(done, total)` is called once with `done = 0` and after each edit
/// (`total = pairs × editors`).
pub fn evaluate(
    pairs: &[EditPair],
    editors: &mut [&mut dyn Editor],
    similarity: Option<Similarity<'_>>,
    progress: &mut dyn FnMut(usize, usize),
) -> EvalReport {
    let total = pairs.len() * editors.len();
    progress(0, total);
    let mut done = 0;
    let mut reports = Vec::with_capacity(editors.len());
    for editor in editors.iter_mut() {
        let mut scores = Vec::with_capacity(pairs.len());
        for pair in pairs {
            let start = Instant::now();
            let result = editor.edit(pair);
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let (failed, error) = (result.is_err(), result.as_ref().err().cloned());
            let mut scored = match &result {
                Ok(s) => score_pair(pair, s, similarity),
                Err(_) => score_pair(pair, &pair.source, similarity),
            };
            if let Some(p) = editor.last_proposal() {
                (scored.proposal_relation_ok, scored.moved_from_proposal) = metrics::proposal_scores(pair, &p);
            }
            scores.push(PairScore { pair: pair.id.clone(), kind: pair.kind, failed, error, ms, scores: scored });
            done += 1;
            progress(done, total);
        }
        reports.push(EditorReport::from_scores(editor.name(), scores));
    }
    EvalReport::new(pairs.len(), reports)
}

/// Generates the held-out split: `room` scenes from `seed` into `dir` (a new or earlier dataset
/// folder), enough of them for `pairs` edit pairs, and returns the first `pairs` pairs (every
/// scene contributes all six kinds, so any prefix is balanced). `progress(done, total)` counts
/// scenes.
pub fn generate_test_split(
    room: RoomType,
    pairs: usize,
    seed: u64,
    dir: &Path,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<EditPair>, String> {
    if pairs == 0 {
        return Err("--pairs must be at least 1".into());
    }
    let mut scenes = pairs.div_ceil(DEFAULT_PAIRS_PER_SCENE) + 1;
    loop {
        let summary = dataset::generate(GenerateOptions::new(room, scenes, seed), dir, progress).map_err(|e| e.to_string())?;
        if summary.pairs >= pairs {
            break;
        }
        if summary.pairs == 0 || scenes > 1_000_000 {
            return Err(format!("{scenes} {room} scenes gave only {} edit pairs", summary.pairs));
        }
        // Rooms that offered fewer edits: grow by the shortfall at the measured rate, plus margin.
        let per_scene = summary.pairs as f64 / scenes as f64;
        scenes += ((pairs - summary.pairs) as f64 / per_scene).ceil() as usize + 1;
    }
    dataset::read_pairs(dir)
        .map_err(|e| e.to_string())?
        .take(pairs)
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())
}

/// The settings of `editroom eval`.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalArgs {
    pub room: RoomType,
    pub pairs: usize,
    pub seed: u64,
    pub mode: EditMode,
    pub editors: Vec<String>,
    pub out: PathBuf,
    pub models: PathBuf,
    pub candidates: usize,
    pub settle: bool,
    /// Hand-made rooms to evaluate beside the generated split (`tests/data/rooms`).
    pub rooms: Option<PathBuf>,
    /// Forced-conflict cases (0: none).
    pub conflicts: usize,
    /// The model editor samples adds with the constraint guidance.
    pub guide: bool,
}

/// The folder under `out` the held-out split is generated into.
pub const TEST_DATA_DIR: &str = "test-data";
pub const MARKDOWN_FILE: &str = "eval.md";
pub const JSON_FILE: &str = "eval.json";

/// `editroom eval`: builds the editors, generates the held-out split into `OUT/test-data`, runs
/// the editors, writes `OUT/eval.md` and `OUT/eval.json` (atomically) and returns the report.
/// `progress(stage, done, total)` reports the stages "generating" (scenes) and "evaluating"
/// (edits).
pub fn run(args: &EvalArgs, progress: &mut dyn FnMut(&str, usize, usize)) -> Result<EvalReport, String> {
    if args.editors.is_empty() {
        return Err("no editors to evaluate (--editors identity,exact,…)".into());
    }
    let opts = EditorOptions { room: args.room, mode: args.mode, seed: args.seed, models: args.models.clone(), candidates: args.candidates, settle: args.settle, guide: args.guide };
    let mut editors: Vec<Box<dyn Editor>> = args.editors.iter().map(|n| build_editor(n.trim(), &opts)).collect::<Result<_, _>>()?;
    let data = args.out.join(TEST_DATA_DIR);
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let pairs = generate_test_split(args.room, args.pairs, args.seed, &data, &mut |d, t| progress("generating", d, t))?;
    let (similarity, note) = description_similarity();
    let (similarity, note) = (Some(similarity), Some(note));
    let mut refs: Vec<&mut dyn Editor> = editors.iter_mut().map(|e| -> &mut dyn Editor { &mut **e }).collect();
    let mut report = evaluate(&pairs, &mut refs, similarity.as_deref(), &mut |d, t| progress("evaluating", d, t));
    report.settings.insert("room".into(), args.room.to_string());
    report.settings.insert("seed".into(), format!("{:#x}", args.seed));
    report.settings.insert("mode".into(), args.mode.to_string());
    report.settings.insert("settle".into(), if args.settle { "on" } else { "off" }.into());
    report.settings.insert("test data".into(), data.display().to_string());
    report.notes.extend(note);
    let mut extra = String::new();
    for (name, title, split) in side_splits(args, &pairs)? {
        if split.is_empty() {
            continue;
        }
        let mut refs: Vec<&mut dyn Editor> = editors.iter_mut().map(|e| -> &mut dyn Editor { &mut **e }).collect();
        let mut r = evaluate(&split, &mut refs, None, &mut |d, t| progress(name, d, t));
        r.settings = report.settings.clone();
        extra += &format!("\n## {title}\n\n{}", r.to_markdown().split_once("\n\n").map_or(String::new(), |x| x.1.to_string()));
        let path = args.out.join(format!("{name}.json"));
        crate::atomic_file::write_atomic(&path, r.to_json().as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    write_report(&report, &args.out, &extra)?;
    Ok(report)
}

/// The forced-conflict and hand-made-room splits (name, title, pairs) the arguments ask for.
fn side_splits(args: &EvalArgs, pairs: &[EditPair]) -> Result<Vec<(&'static str, String, Vec<EditPair>)>, String> {
    let mut out = Vec::new();
    if args.conflicts > 0 {
        let split = splits::forced_conflicts(pairs, args.conflicts, args.seed);
        out.push(("conflicts", format!("Forced conflicts ({} ops whose exact result collides or leaves the room; target = the source)", split.len()), split));
    }
    // Edit quality by floor shape: L-shaped (and other polygon) floors beside rectangles.
    let (shaped, rectangular): (Vec<EditPair>, Vec<EditPair>) = pairs.iter().cloned().partition(|p| !is_rectangle(&p.source.room));
    if !shaped.is_empty() {
        out.push(("floor_shaped", format!("L-shaped floors ({} ops)", shaped.len()), shaped));
        out.push(("floor_rectangular", format!("Rectangular floors ({} ops)", rectangular.len()), rectangular));
    }
    if let Some(dir) = &args.rooms {
        let split = splits::handmade(dir, args.room, args.seed)?;
        out.push(("handmade", format!("Hand-made rooms ({}, {} ops; adds: target = the source)", dir.display(), split.len()), split));
    }
    Ok(out)
}

/// Whether the floor is the plain rectangle of the room's size.
fn is_rectangle(room: &crate::scene::Room) -> bool {
    let p = room.floor_polygon();
    let (hx, hz) = (room.size[0] / 2.0, room.size[2] / 2.0);
    p.len() == 4 && p.iter().all(|q| ((q[0].abs() - hx).abs() < 1e-4) && ((q[1].abs() - hz).abs() < 1e-4))
}

/// Writes `dir/eval.md` (with `extra` markdown after the main table) and `dir/eval.json`
/// atomically.
pub fn write_report(report: &EvalReport, dir: &Path, extra: &str) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (name, text) in [(MARKDOWN_FILE, report.to_markdown() + extra), (JSON_FILE, report.to_json())] {
        let path = dir.join(name);
        crate::atomic_file::write_atomic(&path, text.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Failing;
    impl Editor for Failing {
        fn name(&self) -> String {
            "failing".into()
        }
        fn edit(&mut self, _: &EditPair) -> Result<Scene, String> {
            Err("no model".into())
        }
    }

    #[test]
    fn references_on_a_small_split() {
        let dir = tempfile::tempdir().unwrap();
        let pairs = generate_test_split(RoomType::Bedroom, 30, DEFAULT_TEST_SEED, &dir.path().join("d"), &mut |_, _| {}).unwrap();
        assert_eq!(pairs.len(), 30);
        let (mut id, mut ex, mut fail) = (Identity, Exact, Failing);
        let mut editors: Vec<&mut dyn Editor> = vec![&mut id, &mut ex, &mut fail];
        let mut calls = 0;
        let sim = |a: &str, b: &str| Some(if a == b { 1.0f32 } else { 0.0 });
        let r = evaluate(&pairs, &mut editors, Some(&sim), &mut |_, t| {
            assert_eq!(t, 90);
            calls += 1;
        });
        assert_eq!(calls, 91);
        let exact = r.editor("exact").unwrap();
        for row in &exact.rows {
            assert_eq!(row.failed, 0);
            assert!(row.iou.unwrap() > 0.999 && row.symmetric_iou.unwrap() > 0.999, "{row:?}");
            assert!(row.edited_iou.unwrap() > 0.999 && row.untouched_iou.unwrap() == 1.0, "{row:?}");
            assert!(row.s_iou.unwrap() > 0.999);
            assert_eq!((row.collision_rate, row.out_of_room_rate), (Some(0.0), Some(0.0)));
        }
        let ident = r.editor("identity").unwrap();
        assert!(ident.row("translate").unwrap().edited_iou.unwrap() < 0.9);
        assert_eq!(ident.row("remove").unwrap().edited_iou, Some(0.0));
        assert_eq!(ident.row("add").unwrap().edited_iou, Some(0.0));
        assert_eq!(ident.row("overall").unwrap().untouched_iou, Some(1.0));
        // A failing editor is counted and scored like identity.
        let f = r.editor("failing").unwrap();
        assert_eq!(f.row("overall").unwrap().failed, 30);
        assert_eq!(f.row("overall").unwrap().iou, ident.row("overall").unwrap().iou);
        assert!(f.pairs.iter().all(|p| p.error.as_deref() == Some("no model")));

        let md = r.to_markdown();
        assert!(md.contains("| translate | identity |") && md.contains("| **overall** | exact |"), "{md}");
        let back: EvalReport = serde_json::from_str(&r.to_json()).unwrap();
        assert_eq!(back.editors.len(), 3);
        let rows = &back.editor("exact").unwrap().rows;
        assert_eq!(rows.iter().map(|r| (r.kind.clone(), r.count)).collect::<Vec<_>>(), exact.rows.iter().map(|r| (r.kind.clone(), r.count)).collect::<Vec<_>>());
        assert_eq!(back.editor("failing").unwrap().pairs.len(), 30);
    }

    #[test]
    fn editor_names_and_modes() {
        let opts = EditorOptions::new(RoomType::Bedroom);
        for n in EDITOR_NAMES {
            assert_eq!(build_editor(n, &opts).unwrap().name(), *n);
        }
        let e = build_editor("oracle", &opts).err().unwrap();
        assert!(e.contains("identity, exact"), "{e}");
        assert_eq!("regenerate".parse::<EditMode>(), Ok(EditMode::Regenerate));
        assert!("fast".parse::<EditMode>().is_err());
        assert_eq!(EditMode::default().to_string(), "preserve");
    }
}
