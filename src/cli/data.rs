//! `editroom data`: generate and inspect the editing dataset.

use std::path::{Path, PathBuf};

use clap::Subcommand;
use editroom::scene;

use super::common::progress_bar;

#[derive(Subcommand)]
pub enum DataCommand {
    /// Generate rooms and edit pairs: `*.room.json`, `pairs.jsonl`, `dataset.json` in DIR.
    #[command(after_help = "Example:\n  editroom data generate --room living_room --scenes 500 --seed 11 --out data/living_room")]
    Generate {
        /// bedroom, living_room or dining_room.
        #[arg(long)]
        room: scene::RoomType,
        #[arg(long, default_value_t = 1000)]
        scenes: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Edit pairs per scene, both directions counted (default 12: two of each kind).
        #[arg(long)]
        pairs_per_scene: Option<usize>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Object counts, class frequencies and size ranges of a generated folder, beside 3D-FRONT.
    #[command(after_help = "Example:\n  editroom data stats data/bedroom")]
    Stats { dir: PathBuf },
}

pub fn run(command: DataCommand) -> anyhow::Result<()> {
    match command {
        DataCommand::Generate { room, scenes, seed, pairs_per_scene, out } => generate(room, scenes, seed, pairs_per_scene, &out),
        DataCommand::Stats { dir } => stats(&dir),
    }
}

fn generate(room: scene::RoomType, scenes: usize, seed: u64, pairs_per_scene: Option<usize>, out: &Path) -> anyhow::Result<()> {
    use editroom::data::dataset;
    let opts = dataset::GenerateOptions { room_type: room, scenes, seed, pairs_per_scene };
    let bar = progress_bar(scenes as u64, "{prefix} [{bar:40}] {pos}/{len} scenes {elapsed_precise} eta {eta}");
    bar.set_prefix(format!("generating {room}"));
    let summary = dataset::generate(opts, out, &mut |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    println!("{summary}");
    Ok(())
}

fn stats(dir: &Path) -> anyhow::Result<()> {
    print!("{}", editroom::data::stats::DatasetStats::from_dir(dir)?.render_text());
    Ok(())
}
