//! `editroom render`: a scene drawn to a PNG without a window.

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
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
    /// Tint the floor reached from a door and outline the pieces no walkway reaches.
    #[arg(long)]
    walkways: bool,
    /// Leave out the doors' swing arcs on the floor.
    #[arg(long)]
    no_door_arcs: bool,
}

pub fn run(Args { scene, out, width, height, view, style, msaa, bundled_only, walkways, no_door_arcs }: Args) -> anyhow::Result<()> {
    let catalog = if bundled_only { editroom::catalog::Catalog::bundled() } else { editroom::catalog::Catalog::standard() };
    let options = editroom::render::RenderOptions { style, walkways, door_arcs: !no_door_arcs, ..Default::default() };
    editroom::atomic_file::refuse_input_as_output(&out, &[&scene])?;
    let summary = editroom::render::offscreen::render_scene_file(&scene, &out, width, height, view, options, msaa, &catalog)?;
    println!("{summary}");
    Ok(())
}
