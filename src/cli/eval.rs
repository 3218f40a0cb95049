//! `editroom eval`: the editors scored on a held-out test split.

use std::path::PathBuf;

use editroom::scene;

use super::common::progress_bar;

#[derive(clap::Args)]
pub struct Args {
    /// bedroom, living_room or dining_room.
    #[arg(long)]
    room: scene::RoomType,
    /// Number of edit pairs (the first N of the split; all six op kinds).
    #[arg(long, default_value_t = 300)]
    pairs: usize,
    /// Seed of the held-out split (never used for training data).
    #[arg(long, default_value_t = editroom::eval::DEFAULT_TEST_SEED)]
    seed: u64,
    /// preserve or regenerate (for the model editor).
    #[arg(long, default_value = "preserve")]
    mode: editroom::eval::EditMode,
    /// Comma-separated editors: identity, exact, placer, model.
    #[arg(long, value_delimiter = ',', default_value = "identity,exact,placer,model")]
    editors: Vec<String>,
    /// Folder for test-data/, eval.md and eval.json.
    #[arg(long)]
    out: PathBuf,
    /// Models folder for the model editor (default: the bundled assets/models).
    #[arg(long)]
    models: Option<PathBuf>,
    /// Candidates per edit for the model editor.
    #[arg(long, default_value_t = 4)]
    candidates: usize,
    /// Do not move an edited object that pokes out of the room back inside.
    #[arg(long)]
    no_settle: bool,
    /// Also evaluate on the hand-made rooms of this folder (e.g. tests/data/rooms).
    #[arg(long)]
    rooms: Option<PathBuf>,
    /// Forced-conflict cases (numeric ops whose exact result collides) evaluated beside the split.
    #[arg(long, default_value_t = 60)]
    conflicts: usize,
    /// Sample adds without the constraint guidance (the geometric fix alone places them).
    #[arg(long)]
    no_guide: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let models = a.models.unwrap_or_else(editroom::model::bundle::models_dir);
    let args = editroom::eval::EvalArgs {
        room: a.room,
        pairs: a.pairs,
        seed: a.seed,
        mode: a.mode,
        editors: a.editors,
        out: a.out,
        models,
        candidates: a.candidates,
        settle: !a.no_settle,
        rooms: a.rooms,
        conflicts: a.conflicts,
        guide: !a.no_guide,
    };
    let bar = progress_bar(0, "{prefix} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}");
    let mut stage = String::new();
    let report = editroom::eval::run(&args, &mut |s, done, total| {
        if s != stage {
            stage = s.to_string();
            bar.reset();
            bar.set_length(total as u64);
            bar.set_prefix(format!("{s} {}", args.room));
        }
        bar.set_position(done as u64);
    })
    .map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    // eval.md: the main table and the side splits' tables.
    let md = args.out.join(editroom::eval::MARKDOWN_FILE);
    print!("{}", std::fs::read_to_string(&md).unwrap_or_else(|_| report.to_markdown()));
    Ok(())
}
