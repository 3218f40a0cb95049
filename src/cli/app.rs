//! The top level without a subcommand's work: the app (`editroom [FILE]`, `editroom open`)
//! and `editroom --version`.

#[cfg(feature = "gui")]
use std::path::{Path, PathBuf};

/// `editroom [FILE]`: the app on FILE, else on the recovery file (`--recover`) or the demo room.
#[cfg(feature = "gui")]
pub fn run(file: Option<PathBuf>, recover: bool) -> anyhow::Result<()> {
    match file {
        Some(file) => editroom::app::run_file(&file),
        None => editroom::app::run(if recover { editroom::app::Startup::Recover } else { editroom::app::Startup::Demo }),
    }
}

/// `editroom open FILE`.
#[cfg(feature = "gui")]
pub fn open(file: &Path) -> anyhow::Result<()> {
    editroom::app::run_file(file)
}

/// `editroom --version`: the version, the assets folder and the shipped models.
pub fn print_version() {
    let assets = editroom::catalog::paths::assets_dir();
    println!("editroom {}", env!("CARGO_PKG_VERSION"));
    match editroom::catalog::paths::missing_assets() {
        None => println!("assets: {}", assets.display()),
        Some(m) => println!("assets: {m}"),
    }
    println!("models ({}):", editroom::model::bundle::models_dir().display());
    for m in editroom::model::bundle::shipped_models(&editroom::model::bundle::models_dir()) {
        println!("  {m}");
    }
}
