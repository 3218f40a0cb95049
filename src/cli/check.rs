//! `editroom check`: validate a scene and print its summary.

use std::path::PathBuf;

use editroom::{report, scene};

#[derive(clap::Args)]
pub struct Args {
    scene: PathBuf,
    /// Also fail (exit 1) when objects collide or leave the room, a door is blocked or a
    /// piece cannot be reached.
    #[arg(long)]
    strict: bool,
    /// The findings as JSON (docs/FORMATS.md, "Usable rooms").
    #[arg(long)]
    json: bool,
}

pub fn run(Args { scene: path, strict, json }: Args) -> anyhow::Result<()> {
    let s = scene::load(&path)?;
    let summary = report::SceneSummary::of(&s);
    if json {
        println!("{}", serde_json::to_string_pretty(&summary.json())?);
    } else {
        print!("{}", summary.render(&path.display().to_string()));
    }
    if strict && !summary.is_usable() {
        anyhow::bail!(
            "{} collision(s), {} object(s) outside the room, {} door(s) blocked, {} piece(s) unreachable",
            summary.collisions.len(),
            summary.outside.len(),
            summary.blocked.len(),
            summary.unreachable.len()
        );
    }
    Ok(())
}
