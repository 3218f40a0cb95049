//! `cargo bench --bench render --features gui`: frame time of the living-room demo at 1280×800
//! on whatever adapter wgpu picks (lavapipe on a machine without a GPU), with and without MSAA.

use editroom::catalog::{Catalog, paths};

fn main() {
    let scene = paths::assets_dir().join("scenes/living_room.room.json");
    let catalog = Catalog::bundled();
    let frames = std::env::var("EDITROOM_BENCH_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(40);
    for msaa in [4, 1] {
        match editroom::render::offscreen::bench_scene_file(&scene, 1280, 800, frames, msaa, Default::default(), &catalog) {
            Ok(r) => println!("render living_room: {r}"),
            Err(e) => {
                eprintln!("render bench failed: {e:#}");
                std::process::exit(1);
            }
        }
    }
}
