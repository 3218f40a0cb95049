//! What the subcommands share: the progress bar, the checks on output files, the exit code.

use std::path::Path;
use std::process::ExitCode;

/// A progress bar in the house style; `template` is indicatif's, with a `{bar:N}`.
pub fn progress_bar(len: u64, template: &str) -> indicatif::ProgressBar {
    indicatif::ProgressBar::new(len).with_style(indicatif::ProgressStyle::with_template(template).expect("valid template").progress_chars("=> "))
}

/// Refuses `out` when it is one of the inputs or cannot be written, before anything is
/// computed, so a failing command leaves its inputs and outputs as they were.
pub fn check_output(out: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    editroom::atomic_file::refuse_input_as_output(out, inputs)?;
    editroom::atomic_file::check_writable(out).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    Ok(())
}

/// Prints a failed command's error as one line and gives its exit code: 1, or the planner's
/// code when the plan needs the designer (an ambiguous mention, a plan waiting for --yes).
pub fn exit_code(e: &anyhow::Error) -> ExitCode {
    // One line: a model error captured with RUST_BACKTRACE carries its stack trace.
    let text = format!("{e:#}");
    eprintln!("error: {}", text.lines().next().unwrap_or("failed"));
    let code = e.downcast_ref::<editroom::planner::PlanError>().map_or(1, |p| p.exit_code());
    ExitCode::from(code as u8)
}
