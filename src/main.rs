//! The `editroom` command line: parses arguments, calls the library, prints. No logic here;
//! each subcommand lives in its module under `cli/`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;

mod cli;

#[derive(Parser)]
#[command(
    name = "editroom",
    about = "Edit 3D room layouts with language",
    disable_version_flag = true,
    args_conflicts_with_subcommands = true,
    after_help = "Examples:\n  editroom                                  the app on the bundled bedroom\n  editroom flat.sh3d                        the app on a project, scene or Sweet Home 3D home\n  editroom edit --scene bedroom.room.json --command \"move the bed 0.5 m left\" --out edited.room.json\n  editroom SUBCOMMAND --help                each subcommand's options, with an example"
)]
struct Cli {
    /// A project (*.editroom), scene (*.room.json) or Sweet Home 3D home (*.sh3d) to open in the app.
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,
    /// Print the version, where the assets are and the shipped models.
    #[arg(short = 'V', long)]
    version: bool,
    /// Restore the newest recovery file left by a crash, without asking (the app).
    #[arg(long)]
    recover: bool,
    /// Replace output files even when they are read-only.
    #[arg(long, global = true)]
    force: bool,
    /// Apply an LLM plan that removes or replaces objects the command does not name (without
    /// it, such a plan is printed and the command exits 2).
    #[arg(long, global = true)]
    yes: bool,
    #[command(subcommand)]
    command: Option<cli::Command>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    editroom::atomic_file::allow_read_only(cli.force);
    cli::prepare(cli.command.as_ref());
    if cli.version {
        cli::app::print_version();
        return ExitCode::SUCCESS;
    }
    let result = match cli.command {
        Some(command) => cli::run(command, cli.yes),
        #[cfg(feature = "gui")]
        None => cli::app::run(cli.file, cli.recover).map(|()| ExitCode::SUCCESS),
        #[cfg(not(feature = "gui"))]
        None => {
            use clap::CommandFactory;
            let _ = Cli::command().print_help();
            Ok(ExitCode::SUCCESS)
        }
    };
    result.unwrap_or_else(|e| cli::common::exit_code(&e))
}
