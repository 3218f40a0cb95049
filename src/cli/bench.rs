//! `editroom bench`: the editor's and the renderer's timings.

use std::path::PathBuf;

use clap::Subcommand;
use editroom::scene;

#[derive(Subcommand)]
pub enum Bench {
    /// Wall time per denoising step and per single-op edit (plan + both diffusions) for each
    /// room type's shipped models on its demo room, and the FLOPs per step.
    #[command(after_help = "Example:\n  editroom bench edit --room living_room --runs 5 --candidates 1")]
    Edit {
        /// Timed edits per room (after one warm-up).
        #[arg(long, default_value_t = 10)]
        runs: usize,
        #[arg(long, default_value_t = 4)]
        candidates: usize,
        /// Only this room type.
        #[arg(long)]
        room: Option<scene::RoomType>,
        #[arg(long)]
        models: Option<PathBuf>,
    },
    /// Frame time of the offscreen renderer (default: the living-room demo at 1280x800).
    #[cfg(feature = "gui")]
    #[command(after_help = "Example:\n  editroom bench render --frames 30 --msaa 1")]
    Render {
        scene: Option<PathBuf>,
        #[arg(long, default_value_t = 1280)]
        width: u32,
        #[arg(long, default_value_t = 800)]
        height: u32,
        #[arg(long, default_value_t = 60)]
        frames: usize,
        #[arg(long, default_value_t = 4)]
        msaa: u32,
        #[arg(long)]
        bundled_only: bool,
        /// shaded, flat or boxes.
        #[arg(long, default_value = "shaded")]
        style: editroom::render::Style,
        #[arg(long)]
        no_shadows: bool,
        #[arg(long)]
        no_grid: bool,
    },
}

pub fn run(what: Bench) -> anyhow::Result<()> {
    match what {
        Bench::Edit { runs, candidates, room, models } => edit(runs, candidates, room, models),
        #[cfg(feature = "gui")]
        Bench::Render { scene, width, height, frames, msaa, bundled_only, style, no_shadows, no_grid } => {
            let options = editroom::render::RenderOptions { style, shadows: !no_shadows, grid: !no_grid, ..Default::default() };
            let scene = scene.unwrap_or_else(|| editroom::catalog::paths::assets_dir().join("scenes/living_room.room.json"));
            let catalog = if bundled_only { editroom::catalog::Catalog::bundled() } else { editroom::catalog::Catalog::standard() };
            editroom::render::offscreen::bench_scene_file(&scene, width, height, frames, msaa, options, &catalog).map(|r| println!("{r}"))
        }
    }
}

/// `editroom bench edit`: every room type with shipped models, on its demo room.
fn edit(runs: usize, candidates: usize, room: Option<scene::RoomType>, models: Option<PathBuf>) -> anyhow::Result<()> {
    use editroom::model::bench;
    editroom::model::tune_allocator();
    let mut m = editroom::model::bundle::Models::load(&models.unwrap_or_else(editroom::model::bundle::models_dir))?;
    let opts = editroom::model::editor::EditOptions { candidates, ..Default::default() };
    let (mut rows, mut commands) = (Vec::new(), Vec::new());
    for r in scene::RoomType::ALL.into_iter().filter(|r| room.is_none_or(|x| x == *r)) {
        let path = editroom::catalog::paths::assets_dir().join(format!("scenes/{}.room.json", r.name()));
        let s = scene::load(&path)?;
        if let Err(e) = m.editor(r) {
            eprintln!("skipping {r}: {e}");
            continue;
        }
        eprintln!("benchmarking {r} ({} objects, {runs} runs)…", s.objects.len());
        rows.push(bench::bench_room(&mut m, r, &s, &opts, runs)?);
        commands.extend(bench::bench_commands(&mut m, r, &s, &opts, runs)?);
    }
    print!("{}", bench::render_table(&rows, candidates));
    print!("\n{}", bench::render_commands(&commands));
    Ok(())
}
