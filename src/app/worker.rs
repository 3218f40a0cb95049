//! The editing worker: one background thread that owns the planner and the models. The UI
//! sends it jobs (a command, or ops, on a copy of the scene at a document revision) and reads
//! its events once per frame; it never waits on it. Events of one job arrive in order:
//! `Planned`, `Progress`…, then exactly one of `Done`, `Ambiguous`, `Failed`, `Cancelled`.
//! A job that fails or panics is reported and the worker goes on with the next one.

use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Instant;

use crate::model::editor::{EditOptions, TraceStep, CANCELLED};
use crate::ops::conflict::OpReport;
use crate::ops::EditOp;
use crate::planner::{LlmSettings, PlanError, Planner};
use crate::scene::Scene;

/// Which planner the worker asks.
#[derive(Debug, Clone, PartialEq)]
pub enum PlannerSetting {
    /// The offline rules planner.
    Rules,
    /// An OpenAI-compatible server, with the rules planner as its fallback.
    Llm(LlmSettings),
}

impl PlannerSetting {
    /// How the chat names the planner that answered `plan`.
    pub fn label(&self, plan: &crate::planner::Plan) -> String {
        match self {
            PlannerSetting::Rules => "rules".into(),
            PlannerSetting::Llm(_) if plan.notes.first().is_some_and(|n| n.starts_with(crate::planner::llm::FALLBACK_NOTE)) => "rules (the LLM planner fell back)".into(),
            PlannerSetting::Llm(s) => format!("LLM ({})", s.model),
        }
    }

    fn build(&self) -> Result<Box<dyn Planner>, String> {
        match self {
            PlannerSetting::Rules => Ok(Box::new(crate::planner::RulesPlanner::new())),
            PlannerSetting::Llm(s) => crate::planner::LlmPlanner::new(s.clone()).map(|p| Box::new(p) as Box<dyn Planner>).map_err(|e| e.to_string()),
        }
    }
}

/// What to do: a command in words (planned on the worker) or ops as they are.
#[derive(Debug, Clone, PartialEq)]
pub enum JobInput {
    Command { text: String, selection: Option<String> },
    Ops(Vec<EditOp>),
}

/// One job: the input, the scene and revision it starts from, and how to sample.
#[derive(Debug, Clone)]
pub struct Job {
    pub id: u64,
    pub revision: u64,
    pub scene: Scene,
    pub input: JobInput,
    pub seed: u64,
    /// Seeds `seed, seed + 1000, …`: that many results to choose from (1–4).
    pub variants: usize,
    /// How the models edit (mode, steps, guidance, candidates); the seed and the cancel flag
    /// are the job's own.
    pub edit: EditOptions,
}

/// One result of a job: the edited scene, per op its report and changed id, and the trace of
/// every denoising step (op index, step).
#[derive(Debug, Clone)]
pub struct Variant {
    pub seed: u64,
    pub scene: Scene,
    pub reports: Vec<OpReport>,
    pub changed: Vec<Option<String>>,
    pub trace: Vec<(usize, TraceStep)>,
}

impl Variant {
    /// Every op found a free result.
    pub fn feasible(&self) -> bool {
        self.reports.iter().all(|r| r.feasible)
    }
}

#[derive(Debug, Clone)]
pub enum Event {
    Planned { job: u64, ops: Vec<EditOp>, planner: String, notes: Vec<String> },
    Progress { job: u64, variant: usize, variants: usize, op: usize, ops: usize, stage: &'static str, step: usize, total: usize },
    /// A denoising step of the first variant as it happens, for the live view.
    Step { job: u64, op: usize, step: Box<TraceStep> },
    Done { job: u64, revision: u64, variants: Vec<Variant>, ms: f64 },
    /// A mention fits several objects: the designer picks one (`candidates`: ids).
    Ambiguous { job: u64, mention: String, candidates: Vec<String>, message: String },
    /// The LLM's plan removes or replaces more than the command names: it waits for a yes.
    Confirm { job: u64, ops: Vec<EditOp>, reason: String },
    Failed { job: u64, error: String },
    Cancelled { job: u64 },
}

impl Event {
    pub fn job(&self) -> u64 {
        match self {
            Event::Planned { job, .. }
            | Event::Progress { job, .. }
            | Event::Step { job, .. }
            | Event::Done { job, .. }
            | Event::Ambiguous { job, .. }
            | Event::Confirm { job, .. }
            | Event::Failed { job, .. }
            | Event::Cancelled { job } => *job,
        }
    }

