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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => {
            use clap::CommandFactory;
            let _ = Cli::command().print_help();
            Ok(())
        }
        Some(Command::Check { scene, strict }) => check(&scene, strict),
        Some(Command::Graph { scene, json }) => graph(&scene, json),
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
