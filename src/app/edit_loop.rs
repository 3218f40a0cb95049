//! The editing loop: chat actions become worker jobs; worker events become chat messages,
//! timeline steps and, for a finished edit, one history step. A result for a document
//! revision that is no longer current is offered, not applied; a result that collides is never
//! applied without the designer's say-so.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;
use std::time::Instant;

use super::chat::{Card, ChatAction, ChatPanel, Chip, Choice, Entry};
use super::command::{Command, CommandSender};
use super::document::Document;
use super::view::ViewState;
use super::thumbnails::Thumbnailer;
use super::timeline::{Overlay, Timeline};
use super::worker::{Event, Job, JobInput, ModelRunner, PlannerSetting, Variant, Worker};
use crate::catalog::Catalog;
use crate::model::editor::{EditOptions, TraceStep};
use crate::project::{NodeInfo, Origin};
use crate::ops::conflict::{exact_numeric, is_free, WALL};
use crate::ops::EditOp;
use crate::scene::Scene;

/// A job on the worker, as the app tracks it.
struct Running {
    id: u64,
    command: String,
    /// The chat entry of the designer's message (the job's messages follow it).
    first_entry: usize,
    /// The editor settings the job ran with, for its history node.
    settings: String,
    source: Scene,
    ops: Vec<EditOp>,
    /// Variants asked for (the worker may find fewer distinct ones).
    asked: usize,
    /// "op 2/3 · layout step 9/15", for the status bar and the status file.
    stage: &'static str,
    step: usize,
    total: usize,
}

/// A finished edit whose result message still offers choices.
struct Finished {
    source: Scene,
    ops: Vec<EditOp>,
    variants: Vec<Variant>,
    command: String,
    /// The chat lines of the job, stored with the node its result becomes.
    chat: Vec<String>,
    settings: String,
    /// The result was applied as the message was posted (a choice replaces it).
    applied: bool,
}

impl Finished {
    /// What the history tree records of a result of this command.
    fn node(&self, seed: Option<u64>) -> NodeInfo {
        let mut info = NodeInfo::new(Origin::Chat, format!("chat: {}", self.command));
        info.command = Some(self.command.clone());
        info.plan = self.ops.clone();
        info.seed = seed;
        info.settings = Some(format!("{}, {} variant(s)", self.settings, self.variants.len().max(1)));
        info
    }
}

pub struct EditLoop {
    worker: Worker,
    pub chat: ChatPanel,
    pub timeline: Timeline,
    running: Option<Running>,
    finished: HashMap<usize, Finished>,
    next_seed: u64,
    /// Every command uses this seed (Settings: fixed seed); else `next_seed` counts up.
    fixed_seed: Option<u64>,
    /// How the models edit (Settings).
    edit: EditOptions,
    planner: PlannerSetting,
    wake: Arc<dyn Fn() + Send + Sync>,
    thumbnails: Thumbnailer,
    /// The last finished edit's trace, until its result becomes a node.
    last_trace: Option<(Scene, Vec<(usize, TraceStep)>)>,
    /// The traces of the last few chat nodes (older ones can be recomputed from their seed).
    traces: VecDeque<(usize, Scene, Vec<(usize, TraceStep)>)>,
}

/// Chat nodes whose denoising trace is kept in memory.
const KEPT_TRACES: usize = 5;

/// One line per op plan: "translate double_bed-1 left 0.50 m".
fn chip(op: &EditOp) -> Chip {
    let label = match op {
        EditOp::Translate { target, direction, distance } => format!("translate {target} {} {distance:.2} m", direction.name()),
        EditOp::Rotate { target, angle } => format!("rotate {target} {angle:.0}°"),
        EditOp::Scale { target, factor } => format!("scale {target} ×{factor:.2}"),
        EditOp::Replace { target, category, .. } => format!("replace {target} with a {}", category.label()),
        EditOp::Add { category, relation, reference, .. } => format!("add a {} {} {reference}", category.label(), relation.name()),
        EditOp::Remove { target } => format!("remove {target}"),
    };
    let target = match op {
        EditOp::Add { reference, .. } => Some(reference.clone()),
        _ => op.target().map(str::to_string),
    };
    Chip { label, target }
}

