//! `editroom plan`: a command turned into op JSON, without the models.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    scene: PathBuf,
    #[arg(long)]
    command: String,
    /// rules (offline) or llm (server from EDITROOM_LLM_URL, EDITROOM_LLM_MODEL, EDITROOM_LLM_KEY).
    #[arg(long, default_value = "rules")]
    planner: String,
}

/// Prints what the library's planner front end says and ends with its exit code (it has
/// printed its own errors).
pub fn run(Args { scene, command, planner }: Args, yes: bool) -> ExitCode {
    let out = editroom::planner::cli::plan_file(&scene, &command, &planner, yes);
    for line in &out.stderr {
        eprintln!("{line}");
    }
    if let Some(json) = &out.stdout {
        println!("{json}");
    }
    ExitCode::from(out.code as u8)
}
