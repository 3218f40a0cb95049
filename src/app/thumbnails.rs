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
    /// What the edit changed (ids in `scene`), framed and outlined.
    changed: Vec<String>,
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
                    Ok(off) => render(off, &r.scene, &r.changed, &r.catalog),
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

    pub fn request(&self, key: Key, scene: Scene, changed: Vec<String>, catalog: Arc<Catalog>) {
        let _ = self.requests.send(Request { key, scene, changed, catalog });
    }

    /// Pictures finished since the last call (never blocks).
    pub fn poll(&self) -> Vec<(Key, Result<egui::ColorImage, String>)> {
        self.done.try_iter().collect()
    }
}

/// The edited region from straight above in category colours (cheap on a software rasterizer,
/// and the colours tell the pieces apart at this size), the first changed piece outlined with
/// its front arrow: four variants that differ by one small piece then look different.
pub fn render(off: &mut Offscreen, scene: &Scene, changed: &[String], catalog: &Catalog) -> Result<egui::ColorImage, String> {
    let [w, h] = SIZE;
    let mut input = FrameInput::new(scene.clone(), camera(scene, changed));
    input.selected = changed.first().cloned();
    input.options = OPTIONS;
    let img = off.render(&input, catalog, w, h).map_err(|e| e.to_string())?;
    Ok(egui::ColorImage::from_rgba_unmultiplied([w as usize, h as usize], img.as_raw()))
}

/// Category colours, no grid or shadows, front arrows and door arcs on.
const OPTIONS: RenderOptions = RenderOptions { style: Style::Flat, grid: false, shadows: false, arrows: true, door_arcs: true, walkways: false };

/// From straight above onto the edited region (the whole room when nothing named is there).
fn camera(scene: &Scene, changed: &[String]) -> OrbitCamera {
    let aspect = SIZE[0] as f32 / SIZE[1] as f32;
    let mut camera = OrbitCamera::default();
    match edited_region(scene, changed, aspect) {
        Some((lo, hi)) => camera.frame_top(lo, hi, scene.room.height(), aspect),
        None => camera.set_preset(scene, ViewPreset::Top, aspect),
    }
    camera
}

/// Metres of room shown around the changed pieces, and the smallest width framed.
const MARGIN: f32 = 1.0;
const MIN_WIDTH: f32 = 2.4;

/// The floor rectangle (`[x, z]` corners) around the changed pieces with a metre of their
/// surroundings, at least [`MIN_WIDTH`] wide at `aspect`, kept within the room; `None` when
/// nothing named is in the scene.
pub fn edited_region(scene: &Scene, changed: &[String], aspect: f32) -> Option<([f32; 2], [f32; 2])> {
    let pieces: Vec<_> = changed.iter().filter_map(|id| scene.get(id)).collect();
    if pieces.is_empty() {
        return None;
    }
    let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
    for o in pieces {
        let r = (o.size[0].hypot(o.size[2])) / 2.0;
        for (k, c) in [o.position[0], o.position[2]].into_iter().enumerate() {
            lo[k] = lo[k].min(c - r - MARGIN);
            hi[k] = hi[k].max(c + r + MARGIN);
        }
    }
    let want = [MIN_WIDTH.max((hi[1] - lo[1]) * aspect), (MIN_WIDTH / aspect).max((hi[0] - lo[0]) / aspect)];
    let (room_lo, room_hi) = room_bounds(scene);
    for k in 0..2 {
        let grow = (want[k] - (hi[k] - lo[k])).max(0.0) / 2.0;
        lo[k] = (lo[k] - grow).max(room_lo[k]);
        hi[k] = (hi[k] + grow).min(room_hi[k]);
    }
    Some((lo, hi))
}

/// The room's floor bounds with the walls' thickness around them.
fn room_bounds(scene: &Scene) -> ([f32; 2], [f32; 2]) {
    let (lo, hi) = scene.room.floor_bounds();
    (lo.map(|v| v - 0.15), hi.map(|v| v + 0.15))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_region_frames_the_changed_piece_within_the_room() {
        let scene = crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap();
        let aspect = SIZE[0] as f32 / SIZE[1] as f32;
        assert_eq!(edited_region(&scene, &["no-such-piece".into()], aspect), None);
        let desk = scene.get("desk-1").unwrap();
        let (lo, hi) = edited_region(&scene, &["desk-1".into()], aspect).unwrap();
        assert!(lo[0] < desk.position[0] && desk.position[0] < hi[0] && lo[1] < desk.position[2] && desk.position[2] < hi[1]);
        let (room_lo, room_hi) = room_bounds(&scene);
        assert!(lo[0] >= room_lo[0] && lo[1] >= room_lo[1] && hi[0] <= room_hi[0] && hi[1] <= room_hi[1], "inside the room");
        assert!(hi[0] - lo[0] < room_hi[0] - room_lo[0] || hi[1] - lo[1] < room_hi[1] - room_lo[1], "smaller than the whole room");
    }

    /// The pixels of the selection outline's orange (sRGB 255, 158, 26 where drawn whole).
    fn outline_pixels(img: &egui::ColorImage) -> Vec<[usize; 2]> {
        let w = img.size[0];
        img.pixels.iter().enumerate().filter(|(_, c)| c.r() > 225 && (110..200).contains(&c.g()) && c.b() < 90).map(|(i, _)| [i % w, i / w]).collect()
    }

    #[test]
    fn a_thumbnail_outlines_the_changed_piece_where_it_stands_and_shows_where_it_moved() {
        let scene = crate::scene::io::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap();
        let catalog = Catalog::bundled();
        let mut off = Offscreen::new(1).expect("a GPU adapter (lavapipe)");
        let changed = vec!["stool-1".to_string()];
        let img = render(&mut off, &scene, &changed, &catalog).unwrap();
        assert_eq!(img.size, [SIZE[0] as usize, SIZE[1] as usize]);
        // The same picture with nothing outlined: the orange is the outline's alone.
        let mut plain = FrameInput::new(scene.clone(), camera(&scene, &changed));
        plain.options = OPTIONS;
        let plain = off.render(&plain, &catalog, SIZE[0], SIZE[1]).unwrap();
        let plain = egui::ColorImage::from_rgba_unmultiplied(img.size, plain.as_raw());
        assert!(outline_pixels(&plain).is_empty(), "{} orange pixels without an outline", outline_pixels(&plain).len());
        let orange = outline_pixels(&img);
        assert!(orange.len() >= 40, "{} outline pixels", orange.len());
        // Every outline pixel lies on the stool's projected box (a pixel or two of slack).
        let stool = scene.get("stool-1").unwrap();
        let cam = camera(&scene, &changed);
        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
        for c in stool.footprint() {
            for y in [stool.bottom(), stool.bottom() + stool.size[1]] {
                let p = cam.project([c[0], y, c[1]], SIZE[0] as f32, SIZE[1] as f32).unwrap();
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        for p in &orange {
            assert!((0..2).all(|k| p[k] as f32 >= lo[k] - 2.0 && p[k] as f32 <= hi[k] + 2.0), "{p:?} off the stool's box {lo:?}–{hi:?}");
        }
        // A variant with the stool 40 cm to the right looks different where the stool was.
        let mut moved = scene.clone();
        moved.get_mut("stool-1").unwrap().position[0] += 0.4;
        let other = render(&mut off, &moved, &changed, &catalog).unwrap();
        let differ = img.pixels.iter().zip(&other.pixels).filter(|(a, b)| a != b).count();
        assert!(differ > 200, "{differ} pixels differ");
    }
}