/// `command` with the first occurrence of `mention` (case-insensitive) replaced by `id`.
pub fn answer(command: &str, mention: &str, id: &str) -> String {
    let lower = command.to_lowercase();
    match lower.find(&mention.to_lowercase()) {
        Some(i) if command.is_char_boundary(i) && command.is_char_boundary(i + mention.len()) => format!("{}{id}{}", &command[..i], &command[i + mention.len()..]),
        _ => format!("{command} ({id})"),
    }
}

impl EditLoop {
    /// The worker with the bundled models and `planner`; `note` (why a planner asked for is
    /// not used) opens the chat.
    pub fn new(wake: Arc<dyn Fn() + Send + Sync>, planner: PlannerSetting, note: Option<String>) -> EditLoop {
        let runner = Box::new(ModelRunner::with_planner(crate::model::bundle::models_dir(), planner.clone()));
        let mut chat = ChatPanel::default();
        if let Some(n) = note {
            chat.push(Entry::Error(n));
        }
        let seed = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() % 100_000).unwrap_or(1);
        EditLoop {
            worker: Worker::spawn(runner, wake.clone()),
            chat,
            timeline: Timeline::default(),
            running: None,
            finished: HashMap::new(),
            next_seed: seed,
            fixed_seed: None,
            edit: EditOptions::default(),
            planner,
            wake: wake.clone(),
            thumbnails: Thumbnailer::spawn(wake),
            last_trace: None,
            traces: VecDeque::new(),
        }
    }

    /// The result of the last edit became history node `node`: keep its trace with it.
    pub fn keep_trace(&mut self, node: usize) {
        if let Some((source, steps)) = self.last_trace.take() {
            self.traces.retain(|(n, ..)| *n != node);
            self.traces.push_back((node, source, steps));
            while self.traces.len() > KEPT_TRACES {
                self.traces.pop_front();
            }
        }
    }

    /// The timeline shows node `node`'s trace when it is kept, else nothing.
    pub fn show_trace_of(&mut self, node: usize) {
        if self.busy() {
            return;
        }
        match self.traces.iter().find(|(n, ..)| *n == node) {
            Some((_, source, steps)) => self.timeline.load(source.clone(), steps.clone()),
            None => self.timeline.abandon(),
        }
    }

    /// The planner the worker asks.
    pub fn planner(&self) -> &PlannerSetting {
        &self.planner
    }

    /// Takes the settings that concern the editing loop. A new planner starts a new worker
    /// (the models load again at its first job); it waits while a job runs.
    pub fn configure(&mut self, s: &super::settings::Settings, planner: PlannerSetting) -> Result<(), String> {
        self.edit = s.edit_options();
        self.fixed_seed = s.seed;
        self.chat.variants = s.variants;
        if planner != self.planner {
            if self.busy() {
                return Err("the planner changes once the running edit is done; apply the settings again then".into());
            }
            let runner = Box::new(ModelRunner::with_planner(crate::model::bundle::models_dir(), planner.clone()));
            self.worker = Worker::spawn(runner, self.wake.clone());
            self.planner = planner;
        }
        Ok(())
    }

    /// What the 3D view should show over the scene: the variant card under the pointer, else
    /// the timeline's step, if any.
    pub fn shown(&self) -> Option<Overlay> {
        let hovered = self.chat.hovered_variant.and_then(|(m, k)| self.finished.get(&m)?.variants.get(k));
        match hovered {
            Some(v) => Some(Overlay { scene: v.scene.clone(), ghosts: Vec::new(), labels: Vec::new() }),
            None => self.timeline.shown(),
        }
    }

    /// The chat of another branch (after undo, redo or a checkout): its stored messages; the
    /// choices of results shown before are gone with them.
    pub fn show_branch(&mut self, lines: Vec<String>) {
        self.chat.show_notes(lines);
        self.finished.clear();
        // A job still running stays in view; its node keeps its own messages only, not the
        // branch's (those are stored with the nodes they belong to).
        if let Some(r) = self.running.as_mut() {
            r.first_entry = self.chat.push(Entry::User(r.command.clone()));
            self.chat.working(format!("{}…", r.stage), None);
        }
    }

    pub fn busy(&self) -> bool {
        self.running.is_some()
    }

    /// `(state, stage, step, total)` of the running job, for the status file.
    pub fn job_state(&self) -> (&'static str, &'static str, usize, usize) {
        match &self.running {
            Some(r) => ("running", r.stage, r.step, r.total),
            None => ("idle", "", 0, 0),
        }
    }

    pub fn cancel(&mut self) {
        self.worker.cancel();
    }

    /// Runs `command` again on the checked-out node with a seed other than `seed`.
    pub fn rerun(&mut self, doc: &Document, view: &ViewState, command: String, seed: Option<u64>) {
        if self.busy() {
            self.chat.push(Entry::Error("an edit is running; re-run it when it is done".into()));
            return;
        }
        // Another seed for this job only: a fixed seed in the settings stays as it is.
        let mut next = self.next_seed();
        if seed == Some(next) {
            next = next.wrapping_add(1);
        }
        self.chat.push(Entry::User(command.clone()));
        let input = JobInput::Command { text: command.clone(), selection: view.selection().map(str::to_string) };
        self.submit_input(doc, command, input, next);
    }

    /// The seed the next command gets: the fixed one from the settings, else a new one.
    fn next_seed(&self) -> u64 {
        self.fixed_seed.unwrap_or(self.next_seed)
    }

    fn submit(&mut self, doc: &Document, view: &ViewState, command: String) {
        let input = JobInput::Command { text: command.clone(), selection: view.selection().map(str::to_string) };
        let seed = self.next_seed();
        self.submit_input(doc, command, input, seed);
    }

    /// Starts a job for `command` (what the chat and the history call it) with `input`.
    fn submit_input(&mut self, doc: &Document, command: String, input: JobInput, seed: u64) {
        let job = Job {
            id: 0,
            revision: doc.revision(),
            scene: doc.committed().clone(),
            input,
            seed,
            variants: self.chat.variants.clamp(1, 4),
            edit: self.edit.clone(),
        };
        self.next_seed += 1;
        let (source, asked) = (job.scene.clone(), job.variants);
        match self.worker.submit(job) {
            Ok(id) => {
                let first_entry = self.chat.entries().len().saturating_sub(1);
                let e = &self.edit;
                let settings = format!("mode {:?}, graph steps {:?}, layout steps {:?}, candidates {}, guidance {:?}", e.mode, e.graph_steps, e.layout_steps, e.candidates, e.guidance);
                self.running = Some(Running { id, command, first_entry, settings, source, asked, ops: Vec::new(), stage: "planning", step: 0, total: 0 });
                self.chat.working("planning…".into(), None);
            }
            Err(e) => {
                self.chat.push(Entry::Error(e));
            }
        }
    }

    /// Carries out what the chat asked for.
    pub fn act(&mut self, doc: &Document, view: &ViewState, tx: &CommandSender, actions: Vec<ChatAction>) {
        for a in actions {
            match a {
                ChatAction::Send(text) => {
                    self.chat.push(Entry::User(text.clone()));
                    self.submit(doc, view, text);
                }
                ChatAction::Confirm { command, ops } => {
                    self.chat.push(Entry::User(format!("{command} (yes: apply the plan)")));
                    let seed = self.next_seed();
                    self.submit_input(doc, command, JobInput::Ops(ops), seed);
                }
                ChatAction::Pick { command, mention, id } => {
                    let text = answer(&command, &mention, &id);
                    self.chat.push(Entry::User(text.clone()));
                    self.submit(doc, view, text);
                }
                ChatAction::Select(id) => tx.send(Command::Select(Some(id))),
                ChatAction::Cancel => self.cancel(),
                ChatAction::Choose { message, choice } => self.choose(doc, tx, message, choice),
            }
        }
    }

    /// Reads the worker's events (never waits).
    pub fn pump(&mut self, doc: &Document, catalog: &Arc<Catalog>, tx: &CommandSender) {
        for (key, picture) in self.thumbnails.poll() {
            match picture {
                Ok(img) => self.chat.add_thumbnail(key, img),
                Err(e) => tracing::warn!("no variant picture: {e}"),
            }
        }
        for e in self.worker.poll() {
            let Some(r) = self.running.as_mut().filter(|r| r.id == e.job()) else { continue };
            match e {
                Event::Planned { ops, planner, notes, .. } => {
                    self.chat.end_working();
                    self.chat.push(Entry::Plan { chips: ops.iter().map(chip).collect(), planner, notes });
                    r.ops = ops;
                    self.timeline.start(r.source.clone());
                }
                Event::Progress { variant, variants, op, ops, stage, step, total, .. } => {
                    (r.stage, r.step, r.total) = (stage, step, total);
                    let v = if variants > 1 { format!("variant {}/{variants} · ", variant + 1) } else { String::new() };
                    let text = format!("{v}op {}/{ops} · {stage} step {step}/{total}", op + 1);
                    tx.send(Command::Status(text.clone()));
                    // Each op is a graph stage then a layout stage; each variant all the ops.
                    let per_op = if stage == "graph" { 0.0 } else { 0.5 } + 0.5 * step as f32 / total.max(1) as f32;
                    let done = (variant * ops + op) as f32 + per_op;
                    self.chat.working(text, Some(done / (variants * ops).max(1) as f32));
                }
                Event::Step { op, step, .. } => self.timeline.live_step(op, *step),
                Event::Done { revision, variants, ms, .. } => {
                    let r = self.running.take().expect("matched above");
                    self.done(doc, catalog, tx, r, revision, variants, ms);
                }
                Event::Confirm { ops, reason, .. } => {
                    let r = self.running.take().expect("matched above");
                    self.chat.end_working();
                    self.timeline.abandon();
                    self.chat.push(Entry::Unconfirmed { command: r.command, chips: ops.iter().map(chip).collect(), ops, reason, decided: false });
                }
                Event::Ambiguous { mention, candidates, message, .. } => {
                    let r = self.running.take().expect("matched above");
                    self.chat.end_working();
                    self.timeline.abandon();
                    self.chat.push(Entry::Question { command: r.command, mention, candidates, prompt: message });
                }
                Event::Failed { error, .. } => {
                    self.running = None;
                    self.chat.end_working();
                    self.timeline.abandon();
                    self.chat.push(Entry::Error(error));
                }
                Event::Cancelled { .. } => {
                    self.running = None;
                    self.chat.end_working();
                    self.timeline.abandon();
                    self.chat.push(Entry::Error("cancelled; the room is as it was".into()));
                    tx.send(Command::Status("edit cancelled".into()));
                }
            }
        }
    }

    fn done(&mut self, doc: &Document, catalog: &Arc<Catalog>, tx: &CommandSender, r: Running, revision: u64, variants: Vec<Variant>, ms: f64) {
        self.chat.end_working();
        let Some(first) = variants.first() else { return };
        self.timeline.finish(first.trace.clone());
        let current = revision == doc.revision() && !doc.previewing();
        let footer = format!("{:.2} s · seed {}{}{}", ms / 1e3, first.seed, variants_note(variants.len(), r.asked), how_ran(&first.trace));
        let (lines, choices, cards) = if variants.len() > 1 { offer_variants(&variants, current) } else { offer_result(&r, first, current) };
        let i = self.chat.push(Entry::Result { lines, footer, choices, cards: cards.clone(), decided: false });
        if !cards.is_empty() {
            for (k, v) in variants.iter().enumerate() {
                self.thumbnails.request((i, k), v.scene.clone(), v.changed.iter().flatten().cloned().collect(), catalog.clone());
            }
        }
        let chat = self.chat.entries()[r.first_entry.min(i)..].iter().map(Entry::text).collect();
        let applied = current && variants.len() == 1 && first.feasible();
        let f = Finished { source: r.source, ops: r.ops, command: r.command, chat, settings: r.settings, applied, variants };
        // Only an applied result makes a node now (a choice later sets its own trace).
        self.last_trace = applied.then(|| (f.source.clone(), f.variants[0].trace.clone()));
        if applied {
            let v = &f.variants[0];
            let select = v.changed.iter().flatten().last().cloned();
            tx.send(Command::ApplyScene { scene: v.scene.clone(), info: f.node(Some(v.seed)), chat: f.chat.clone(), select, supersedes: None });
        }
        self.finished.insert(i, f);
        self.chat.focus();
    }

    fn choose(&mut self, doc: &Document, tx: &CommandSender, message: usize, choice: Choice) {
        let Some(f) = self.finished.get(&message) else { return };
        let chosen = match choice {
            Choice::Variant(k) => f.variants.get(k),
            _ => f.variants.first(),
        };
        let (seed, trace) = (chosen.map(|v| v.seed), chosen.map(|v| (f.source.clone(), v.trace.clone())));
        let scene = match choice {
            Choice::Keep => None,
            Choice::Exact => exact_scene(&f.source, &f.ops),
            Choice::MoveObstacle => f.variants.first().and_then(|v| moved_with_obstacle(&f.source, &f.ops, v)),
            Choice::ApplyStale => f.variants.first().map(|v| rebase(&f.source, &v.scene, doc.committed())),
            // Onto the room as it is now, keeping what the designer did while it ran (variant
            // cards come only with several variants, so none was applied).
            Choice::Variant(k) => f.variants.get(k).map(|v| rebase(&f.source, &v.scene, doc.committed())),
        };
        if let Some(s) = scene {
            // The node this makes keeps the trace of the variant it came from.
            self.last_trace = trace;
            let (mut info, mut chat) = (f.node(seed), f.chat.clone());
            let result_label = info.label.clone();
            if let Some(done) = chosen_outcome(choice, &f.ops, &f.source, &s) {
                info.label = format!("{result_label} ; {done}");
                chat.push(done.clone());
                self.chat.push(Entry::Note(done));
            }
            // Replaces the applied result (if it is still the current step) rather than stack on it.
            tx.send(Command::ApplyScene { scene: s, info, chat, select: None, supersedes: f.applied.then_some(result_label) });
        }
        // The variants not picked are dropped.
        if let (Choice::Variant(k), Some(f)) = (choice, self.finished.get_mut(&message))
            && k < f.variants.len()
        {
            f.variants = vec![f.variants.swap_remove(k)];
        }
        self.chat.decide(message);
    }
}

