//! `editroom import` and `editroom export`: scenes to and from Sweet Home 3D homes, and glTF.

use std::path::{Path, PathBuf};

use editroom::scene;

use super::common::check_output;

#[derive(clap::Args)]
pub struct ImportArgs {
    home: PathBuf,
    #[arg(long)]
    out: PathBuf,
    /// The room's name or index, when the home has several.
    #[arg(long)]
    room: Option<String>,
    /// bedroom, living_room or dining_room (default: from the room's name, else its furniture).
    #[arg(long = "type")]
    room_type: Option<scene::RoomType>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    Sh3d,
    Glb,
}

#[derive(clap::Args)]
pub struct ExportArgs {
    scene: PathBuf,
    /// sh3d or glb.
    #[arg(long)]
    format: ExportFormat,
    /// The home the scene was imported from (sh3d only): everything else in it is kept.
    /// Without it, a new home is written (walls around the floor, every object a piece).
    #[arg(long)]
    base: Option<PathBuf>,
    /// The room of the base the scene came from (name or index), needed when rooms on
    /// several levels have the scene's floor.
    #[arg(long, requires = "base")]
    room: Option<String>,
    #[arg(long)]
    out: PathBuf,
}

/// `editroom import`: one room of a home as a scene file.
pub fn import(ImportArgs { home, out, room, room_type }: ImportArgs) -> anyhow::Result<()> {
    use editroom::interchange::sh3d;
    check_output(&out, &[&home])?;
    let catalog = editroom::catalog::Catalog::bundled();
    let file = sh3d::open(&home, catalog.limits())?;
    let imported = file.import(&sh3d::ImportOptions { room, room_type }, &catalog)?;
    scene::save(&out, &imported.scene)?;
    println!("{}\nwrote {}", imported.summary(&file.home), out.display());
    Ok(())
}

/// `editroom export`: a scene into its home (`sh3d`) or as a glTF scene (`glb`).
pub fn export(a: ExportArgs) -> anyhow::Result<()> {
    export_scene(&a.scene, a.format, a.base.as_deref(), a.room.as_deref(), &a.out)
}

fn export_scene(path: &Path, format: ExportFormat, base: Option<&Path>, room: Option<&str>, out: &Path) -> anyhow::Result<()> {
    check_output(out, &std::iter::once(path).chain(base).collect::<Vec<_>>())?;
    use editroom::interchange::sh3d_export;
    let s = scene::load(path)?;
    let catalog = editroom::catalog::Catalog::standard();
    match format {
        ExportFormat::Sh3d => {
            let report = match base {
                Some(base) => {
                    let choice = room.map_or(sh3d_export::RoomChoice::ByFloor, sh3d_export::RoomChoice::Named);
                    sh3d_export::export(base, &s, choice, &catalog, out, catalog.limits())?
                }
                None => sh3d_export::export_new(&s, &catalog, out)?,
            };
            println!("{report}\nwrote {}", out.display());
        }
        ExportFormat::Glb => {
            anyhow::ensure!(base.is_none(), "--base is for --format sh3d");
            let report = editroom::interchange::glb::export(&s, &catalog, out)?;
            println!("{report}\nwrote {}", out.display());
        }
    }
    Ok(())
}
