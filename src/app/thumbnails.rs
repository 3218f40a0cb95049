//! Small top-view pictures of an edit's variants, so the designer can pick one at a glance.
//! They are rendered offscreen (a headless wgpu device of its own) on a thread of their own:
//! the UI thread never waits on a GPU readback, and a machine without a GPU adapter simply
//! gets no pictures (the chat still offers each variant as a button).

use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender};

use crate::catalog::Catalog;
use crate::render::offscreen::Offscreen;
use crate::render::{FrameInput, OrbitCamera, RenderOptions, Style, ViewPreset};
use crate::scene::Scene;

/// Thumbnail size in pixels (4:3).
pub const SIZE: [u32; 2] = [192, 144];

/// Which picture: (chat message, variant).
pub type Key = (usize, usize);

struct Request {
    key: Key,
    scene: Scene,
    catalog: Arc<Catalog>,
}

pub struct Thumbnailer {
    requests: Sender<Request>,
    done: Receiver<(Key, Result<egui::ColorImage, String>)>,
}

impl Thumbnailer {
    /// Starts the thread; the device opens with the first request. `wake` runs after each picture.
    pub fn spawn(wake: Arc<dyn Fn() + Send + Sync>) -> Thumbnailer {
        let (requests, rx) = mpsc::channel::<Request>();
        let (tx, done) = mpsc::channel();
        let _ = std::thread::Builder::new().name("editroom-thumbnails".into()).spawn(move || {
            let mut device: Option<Result<Offscreen, String>> = None;
            for r in rx {
                let off = device.get_or_insert_with(|| Offscreen::new(1).map_err(|e| e.to_string()));
                let result = match off {
                    Ok(off) => render(off, &r.scene, &r.catalog),
                    Err(e) => Err(e.clone()),
                };
                if tx.send((r.key, result)).is_err() {
                    return;
                }
                wake();
            }
        });
        Thumbnailer { requests, done }
    }

    pub fn request(&self, key: Key, scene: Scene, catalog: Arc<Catalog>) {
        let _ = self.requests.send(Request { key, scene, catalog });
    }

    /// Pictures finished since the last call (never blocks).
    pub fn poll(&self) -> Vec<(Key, Result<egui::ColorImage, String>)> {
        self.done.try_iter().collect()
    }
}

/// The scene from straight above in category colours (cheap on a software rasterizer, and the
/// colours tell the pieces apart at this size).
pub fn render(off: &mut Offscreen, scene: &Scene, catalog: &Catalog) -> Result<egui::ColorImage, String> {
    let [w, h] = SIZE;
    let mut camera = OrbitCamera::default();
    camera.set_preset(scene, ViewPreset::Top, w as f32 / h as f32);
    let mut input = FrameInput::new(scene.clone(), camera);
    input.options = RenderOptions { style: Style::Flat, grid: false, shadows: false, arrows: false, door_arcs: true, walkways: false };
    let img = off.render(&input, catalog, w, h).map_err(|e| e.to_string())?;
    Ok(egui::ColorImage::from_rgba_unmultiplied([w as usize, h as usize], img.as_raw()))
}