/// One result (applied by the caller when it is free and the room did not change meanwhile):
/// its lines, and the conflict choices when it was not carried out as said.
fn offer_result(r: &Running, v: &Variant, current: bool) -> (Vec<String>, Vec<(Choice, String)>, Vec<Card>) {
    let lines: Vec<String> = v.reports.iter().map(|x| x.message.clone()).collect();
    let mut choices = Vec::new();
    if !current {
        choices.push((Choice::ApplyStale, "the room changed meanwhile: apply anyway".to_string()));
        return (lines, choices, Vec::new());
    }
    if v.reports.iter().any(|x| !x.obstacles.is_empty()) {
        if v.feasible() {
            choices.push((Choice::Keep, "keep this result".into()));
        }
        if exact_scene(&r.source, &r.ops).is_some() {
            choices.push((Choice::Exact, "apply exactly as asked (overlapping)".into()));
        }
        if moved_with_obstacle(&r.source, &r.ops, v).is_some() {
            choices.push((Choice::MoveObstacle, "also move what is in the way".into()));
        }
    }
    (lines, choices, Vec::new())
}

/// Several variants: nothing is applied; each is a card to pick (with its picture).
fn offer_variants(variants: &[Variant], current: bool) -> (Vec<String>, Vec<(Choice, String)>, Vec<Card>) {
    let cards = variants.iter().map(|v| Card { seed: v.seed, lines: v.reports.iter().map(|x| x.message.clone()).collect(), numbers: key_numbers(v) }).collect();
    let mut lines = vec![format!("{} variants: hover to see one in 3D, click to keep it", variants.len())];
    if !current {
        lines.push("the room changed meanwhile: picking one applies it anyway".into());
    }
    (lines, Vec::new(), cards)
}

