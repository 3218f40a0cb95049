//! The `editroom` command line: parses arguments, calls the library, prints. No logic here.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use editroom::report;
use editroom::scene;

#[derive(Parser)]
#[command(name = "editroom", version, about = "Edit 3D room layouts with language")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a scene file and print a one-screen summary.
    Check {
        scene: PathBuf,
        /// Also fail (exit 1) when objects collide or leave the room.
        #[arg(long)]
        strict: bool,
    },
    /// Print the scene graph (the spatial relations between objects).
    Graph {
        scene: PathBuf,
        /// As a JSON array of {"subject","relation","object"} with object ids.
        #[arg(long)]
        json: bool,
    },
    /// Generate and inspect the editing dataset (EditRoom-DB style edit pairs).
    #[command(subcommand)]
    Data(DataCommand),
    /// Turn a command into atomic ops: prints the op JSON array; exits 2 when a mention is
    /// ambiguous, 1 on any other failure (messages and notes go to stderr).
    Plan {
        #[arg(long)]
        scene: PathBuf,
        #[arg(long)]
        command: String,
        /// rules (offline) or llm (server from EDITROOM_LLM_URL, EDITROOM_LLM_MODEL, EDITROOM_LLM_KEY).
        #[arg(long, default_value = "rules")]
        planner: String,
    },
    /// Render a scene to a PNG without a window (wgpu; works headless on lavapipe).
    #[cfg(feature = "gui")]
    Render {
        scene: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 1280)]
        width: u32,
        #[arg(long, default_value_t = 800)]
        height: u32,
        /// top, front or iso.
        #[arg(long, default_value = "iso")]
        view: editroom::render::ViewPreset,
        /// shaded, flat (category colours) or boxes.
        #[arg(long, default_value = "shaded")]
        style: editroom::render::Style,
        /// Multisampling: 1 or 4.
        #[arg(long, default_value_t = 4)]
        msaa: u32,
        /// Use only the bundled catalog (no system or user furniture libraries).
        #[arg(long)]
        bundled_only: bool,
    },
    /// Open a scene file in the app.
    #[cfg(feature = "gui")]
    Open { file: PathBuf },
    /// Benchmarks.
    #[cfg(feature = "gui")]
    Bench {
        #[command(subcommand)]
        what: Bench,
    },
}

#[cfg(feature = "gui")]
#[derive(Subcommand)]
enum Bench {
    /// Frame time of the offscreen renderer (default: the living-room demo at 1280x800).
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

#[derive(Subcommand)]
enum DataCommand {
    /// Generate rooms and edit pairs: `*.room.json`, `pairs.jsonl`, `dataset.json` in DIR.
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
    Stats { dir: PathBuf },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        #[cfg(feature = "gui")]
        None => editroom::app::run(editroom::app::Startup::Demo),
        #[cfg(not(feature = "gui"))]
        None => {
            use clap::CommandFactory;
            let _ = Cli::command().print_help();
            Ok(())
        }
        Some(Command::Check { scene, strict }) => check(&scene, strict),
        Some(Command::Graph { scene, json }) => graph(&scene, json),
        Some(Command::Plan { scene, command, planner }) => {
            let out = editroom::planner::cli::plan_file(&scene, &command, &planner);
            for line in &out.stderr {
                eprintln!("{line}");
            }
            if let Some(json) = &out.stdout {
                println!("{json}");
            }
            std::process::exit(out.code)
        }
        Some(Command::Data(DataCommand::Generate { room, scenes, seed, pairs_per_scene, out })) => {
            data_generate(room, scenes, seed, pairs_per_scene, &out)
        }
        Some(Command::Data(DataCommand::Stats { dir })) => data_stats(&dir),
        #[cfg(feature = "gui")]
        Some(Command::Render { scene, out, width, height, view, style, msaa, bundled_only }) => {
            let catalog = if bundled_only { editroom::catalog::Catalog::bundled() } else { editroom::catalog::Catalog::standard() };
            editroom::render::offscreen::render_scene_file(&scene, &out, width, height, view, style, msaa, &catalog).map(|s| println!("{s}"))
        }
        #[cfg(feature = "gui")]
        Some(Command::Open { file }) => editroom::app::run_file(&file),
        #[cfg(feature = "gui")]
        Some(Command::Bench { what: Bench::Render { scene, width, height, frames, msaa, bundled_only, style, no_shadows, no_grid } }) => {
            let options = editroom::render::RenderOptions { style, shadows: !no_shadows, grid: !no_grid, ..Default::default() };
            let scene = scene.unwrap_or_else(|| editroom::catalog::paths::assets_dir().join("scenes/living_room.room.json"));
            let catalog = if bundled_only { editroom::catalog::Catalog::bundled() } else { editroom::catalog::Catalog::standard() };
            editroom::render::offscreen::bench_scene_file(&scene, width, height, frames, msaa, options, &catalog).map(|r| println!("{r}"))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn check(path: &std::path::Path, strict: bool) -> anyhow::Result<()> {
    let s = scene::load(path)?;
    let summary = report::SceneSummary::of(&s);
    print!("{}", summary.render(&path.display().to_string()));
    if strict && !summary.is_clean() {
        anyhow::bail!("{} collision(s), {} object(s) outside the room", summary.collisions.len(), summary.outside.len());
    }
    Ok(())
}

fn graph(path: &std::path::Path, json: bool) -> anyhow::Result<()> {
    let s = scene::load(path)?;
    let edges = scene::graph::named_edges(&s);
    if json {
        println!("{}", serde_json::to_string_pretty(&edges)?);
    } else {
        for e in &edges {
            println!("{} {} {}", e.subject, e.relation, e.object);
        }
    }
    Ok(())
}

fn data_generate(
    room: scene::RoomType,
    scenes: usize,
    seed: u64,
    pairs_per_scene: Option<usize>,
    out: &std::path::Path,
) -> anyhow::Result<()> {
    use editroom::data::dataset;
    let opts = dataset::GenerateOptions { room_type: room, scenes, seed, pairs_per_scene };
    let bar = indicatif::ProgressBar::new(scenes as u64).with_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} scenes {elapsed_precise} eta {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("generating {room}"));
    let summary = dataset::generate(opts, out, &mut |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    println!("{summary}");
    Ok(())
}

fn data_stats(dir: &std::path::Path) -> anyhow::Result<()> {
    print!("{}", editroom::data::stats::DatasetStats::from_dir(dir)?.render_text());
    Ok(())
}
