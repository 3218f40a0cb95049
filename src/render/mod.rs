//! The 3D view. Pure parts (camera math, picking, floor/wall geometry, frame description) build
//! without a GPU; the wgpu renderer (`gpu`), the offscreen PNG path (`offscreen`) and the egui
//! paint callback (`callback`) need feature `gui`.
//!
//! The renderer reads a scene and catalog meshes and never app state: the app hands it a
//! [`FrameInput`] each frame.

pub mod camera;
pub mod geometry;
pub mod openings;
pub mod pick;
pub mod walkway_map;

#[cfg(feature = "gui")]
pub mod callback;
#[cfg(feature = "gui")]
pub mod gpu;
#[cfg(feature = "gui")]
pub mod offscreen;

pub use camera::{OrbitCamera, ViewPreset};
pub use pick::{Hit, Ray};

use serde::{Deserialize, Serialize};

use crate::catalog::categories;
use crate::scene::{Category, Object, Scene};

/// How furniture is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Style {
    /// Textured meshes, lit, with shadows.
    #[default]
    Shaded,
    /// Every object in its flat category colour, unlit (legends, tests).
    Flat,
    /// Only translucent category-coloured boxes (a layout mid-denoising).
    Boxes,
}

impl std::str::FromStr for Style {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "shaded" => Ok(Style::Shaded),
            "flat" => Ok(Style::Flat),
            "boxes" => Ok(Style::Boxes),
            _ => Err(format!("unknown style \"{s}\" (expected shaded, flat or boxes)")),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RenderOptions {
    pub style: Style,
    pub grid: bool,
    pub shadows: bool,
    /// Draw the front arrow of the selected object.
    pub arrows: bool,
    /// Draw each swinging door's quarter-circle arc and open leaf on the floor (on by default).
    #[serde(default = "on")]
    pub door_arcs: bool,
    /// The walkway map: tint the floor a person reaches from a door and outline the pieces no
    /// walkway reaches (off by default).
    #[serde(default)]
    pub walkways: bool,
}

fn on() -> bool {
    true
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { style: Style::Shaded, grid: true, shadows: true, arrows: true, door_arcs: true, walkways: false }
    }
}

/// A translucent box (a noisy layout during denoising, a drop preview).
#[derive(Debug, Clone, PartialEq)]
pub struct GhostBox {
    pub position: [f32; 3],
    pub size: [f32; 3],
    pub yaw: f32,
    /// sRGB colour and alpha.
    pub color: [f32; 4],
}

impl GhostBox {
    pub fn of(o: &Object, alpha: f32) -> GhostBox {
        let c = category_color(o.category);
        GhostBox { position: o.position, size: o.size, yaw: o.yaw, color: [c[0], c[1], c[2], alpha] }
    }
}

/// The fixed sRGB colour of a category (boxes, flat style, legends).
pub fn category_color(c: Category) -> [f32; 3] {
    categories::color(c)
}

/// Everything one frame shows. Owned, so it can travel to the paint callback.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameInput {
    pub scene: Scene,
    pub camera: OrbitCamera,
    pub selected: Option<String>,
    /// Objects drawn tinted (collisions, outside the room).
    pub flagged: Vec<String>,
    pub ghosts: Vec<GhostBox>,
    pub options: RenderOptions,
}

impl FrameInput {
    pub fn new(scene: Scene, camera: OrbitCamera) -> FrameInput {
        FrameInput { scene, camera, selected: None, flagged: Vec::new(), ghosts: Vec::new(), options: RenderOptions::default() }
    }
}

/// The sRGB → linear transfer function.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}