/// Where each piece the variant changed stands ("nightstand-3: 0.42 m right of wardrobe-1,
/// facing it"), for its card.
fn key_numbers(v: &Variant) -> Vec<String> {
    let changed = v.changed.iter().flatten().filter_map(|id| v.scene.get(id));
    changed.filter_map(|o| crate::scene::graph::placement_line(&v.scene, o).map(|l| format!("{}: {l}", o.id))).collect()
}

/// What an edit changed from `source` to `result`, carried over to `current` (a room that
/// changed while the edit ran): objects the edit added or changed replace theirs, objects it
/// removed go; whatever else the designer did meanwhile stays.
pub fn rebase(source: &Scene, result: &Scene, current: &Scene) -> Scene {
    let mut out = current.clone();
    for o in &result.objects {
        if source.get(&o.id) == Some(o) {
            continue;
        }
        match out.get_mut(&o.id) {
            Some(x) => *x = o.clone(),
            None => out.objects.push(o.clone()),
        }
    }
    out.objects.retain(|o| source.get(&o.id).is_none() || result.get(&o.id).is_some());
    out
}

/// The ops applied exactly (numeric ops only: adds and replaces need a placement), collisions
/// and all.
fn exact_scene(source: &Scene, ops: &[EditOp]) -> Option<Scene> {
    let mut s = source.clone();
    for op in ops {
        exact_numeric(&s, op)?;
        s = crate::ops::apply(&s, op, None).ok()?.scene;
    }
    Some(s)
}

