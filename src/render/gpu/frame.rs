//! What one frame uploads before it draws: the object slots (furniture, floor, ground, walls,
//! ghosts, openings, in that order), the frame uniform (camera, sun, style, contact-shadow
//! footprints) and the key that says whether the shadow map is still good.

use glam::{Mat4, Vec3};

use super::{MAX_AO, linear, mat4};
use crate::render::openings::{self, OpeningDraw};
use crate::render::pick::object_matrix;
use crate::render::{FrameInput, GhostBox, Style};
use crate::scene::Scene;

/// How opaque a door or window is in a cut-away wall (the wall itself: 0.13).
const FADED_OPENING_ALPHA: f32 = 0.25;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct FrameUniform {
    pub view_proj: [[f32; 4]; 4],
    pub light_view_proj: [[f32; 4]; 4],
    pub camera_pos: [f32; 4],
    pub light_dir: [f32; 4],
    pub style: [f32; 4],
    pub ao: [[f32; 4]; 2 * MAX_AO],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct ObjUniform {
    pub model: [[f32; 4]; 4],
    pub normal_m: [[f32; 4]; 4],
    pub tint: [f32; 4],
    pub flat_color: [f32; 4],
    pub params: [f32; 4],
}

/// Where each group of slots starts (the furniture's start at 0).
#[derive(Debug, Clone, Copy)]
pub(super) struct SlotIndex {
    pub floor: usize,
    pub ground: usize,
    pub wall: usize,
    pub faded_wall: usize,
    pub ghosts: usize,
    pub openings: usize,
}

/// A placement as the renderer's matrices want it: the model and its normal matrix.
fn placed(m: Mat4) -> ([[f32; 4]; 4], [[f32; 4]; 4]) {
    (mat4(m), mat4(m.inverse().transpose()))
}

/// The ghost boxes to draw (every object too, in the boxes style), back to front so that
/// overlapping translucent boxes blend in order.
pub(super) fn sorted_ghosts(input: &FrameInput, eye: Vec3) -> Vec<GhostBox> {
    let mut ghosts: Vec<GhostBox> = input.ghosts.clone();
    if input.options.style == Style::Boxes {
        ghosts.extend(input.scene.objects.iter().map(|o| GhostBox::of(o, 0.55)));
    }
    ghosts.sort_by(|a, b| {
        let da = (Vec3::from(a.position) - eye).length_squared();
        let db = (Vec3::from(b.position) - eye).length_squared();
        db.partial_cmp(&da).unwrap_or(std::cmp::Ordering::Equal)
    });
    ghosts
}

/// A ghost's box as an object, for its matrix (sizes kept above 1 mm when `solid`).
pub(super) fn ghost_object(g: &GhostBox, solid: bool) -> crate::scene::Object {
    crate::scene::Object {
        id: String::new(),
        category: crate::scene::Category::Cabinet,
        description: String::new(),
        asset: None,
        position: g.position,
        size: if solid { g.size.map(|s| s.max(1e-3)) } else { g.size },
        yaw: g.yaw,
    }
}

/// Every object slot of the frame, and where each group starts.
pub(super) fn object_slots(input: &FrameInput, ghosts: &[GhostBox], opening_draws: &[OpeningDraw]) -> (Vec<ObjUniform>, SlotIndex) {
    let ident = ObjUniform { model: mat4(Mat4::IDENTITY), normal_m: mat4(Mat4::IDENTITY), tint: [0.0; 4], flat_color: [1.0; 4], params: [0.0, 0.0, 1.0, 0.0] };
    let mut slots: Vec<ObjUniform> = input.scene.objects.iter().map(|o| furniture_slot(input, o)).collect();
    let at = |slots: &mut Vec<ObjUniform>, s: ObjUniform| {
        slots.push(s);
        slots.len() - 1
    };
    let floor = at(&mut slots, ObjUniform { params: [0.0, 1.0, 1.0, 0.0], ..ident });
    let ground = at(&mut slots, ObjUniform { params: [0.0, 2.0, 1.0, 0.0], ..ident });
    let wall = at(&mut slots, ident);
    let faded_wall = at(&mut slots, ObjUniform { params: [0.0, 0.0, 0.13, 0.0], ..ident });
    let ghost_base = slots.len();
    for g in ghosts {
        let (model, normal_m) = placed(object_matrix(&ghost_object(g, true)));
        slots.push(ObjUniform { model, normal_m, tint: [0.0; 4], flat_color: linear(g.color), params: [0.0; 4] });
    }
    let opening_base = slots.len();
    slots.extend(opening_draws.iter().map(opening_slot));
    (slots, SlotIndex { floor, ground, wall, faded_wall, ghosts: ghost_base, openings: opening_base })
}

/// A piece of furniture's slot: its placement, its category colour, a red tint when flagged,
/// and whether it is selected.
fn furniture_slot(input: &FrameInput, o: &crate::scene::Object) -> ObjUniform {
    let (model, normal_m) = placed(object_matrix(o));
    let flagged = input.flagged.iter().any(|f| f == &o.id);
    let selected = input.selected.as_deref() == Some(o.id.as_str());
    let c = crate::render::category_color(o.category);
    ObjUniform {
        model,
        normal_m,
        tint: if flagged { [0.85, 0.08, 0.05, 0.45] } else { [0.0; 4] },
        flat_color: linear([c[0], c[1], c[2], 1.0]),
        params: [selected as u32 as f32, 0.0, 1.0, 0.0],
    }
}

/// The object slot of a door or window: its placement, its flat colour, and in a cut-away wall
/// the alpha that fades it with the wall.
fn opening_slot(d: &OpeningDraw) -> ObjUniform {
    let c = openings::flat_color(d.kind);
    let alpha = if d.faded { FADED_OPENING_ALPHA } else { 1.0 };
    let (model, normal_m) = placed(d.matrix);
    ObjUniform { model, normal_m, tint: [0.0; 4], flat_color: linear([c[0], c[1], c[2], alpha]), params: [0.0, 0.0, 1.0, 0.0] }
}

/// The frame uniform: the camera at `size` pixels, the sun's view of the whole room, the
/// style, and (shaded) the floor footprints of up to `MAX_AO` pieces for contact shadows.
pub(super) fn frame_uniform(input: &FrameInput, size: [u32; 2]) -> FrameUniform {
    let (scene, style, eye) = (&input.scene, input.options.style, input.camera.eye());
    let light_dir = Vec3::new(-0.5, 1.0, 0.4).normalize();
    let (lo, hi) = scene.room.floor_bounds();
    let h = scene.room.height();
    let centre = Vec3::new((lo[0] + hi[0]) / 2.0, h / 2.0, (lo[1] + hi[1]) / 2.0);
    let radius = (Vec3::new(hi[0] - lo[0], h, hi[1] - lo[1]).length() / 2.0 + 0.3).max(1.0);
    let light_view = Mat4::look_at_rh(centre + light_dir * radius * 2.0, centre, Vec3::Y);
    let light_proj = Mat4::orthographic_rh(-radius, radius, -radius, radius, 0.05, radius * 4.0);
    let mut ao = [[0f32; 4]; 2 * MAX_AO];
    let mut n_ao = 0;
    if style == Style::Shaded {
        for (n, o) in scene.objects.iter().filter(|o| o.bottom() < 0.05).take(MAX_AO).enumerate() {
            let r = o.yaw.to_radians();
            ao[2 * n] = [o.position[0], o.position[2], o.size[0] / 2.0, o.size[2] / 2.0];
            ao[2 * n + 1] = [r.cos(), r.sin(), 0.0, 0.0];
            n_ao = n + 1;
        }
    }
    let shadows = input.options.shadows && style == Style::Shaded;
    FrameUniform {
        view_proj: mat4(input.camera.view_proj(size[0] as f32, size[1] as f32)),
        light_view_proj: mat4(light_proj * light_view),
        camera_pos: [eye.x, eye.y, eye.z, 1.0],
        light_dir: [light_dir.x, light_dir.y, light_dir.z, shadows as u32 as f32],
        style: [if style == Style::Flat { 1.0 } else { 0.0 }, input.options.grid as u32 as f32, n_ao as f32, 0.0],
        ao,
    }
}

/// What the shadow map depends on: placements, meshes and the floor, never the camera.
pub(super) fn shadow_key(scene: &Scene, object_meshes: &[String]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for o in &scene.objects {
        for v in o.position.iter().chain(&o.size).chain(std::iter::once(&o.yaw)) {
            v.to_bits().hash(&mut h);
        }
    }
    object_meshes.hash(&mut h);
    for p in &scene.room.floor_polygon() {
        p[0].to_bits().hash(&mut h);
        p[1].to_bits().hash(&mut h);
    }
    h.finish()
}