    /// The job's last event.
    pub fn is_final(&self) -> bool {
        matches!(self, Event::Done { .. } | Event::Ambiguous { .. } | Event::Confirm { .. } | Event::Failed { .. } | Event::Cancelled { .. })
    }
}

/// How a job's output reaches the UI thread (and wakes it).
pub struct Outbox {
    tx: Sender<Event>,
    wake: Arc<dyn Fn() + Send + Sync>,
}

impl Outbox {
    pub fn send(&self, e: Event) {
        let _ = self.tx.send(e);
        (self.wake)();
    }
}

/// What runs a job on the worker thread: the real one plans and edits with the models; tests
/// plug in others (one that fails, one that panics).
pub trait Runner: Send {
    fn run(&mut self, job: &Job, cancel: &AtomicBool, out: &Outbox) -> Result<Event, String>;
}

/// The product's runner: the planner and the bundled (or given) models, both made on the
/// worker thread at the first job.
pub struct ModelRunner {
    dir: PathBuf,
    models: Option<crate::model::bundle::Models>,
    setting: PlannerSetting,
    planner: Option<Box<dyn Planner>>,
}

impl ModelRunner {
    /// The offline rules planner and the models in `dir`.
    pub fn new(dir: PathBuf) -> ModelRunner {
        ModelRunner::with_planner(dir, PlannerSetting::Rules)
    }

    pub fn with_planner(dir: PathBuf, setting: PlannerSetting) -> ModelRunner {
        ModelRunner { dir, models: None, setting, planner: None }
    }