/// For a single translate in conflict: the exact result with every object in the way moved by
/// the same amount, when everything then stands free.
fn moved_with_obstacle(source: &Scene, ops: &[EditOp], v: &Variant) -> Option<Scene> {
    let [op @ EditOp::Translate { direction, distance, .. }] = ops else { return None };
    let report = v.reports.first()?;
    if report.obstacles.is_empty() || report.obstacles.iter().any(|o| o == WALL) {
        return None;
    }
    let mut s = crate::ops::apply(source, op, None).ok()?.scene;
    let d = direction.vector();
    for id in &report.obstacles {
        let o = s.get_mut(id)?;
        o.position[0] += d[0] * distance;
        o.position[2] += d[1] * distance;
    }
    let moved: Vec<&str> = report.obstacles.iter().map(String::as_str).chain(op.target()).collect();
    let all_free = moved.iter().all(|id| s.index_of(id).is_some_and(|i| is_free(&s, &s.objects[i], Some(i))));
    all_free.then_some(s)
}

/// The footer's word on variants: " · 4 variants", " · 3 distinct variants of 4 asked",
/// " · 1 distinct result of 4 asked".
fn variants_note(got: usize, asked: usize) -> String {
    match (got, asked) {
        (g, a) if g >= a && g > 1 => format!(" · {g} variants"),
        (g, a) if g < a => format!(" · {g} distinct {} of {a} asked", if g == 1 { "result" } else { "variants" }),
        _ => String::new(),
    }
}

