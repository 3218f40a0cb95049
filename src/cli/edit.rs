//! `editroom edit`: a scene edited with the diffusion models.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use editroom::model::editor::EditOptions;
use editroom::{report, scene};

use super::common::{check_output, progress_bar};

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    scene: PathBuf,
    /// A command in words (planned with --planner).
    #[arg(long, conflicts_with = "ops", required_unless_present = "ops")]
    command: Option<String>,
    /// A file with the op JSON (an array, docs/FORMATS.md, "The op JSON"), used as it is.
    #[arg(long)]
    ops: Option<PathBuf>,
    #[arg(long)]
    out: PathBuf,
    /// preserve (hold what the op does not touch) or regenerate (the paper).
    #[arg(long, default_value = "preserve")]
    mode: editroom::model::editor::EditMode,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Denoising steps for both models (default: the models' own, 15).
    #[arg(long)]
    steps: Option<usize>,
    /// DDPM for the layout instead of DDIM.
    #[arg(long)]
    ddpm: bool,
    /// Candidates sampled per op; the first without collisions is kept.
    #[arg(long, default_value_t = 4)]
    candidates: usize,
    /// Do not move an edited object that pokes out of the room back inside.
    #[arg(long)]
    no_settle: bool,
    /// Sample adds without the constraint guidance (the geometric fix alone places them).
    #[arg(long)]
    no_guide: bool,
    /// Write every denoising step's scene here.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Write the per-op conflict report here (JSON: requested, achieved, shortfall,
    /// obstacles, candidates, settled; docs/FORMATS.md).
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write the best result even when no candidate is free of collisions (exit 0, not 3).
    #[arg(long)]
    allow_collisions: bool,
    /// rules or llm.
    #[arg(long, default_value = "rules")]
    planner: String,
    /// Models folder (default: the bundled assets/models).
    #[arg(long)]
    models: Option<PathBuf>,
}

/// Where `editroom edit` writes.
struct EditFiles<'a> {
    out: &'a Path,
    trace: Option<&'a Path>,
    report: Option<&'a Path>,
    allow_collisions: bool,
    /// `--yes`: the plan may remove or replace objects the command does not name.
    yes: bool,
}

/// Exits 3 when an op found no free result and `--allow-collisions` is not given.
pub fn run(a: Args, yes: bool) -> anyhow::Result<ExitCode> {
    let opts = EditOptions {
        mode: a.mode,
        seed: a.seed,
        graph_steps: a.steps,
        layout_steps: a.steps,
        ddpm: a.ddpm,
        candidates: a.candidates,
        settle: !a.no_settle,
        cancel: None,
        guidance: None,
        constraint_guidance: !a.no_guide,
    };
    let models = a.models.unwrap_or_else(editroom::model::bundle::models_dir);
    let files = EditFiles { out: &a.out, trace: a.trace.as_deref(), report: a.report.as_deref(), allow_collisions: a.allow_collisions, yes };
    let written = edit(&a.scene, a.command.as_deref(), a.ops.as_deref(), &files, &opts, &a.planner, &models)?;
    Ok(if written { ExitCode::SUCCESS } else { ExitCode::from(3) })
}

fn load_ops(s: &scene::Scene, command: Option<&str>, ops_file: Option<&Path>, planner: &str, yes: bool) -> anyhow::Result<Vec<editroom::ops::EditOp>> {
    match (command, ops_file) {
        (Some(c), _) => {
            let p = editroom::planner::from_name(planner, None)?;
            let plan = match p.plan(s, c) {
                Ok(plan) => plan,
                Err(e) => editroom::planner::Plan { ops: e.confirmed(yes)?, notes: vec!["applied with --yes".into()] },
            };
            for n in &plan.notes {
                eprintln!("note: {n}");
            }
            Ok(plan.ops)
        }
        (None, Some(f)) => {
            let text = editroom::read_file::read_text(f, 1024 * 1024)?;
            editroom::ops::parse_ops(&text).map_err(|e| anyhow::anyhow!("{}: {e}", f.display()))
        }
        (None, None) => anyhow::bail!("give --command or --ops"),
    }
}

/// Every output is checked before anything is computed or written.
fn check_outputs(scene_path: &Path, ops_file: Option<&Path>, files: &EditFiles) -> anyhow::Result<()> {
    for p in std::iter::once(files.out).chain(files.report) {
        check_output(p, &std::iter::once(scene_path).chain(ops_file).collect::<Vec<_>>())?;
    }
    if let Some(dir) = files.trace
        && dir.exists()
        && !dir.is_dir()
    {
        anyhow::bail!("{}: --trace needs a folder, and this is a file", dir.display());
    }
    Ok(())
}

/// Returns whether every op found a free result (or `--allow-collisions`); when not, the
/// scene is not written (exit 3), the report is.
fn edit(scene_path: &Path, command: Option<&str>, ops_file: Option<&Path>, files: &EditFiles, opts: &EditOptions, planner: &str, models: &Path) -> anyhow::Result<bool> {
    let s = scene::load(scene_path)?;
    check_outputs(scene_path, ops_file, files)?;
    let ops = load_ops(&s, command, ops_file, planner, files.yes)?;
    eprintln!("{}", serde_json::to_string(&ops)?);
    let mut m = editroom::model::bundle::Models::load(models)?;
    let bar = progress_bar(0, "{prefix} [{bar:30}] {pos}/{len} steps {elapsed_precise}");
    let outcomes = m.edit_all(&s, &ops, opts, &mut |p| {
        bar.set_prefix(format!("op {}/{} {}", p.op + 1, p.ops, p.step.stage));
        bar.set_length(p.step.report.total as u64);
        bar.set_position(p.step.report.step as u64);
    })?;
    bar.finish_and_clear();
    for (i, o) in outcomes.iter().enumerate() {
        for n in &o.notes {
            eprintln!("op {}: {n}", i + 1);
        }
        eprintln!("op {} ({}): {}", i + 1, o.report.requested.kind().name(), o.report.message);
    }
    let feasible = outcomes.iter().all(|o| o.valid);
    if let Some(path) = files.report {
        let doc = editroom::ops::conflict::ReportFile::new(outcomes.iter().map(|o| o.report.clone()).collect());
        editroom::atomic_file::write_atomic(path, (serde_json::to_string_pretty(&doc)? + "\n").as_bytes())
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    }
    if !feasible && !files.allow_collisions {
        eprintln!("error: no free result for every op; nothing written to {} (--allow-collisions writes the best one)", files.out.display());
        return Ok(false);
    }
    let last = &outcomes.last().ok_or_else(|| anyhow::anyhow!("no ops"))?.scene;
    write_result(last, &outcomes, files)?;
    Ok(true)
}

/// The edited scene, the trace and the summary, once the edit is accepted.
fn write_result(last: &scene::Scene, outcomes: &[editroom::model::editor::EditOutcome], files: &EditFiles) -> anyhow::Result<()> {
    // The input passed validation; a result that does not is the edit's doing, not the file's.
    if let Err(e) = scene::io::validate(last) {
        anyhow::bail!("the edit's result is not a valid scene ({e}); nothing written to {}", files.out.display());
    }
    scene::save(files.out, last)?;
    if let Some(dir) = files.trace {
        let n = editroom::model::bundle::write_trace(dir, outcomes).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
        eprintln!("trace: {n} scenes in {}", dir.display());
    }
    println!("{}", report::SceneSummary::of(last).render(&files.out.display().to_string()));
    Ok(())
}