    fn plan(&mut self, job: &Job, text: &str, selection: Option<&str>, out: &Outbox) -> Result<Result<Vec<EditOp>, Event>, String> {
        let text = crate::planner::deixis::with_selection(text, selection).map_err(|e| e.to_string())?;
        if self.planner.is_none() {
            self.planner = Some(self.setting.build()?);
        }
        let planner = self.planner.as_ref().expect("made above");
        match planner.plan(&job.scene, &text) {
            Ok(plan) => {
                let label = self.setting.label(&plan);
                out.send(Event::Planned { job: job.id, ops: plan.ops.clone(), planner: label, notes: plan.notes });
                Ok(Ok(plan.ops))
            }
            Err(PlanError::Unconfirmed { ops, reason }) => Ok(Err(Event::Confirm { job: job.id, ops, reason })),
            Err(PlanError::Ambiguous { mention, candidates, .. }) if !candidates.is_empty() => {
                // "the nightstand" → "Which nightstand do you mean?"
                let noun = ["the ", "a ", "an "].iter().find_map(|a| mention.strip_prefix(a)).unwrap_or(mention.as_str());
                let message = format!("Which {noun} do you mean?");
                Ok(Err(Event::Ambiguous { job: job.id, mention, candidates, message }))
            }
            // "move the wardobe …": the chip puts the id in the misspelt word's place.
            Err(PlanError::Misspelt { word, suggestion, candidates }) if !candidates.is_empty() => {
                let message = format!("Nothing is called “{word}”. Did you mean the {suggestion}?");
                Ok(Err(Event::Ambiguous { job: job.id, mention: word, candidates, message }))
            }
            Err(e) => Err(e.to_string()),
        }
    }
}

impl Runner for ModelRunner {
    fn run(&mut self, job: &Job, cancel: &AtomicBool, out: &Outbox) -> Result<Event, String> {
        let start = Instant::now();
        let ops = match &job.input {
            JobInput::Ops(ops) => {
                out.send(Event::Planned { job: job.id, ops: ops.clone(), planner: "ops".into(), notes: Vec::new() });
                ops.clone()
            }
            JobInput::Command { text, selection } => match self.plan(job, text, selection.as_deref(), out)? {
                Ok(ops) => ops,
                Err(question) => return Ok(question),
            },
        };
        if self.models.is_none() {
            self.models = Some(crate::model::bundle::Models::load(&self.dir).map_err(|e| e.to_string())?);
        }
        let models = self.models.as_mut().expect("loaded above");
        let flag = Arc::new(AtomicBool::new(false));
        let variants = job.variants.clamp(1, 4);
        let mut results: Vec<Variant> = Vec::with_capacity(variants);
        // Seeds `seed, seed + 1000, …` until that many distinct results (a few tries more at
        // most): four cards that look the same help no one choose.
        for attempt in 0..variants * DISTINCT_TRIES {
            if results.len() == variants {
                break;
            }
            let seed = job.seed.wrapping_add(attempt as u64 * 1000);
            let opts = EditOptions { seed, cancel: Some(flag.clone()), ..job.edit.clone() };
            let (n, v) = (ops.len(), results.len());
            let outcomes = models.edit_all(&job.scene, &ops, &opts, &mut |p| {
                if cancel.load(Ordering::Relaxed) {
                    flag.store(true, Ordering::Relaxed);
                }
                let r = &p.step.report;
                out.send(Event::Progress { job: job.id, variant: v, variants, op: p.op, ops: n, stage: p.step.stage, step: r.step, total: r.total });
                if let (0, Some(live)) = (attempt, &p.step.live) {
                    out.send(Event::Step { job: job.id, op: p.op, step: Box::new(live.clone()) });
                }
            });
            let outcomes = match outcomes {
                Ok(o) => o,
                Err(e) if e.to_string().contains(CANCELLED) => return Ok(Event::Cancelled { job: job.id }),
                Err(e) => return Err(e.to_string()),
            };
            let trace: Vec<(usize, TraceStep)> = outcomes.iter().enumerate().flat_map(|(i, o)| o.trace.iter().cloned().map(move |t| (i, t))).collect();
            let scene = outcomes.last().map(|o| o.scene.clone()).unwrap_or_else(|| job.scene.clone());
            let reports = outcomes.iter().map(|o| o.report.clone()).collect();
            let changed = outcomes.iter().map(|o| o.changed.clone()).collect();
            let sampled = trace.iter().any(|(_, t)| t.stage != "exact");
            if !results.iter().any(|r| same_result(&r.scene, &scene)) {
                results.push(Variant { seed, scene, reports, changed, trace });
            }
            if !sampled {
                break; // every op was exact: another seed gives the same room
            }
        }
        Ok(Event::Done { job: job.id, revision: job.revision, variants: results, ms: start.elapsed().as_secs_f64() * 1e3 })
    }
}

/// Tries per variant asked for before fewer distinct ones are offered.
const DISTINCT_TRIES: usize = 2;

/// Two results a designer would not tell apart: the same objects, each within 5 cm, 2° and
/// 1 cm of size of the other's.
fn same_result(a: &Scene, b: &Scene) -> bool {
    a.objects.len() == b.objects.len()
        && a.objects.iter().all(|x| {
            b.get(&x.id).is_some_and(|y| {
                let (dx, dz) = (x.position[0] - y.position[0], x.position[2] - y.position[2]);
                let turn = crate::scene::wrap_degrees(x.yaw - y.yaw).abs();
                x.category == y.category && (dx * dx + dz * dz).sqrt() <= 0.05 && (x.position[1] - y.position[1]).abs() <= 0.05 && turn <= 2.0 && (0..3).all(|k| (x.size[k] - y.size[k]).abs() <= 0.01)
            })
        })
}

/// The UI's handle on the worker thread.
pub struct Worker {
    jobs: Option<Sender<Job>>,
    events: Receiver<Event>,
    cancel: Arc<AtomicBool>,
    busy: Option<u64>,
    next_id: u64,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the thread; `wake` is called after every event (egui's `request_repaint`).
    pub fn spawn(mut runner: Box<dyn Runner>, wake: Arc<dyn Fn() + Send + Sync>) -> Worker {
        let (job_tx, job_rx) = mpsc::channel::<Job>();
        let (ev_tx, ev_rx) = mpsc::channel::<Event>();
        let cancel = Arc::new(AtomicBool::new(false));
        let flag = cancel.clone();
        let thread = std::thread::Builder::new()
            .name("editroom-worker".into())
            .spawn(move || {
                set_priority();
                crate::model::parallel::use_available_cores();
                let out = Outbox { tx: ev_tx, wake };
                for job in job_rx {
                    let result = std::panic::catch_unwind(AssertUnwindSafe(|| runner.run(&job, &flag, &out)));
                    let last = match result {
                        Ok(Ok(e)) => e,
                        Ok(Err(error)) => Event::Failed { job: job.id, error },
                        Err(p) => Event::Failed { job: job.id, error: format!("the edit crashed ({}); the app and the worker go on", panic_text(&p)) },
                    };
                    flag.store(false, Ordering::Relaxed);
                    out.send(last);
                }
            })
            .ok();
        Worker { jobs: Some(job_tx), events: ev_rx, cancel, busy: None, next_id: 1, thread }
    }

    /// Queues a job (its `id` is assigned here) and returns the id.
    pub fn submit(&mut self, mut job: Job) -> Result<u64, String> {
        job.id = self.next_id;
        self.next_id += 1;
        let id = job.id;
        self.cancel.store(false, Ordering::Relaxed);
        self.jobs.as_ref().ok_or("the worker has stopped")?.send(job).map_err(|_| "the worker has stopped".to_string())?;
        self.busy = Some(id);
        Ok(id)
    }

    /// Asks the running job to stop within one denoising step.
    pub fn cancel(&self) {
        if self.busy.is_some() {
            self.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// The job running now, if any.
    pub fn busy(&self) -> Option<u64> {
        self.busy
    }

    /// Every event that arrived since the last call (never blocks).
    pub fn poll(&mut self) -> Vec<Event> {
        let events: Vec<Event> = self.events.try_iter().collect();
        if events.iter().any(|e| e.is_final() && Some(e.job()) == self.busy) {
            self.busy = None;
        }
        events
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The worker's nice value (Linux; per thread, inherited by threads it starts): 0 unless
/// `EDITROOM_WORKER_NICE` says otherwise. It was 10, to yield both cores to the UI and the
/// software rasterizer; measured under Xvfb on lavapipe (2 cores, continuous repaint,
/// `tests/xvfb_fps.sh`), a three-add command took 2.69 s in the app at 10, 1.89 s at 5 and
/// 1.07 s at 0 (0.95 s on the command line, model loading included), while the UI drew 28, 30
/// and 27 frames a second: the lower priority bought no frames and cost the designer's wait.
/// (The idle scheduling class was tried too: no steadier frame rate, edits up to 2.6× slower.)
fn set_priority() {
    #[cfg(target_os = "linux")]
    {
        let nice: i32 = std::env::var("EDITROOM_WORKER_NICE").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
        if nice != 0 {
            // SAFETY: setpriority on the calling thread's own id changes nothing but its scheduling.
            unsafe { libc::setpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t, nice) };
        }
    }
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "panic".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn bedroom() -> Scene {
        crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    fn job(input: JobInput) -> Job {
        Job { id: 0, revision: 7, scene: bedroom(), input, seed: 3, variants: 1, edit: EditOptions::default() }
    }

    /// Events of job `id` until its final one (bounded wait).
    fn events_of(w: &mut Worker, id: u64) -> Vec<Event> {
        let mut got = Vec::new();
        let deadline = Instant::now() + Duration::from_secs(120);
        while Instant::now() < deadline {
            for e in w.poll() {
                assert_eq!(e.job(), id, "an event of another job: {e:?}");
                let last = e.is_final();
                got.push(e);
                if last {
                    return got;
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("job {id} did not finish: {got:?}");
    }

    fn worker(runner: Box<dyn Runner>) -> Worker {
        Worker::spawn(runner, Arc::new(|| {}))
    }

    struct Panics;
    impl Runner for Panics {
        fn run(&mut self, job: &Job, _: &AtomicBool, _: &Outbox) -> Result<Event, String> {
            if job.seed == 99 {
                panic!("a bug in the runner");
            }
            Err("no models here".into())
        }
    }

    #[test]
    fn a_failing_and_a_panicking_job_report_and_the_next_one_runs() {
        let mut w = worker(Box::new(Panics));
        let id = w.submit(job(JobInput::Ops(Vec::new()))).unwrap();
        let ev = events_of(&mut w, id);
        assert!(matches!(ev.as_slice(), [Event::Failed { error, .. }] if error == "no models here"), "{ev:?}");
        let id = w.submit(Job { seed: 99, ..job(JobInput::Ops(Vec::new())) }).unwrap();
        let ev = events_of(&mut w, id);
        assert!(matches!(ev.as_slice(), [Event::Failed { error, .. }] if error.contains("a bug in the runner")), "{ev:?}");
        assert_eq!(w.busy(), None);
        let id = w.submit(job(JobInput::Ops(Vec::new()))).unwrap();
        assert!(matches!(events_of(&mut w, id).last(), Some(Event::Failed { .. })), "the worker still answers");
    }

    #[test]
    fn progress_arrives_in_order_and_ends_with_one_result_on_the_real_models() {
        let mut w = worker(Box::new(ModelRunner::new(crate::model::bundle::models_dir())));
        // An add runs both diffusions: their steps arrive in order.
        let id = w.submit(job(JobInput::Command { text: "add a pendant lamp above the desk".into(), selection: None })).unwrap();
        let ev = events_of(&mut w, id);
        assert!(matches!(ev.first(), Some(Event::Planned { planner, ops, .. }) if planner == "rules" && ops.len() == 1), "{:?}", ev.first());
        let progress: Vec<(&str, usize)> = ev.iter().filter_map(|e| if let Event::Progress { stage, step, .. } = e { Some((*stage, *step)) } else { None }).collect();
        assert!(!progress.is_empty());
        for w2 in progress.windows(2) {
            let ok = (w2[0].0 == w2[1].0 && w2[1].1 == w2[0].1 + 1) || (w2[0].0 == "graph" && w2[1].0 == "layout" && w2[1].1 == 1);
            assert!(ok, "out of order: {w2:?}");
        }
        assert_eq!(ev.iter().filter(|e| e.is_final()).count(), 1);
        let Some(Event::Done { revision, variants, .. }) = ev.last() else { panic!("{:?}", ev.last()) };
        assert_eq!(*revision, 7, "the result carries the revision it started from");
        assert!(variants[0].feasible() && variants[0].trace.len() >= 20 && variants[0].scene.get("pendant_lamp-2").is_some());
        // A free move is exact: no denoising steps, one exact step in its trace.
        let id = w.submit(job(JobInput::Command { text: "move the desk 20 cm back".into(), selection: None })).unwrap();
        let ev = events_of(&mut w, id);
        assert!(!ev.iter().any(|e| matches!(e, Event::Progress { .. })), "no denoising for an exact move");
        let Some(Event::Done { variants, .. }) = ev.last() else { panic!("{:?}", ev.last()) };
        let v = &variants[0];
        let desk = v.scene.get("desk-1").unwrap();
        assert!((desk.position[2] - (bedroom().get("desk-1").unwrap().position[2] - 0.2)).abs() < 1e-4, "{desk:?}");
        assert!(v.feasible() && v.trace.len() == 1 && v.trace[0].1.stage == "exact", "{:?}", v.trace.iter().map(|t| t.1.stage).collect::<Vec<_>>());
    }

    #[test]
    fn variants_differ_and_an_exact_edit_gives_one_result() {
        let mut w = worker(Box::new(ModelRunner::new(crate::model::bundle::models_dir())));
        let living = crate::scene::io::from_json_str(include_str!("../../assets/scenes/living_room.room.json")).unwrap();
        let add = JobInput::Command { text: "add a lounge chair right of the tv stand".into(), selection: None };
        // Seed 0 and seed 2000 place this chair on the same spot: the worker tries on.
        let id = w.submit(Job { scene: living, seed: 0, variants: 4, ..job(add) }).unwrap();
        let Some(Event::Done { variants, .. }) = events_of(&mut w, id).pop() else { panic!() };
        assert!(variants.len() >= 3, "{} distinct", variants.len());
        // Each one a usable room, as `editroom check --strict` judges it: no collision, nothing
        // outside, no door blocked, every piece reachable.
        for v in &variants {
            let s = crate::report::SceneSummary::of(&v.scene);
            assert!(v.feasible() && s.is_usable(), "seed {}: {:?} {:?} {:?} {:?}", v.seed, s.collisions, s.outside, s.blocked, s.unreachable);
        }
        for (i, a) in variants.iter().enumerate() {
            for b in &variants[i + 1..] {
                assert!(!same_result(&a.scene, &b.scene), "seeds {} and {} look the same", a.seed, b.seed);
            }
        }
        let seeds: Vec<u64> = variants.iter().map(|v| v.seed).collect();
        assert!(seeds.windows(2).all(|s| s[0] < s[1]) && seeds[0] == 0, "{seeds:?}");
        // An exact move: one result, one run.
        let id = w.submit(Job { variants: 4, ..job(JobInput::Command { text: "move the desk 20 cm back".into(), selection: None }) }).unwrap();
        let Some(Event::Done { variants, .. }) = events_of(&mut w, id).pop() else { panic!() };
        assert_eq!(variants.len(), 1);
    }

    #[test]
    fn same_result_is_within_five_centimetres_and_two_degrees() {
        let a = bedroom();
        let mut b = a.clone();
        b.objects[0].position[0] += 0.04;
        b.objects[0].yaw += 1.5;
        assert!(same_result(&a, &b));
        b.objects[0].position[2] += 0.04;
        assert!(!same_result(&a, &b), "5.7 cm apart");
        let mut c = a.clone();
        c.objects[1].yaw += 3.0;
        assert!(!same_result(&a, &c));
        c.objects[1].yaw -= 363.0;
        assert!(same_result(&a, &c), "a full turn is the same");
        c.objects.pop();
        assert!(!same_result(&a, &c));
    }

    #[test]
    fn cancel_stops_within_a_step_and_an_ambiguous_command_asks() {
        let mut w = worker(Box::new(ModelRunner::new(crate::model::bundle::models_dir())));
        let id = w.submit(job(JobInput::Command { text: "remove the nightstand".into(), selection: None })).unwrap();
        let ev = events_of(&mut w, id);
        let Some(Event::Ambiguous { candidates, .. }) = ev.last() else { panic!("{ev:?}") };
        assert_eq!(candidates, &["nightstand-1".to_string(), "nightstand-2".to_string()]);
        // A misspelt object is a question too: the suggestion, with its objects as the answers.
        let id = w.submit(job(JobInput::Command { text: "move the wardobe 20 cm forward".into(), selection: None })).unwrap();
        let ev = events_of(&mut w, id);
        let Some(Event::Ambiguous { mention, candidates, message, .. }) = ev.last() else { panic!("{ev:?}") };
        assert_eq!((mention.as_str(), candidates.as_slice()), ("wardobe", &["wardrobe-1".to_string()][..]));
        assert!(message.contains("Did you mean the wardrobe?"), "{message}");
        assert_eq!(crate::app::edit_loop::answer("move the wardobe 20 cm forward", mention, &candidates[0]), "move the wardrobe-1 20 cm forward");
        // "it" with nothing selected is a clear failure, not a guess.
        let id = w.submit(job(JobInput::Command { text: "move it 30 cm left".into(), selection: None })).unwrap();
        assert!(matches!(events_of(&mut w, id).last(), Some(Event::Failed { error, .. }) if error.contains("nothing is selected")));
        // Cancel as soon as the first step is reported.
        let id = w.submit(job(JobInput::Command { text: "move it 30 cm left".into(), selection: Some("stool-1".into()) })).unwrap();
        let mut steps = 0;
        let deadline = Instant::now() + Duration::from_secs(120);
        let last = 'outer: loop {
            assert!(Instant::now() < deadline, "no end");
            for e in w.poll() {
                if matches!(e, Event::Progress { .. }) {
                    steps += 1;
                    w.cancel();
                }
                if e.is_final() {
                    break 'outer e;
                }
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        assert_eq!(last.job(), id);
        assert!(matches!(last, Event::Cancelled { .. }), "{last:?}");
        assert!(steps <= 3, "stopped within a step or two of the request: {steps} steps");
    }
}