/// Which ops were applied exactly and which the models denoised, for the result's footer:
/// " · exact" when every op was, " · denoised" when none was, else " · op 1, 3 exact; op 2
/// denoised" (from the trace: an exact op leaves one "exact" step).
fn how_ran(trace: &[(usize, crate::model::editor::TraceStep)]) -> String {
    let mut ops: Vec<(usize, bool)> = Vec::new();
    for (op, step) in trace {
        match ops.iter_mut().find(|(o, _)| o == op) {
            Some((_, exact)) => *exact &= step.stage == "exact",
            None => ops.push((*op, step.stage == "exact")),
        }
    }
    let list = |exact: bool| ops.iter().filter(|(_, e)| *e == exact).map(|(o, _)| (o + 1).to_string()).collect::<Vec<_>>();
    match (list(true), list(false)) {
        (e, d) if e.is_empty() && d.is_empty() => String::new(),
        (_, d) if d.is_empty() => " · exact".into(),
        (e, _) if e.is_empty() => " · denoised".into(),
        (e, d) => format!(" · op {} exact; op {} denoised", e.join(", "), d.join(", ")),
    }
}

/// What a conflict choice did, in words for its chat line and its history node's label:
/// "stool-1 moved along", "applied exactly as asked: tv_stand-1 overlaps stool-1". `None` for
/// the choices that only keep or pick a result as it was shown.
fn chosen_outcome(choice: Choice, ops: &[EditOp], source: &Scene, result: &Scene) -> Option<String> {
    match choice {
        Choice::MoveObstacle => {
            let target = ops.first().and_then(|op| op.target());
            let moved: Vec<&str> = source.objects.iter().filter(|o| Some(o.id.as_str()) != target && result.get(&o.id).is_some_and(|r| r.position != o.position)).map(|o| o.id.as_str()).collect();
            Some(format!("{} moved along", moved.join(", ")))
        }
        Choice::Exact => {
            let hits = crate::scene::collision::collisions(result);
            let pairs: Vec<String> = hits.iter().map(|&(a, b)| format!("{} overlaps {}", result.objects[a].id, result.objects[b].id)).collect();
            Some(if pairs.is_empty() { "applied exactly as asked".into() } else { format!("applied exactly as asked: {}", pairs.join(", ")) })
        }
        Choice::ApplyStale => Some("applied onto the room as it is now".into()),
        Choice::Keep | Choice::Variant(_) => None,
    }
}

/// UI and 3D-view frame counters over the last second.
#[derive(Default)]
pub struct FrameRate {
    ui: Vec<Instant>,
    view: Vec<(Instant, u64)>,
}

impl FrameRate {
    /// Records a UI frame and the renderer's count of 3D redraws so far.
    pub fn tick(&mut self, rendered: u64) {
        let now = Instant::now();
        self.ui.push(now);
        self.view.push((now, rendered));
        let cut = |t: &Instant| now.duration_since(*t).as_secs_f32() <= 1.0;
        self.ui.retain(cut);
        self.view.retain(|(t, _)| cut(t));
    }

    /// UI frames in the last second.
    pub fn ui_fps(&self) -> usize {
        self.ui.len()
    }

    /// 3D-view redraws in the last second.
    pub fn view_fps(&self) -> u64 {
        match (self.view.first(), self.view.last()) {
            (Some(a), Some(b)) => b.1.saturating_sub(a.1),
            _ => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stale_result_keeps_what_the_designer_did_meanwhile() {
        let source = crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap();
        let mut result = source.clone();
        result.get_mut("desk-1").unwrap().position[2] -= 0.2;
        result.objects.retain(|o| o.id != "nightstand-2");
        let mut current = source.clone();
        current.objects.retain(|o| o.id != "stool-1");
        current.get_mut("double_bed-1").unwrap().yaw = 90.0;
        let merged = rebase(&source, &result, &current);
        assert_eq!(merged.get("desk-1"), result.get("desk-1"));
        assert!(merged.get("nightstand-2").is_none() && merged.get("stool-1").is_none());
        assert_eq!(merged.get("double_bed-1").unwrap().yaw, 90.0);
        assert_eq!(merged.objects.len(), source.objects.len() - 2);
    }

    #[test]
    fn the_footer_says_when_fewer_distinct_variants_came_than_were_asked() {
        assert_eq!(variants_note(1, 1), "");
        assert_eq!(variants_note(4, 4), " · 4 variants");
        assert_eq!(variants_note(3, 4), " · 3 distinct variants of 4 asked");
        assert_eq!(variants_note(1, 4), " · 1 distinct result of 4 asked");
    }

    #[test]
    fn an_answer_replaces_the_mention() {
        assert_eq!(answer("remove the nightstand", "the nightstand", "nightstand-2"), "remove nightstand-2");
        assert_eq!(answer("Move The Nightstand left", "the nightstand", "nightstand-1"), "Move nightstand-1 left");
        assert_eq!(answer("remove it", "the chair", "chair-1"), "remove it (chair-1)");
    }

    #[test]
    fn moving_the_obstacle_too_only_when_everything_is_then_free() {
        let s = crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap();
        let op = EditOp::Translate { target: "tv_stand-1".into(), direction: crate::ops::Direction::Left, distance: 0.4 };
        let report = crate::ops::conflict::OpReport {
            requested: op.clone(),
            achieved: None,
            shortfall: 0.15,
            obstacles: vec!["stool-1".into()],
            candidates: Vec::new(),
            settled: None,
            proposal: None,
            moved_from_proposal: None,
            feasible: true,
            message: String::new(),
        };
        let v = Variant { seed: 1, scene: s.clone(), reports: vec![report], changed: vec![None], trace: Vec::new() };
        // The stool 0.4 m further left would stand in the wardrobe.
        assert!(moved_with_obstacle(&s, std::slice::from_ref(&op), &v).is_none());
        let mut s = s;
        s.objects.retain(|o| o.id != "wardrobe-1");
        let moved = moved_with_obstacle(&s, std::slice::from_ref(&op), &v).expect("without the wardrobe the stool can move too");
        assert!((moved.get("stool-1").unwrap().position[0] - (s.get("stool-1").unwrap().position[0] - 0.4)).abs() < 1e-5);
        assert!((moved.get("tv_stand-1").unwrap().position[0] + 0.4).abs() < 1e-5);
        let exact = exact_scene(&s, std::slice::from_ref(&op)).unwrap();
        assert!(!crate::scene::collision::collisions(&exact).is_empty(), "exactly as asked overlaps");
    }
}
