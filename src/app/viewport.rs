//! The 3D viewport panel: draws the scene through the renderer's paint callback and turns
//! pointer input into camera moves, selection and edits.
//!
//! * left-drag on empty space: orbit; right/middle-drag: pan; wheel: zoom
//! * click: select (ray picking against meshes, then boxes); click on nothing: deselect
//! * double-click: focus the camera on the object
//! * left-drag an object: move it on the floor; Shift+drag or the round handle: rotate;
//!   Ctrl+drag or the square handle: scale. Snapping (10 cm, 15°, 5 %) is on unless toggled;
//!   holding Alt inverts it for one drag. Each completed drag is one undo step.

use eframe::egui_wgpu;
use egui::{Color32, PointerButton, Pos2, Rect, Sense, Stroke, Vec2};
use glam::Vec3;

use super::edit::wrap_degrees;
use super::state::AppState;
use crate::render::callback::SceneCallback;
use crate::render::pick::{self, Hit, Ray};
use crate::render::{FrameInput, OrbitCamera};
use crate::scene::Object;

const MOVE_SNAP: f32 = 0.1;
const ANGLE_SNAP: f32 = 15.0;
const SCALE_SNAP: f32 = 0.05;
const HANDLE_RADIUS: f32 = 9.0;

#[derive(Debug, Clone, Copy, PartialEq)]
enum DragKind {
    Orbit,
    Pan,
    Move { offset: [f32; 2], plane_y: f32 },
    Rotate { start_angle: f32, start_yaw: f32 },
    Scale { start_dist: f32, start_size: [f32; 3], bottom: f32 },
}

#[derive(Debug, Clone)]
struct Drag {
    kind: DragKind,
    id: Option<String>,
}

/// The viewport's own UI state (not part of the document).
#[derive(Default)]
pub struct Viewport {
    drag: Option<Drag>,
    /// The viewport's rectangle (points) and pixels per point, from the last frame.
    pub rect: Option<Rect>,
    pub pixels_per_point: f32,
}

/// Which handle of the selected object is at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Handle {
    Rotate,
    Scale,
}

impl Viewport {
    /// The pixel size of the viewport.
    pub fn size_px(&self) -> [f32; 2] {
        match self.rect {
            Some(r) => [r.width() * self.pixels_per_point, r.height() * self.pixels_per_point],
            None => [1.0, 1.0],
        }
    }

    /// The camera ray through a screen position (points).
    pub fn ray_at(&self, camera: &OrbitCamera, pos: Pos2) -> Option<Ray> {
        let r = self.rect?;
        let ppp = self.pixels_per_point;
        let [w, h] = self.size_px();
        Some(camera.ray((pos.x - r.min.x) * ppp, (pos.y - r.min.y) * ppp, w, h))
    }

    /// Where a world point appears on screen (points).
    pub fn to_screen(&self, camera: &OrbitCamera, p: [f32; 3]) -> Option<Pos2> {
        let r = self.rect?;
        let [w, h] = self.size_px();
        let s = camera.project(p, w, h)?;
        (s[2] <= 1.0).then(|| Pos2::new(r.min.x + s[0] / self.pixels_per_point, r.min.y + s[1] / self.pixels_per_point))
    }

    pub fn pick_at(&self, state: &AppState, pos: Pos2) -> Option<Hit> {
        let ray = self.ray_at(&state.camera, pos)?;
        let cat = state.catalog.clone();
        pick::pick(&state.scene, &ray, &|o: &Object| Some(cat.resolve_object(o).mesh))
    }

    fn handles(&self, state: &AppState) -> Vec<(Handle, Pos2)> {
        let Some(o) = state.selected() else { return Vec::new() };
        let y = o.bottom().max(0.0) + 0.01;
        let f = o.front_xz();
        let reach = o.size[2] / 2.0 + 0.3;
        let rot = [o.position[0] + f[0] * reach, y, o.position[2] + f[1] * reach];
        let c = o.local_to_world_xz([o.size[0] / 2.0, o.size[2] / 2.0]);
        let scale = [c[0], y, c[1]];
        let mut out = Vec::new();
        if let Some(p) = self.to_screen(&state.camera, rot) {
            out.push((Handle::Rotate, p));
        }
        if let Some(p) = self.to_screen(&state.camera, scale) {
            out.push((Handle::Scale, p));
        }
        out
    }

    fn handle_at(&self, state: &AppState, pos: Pos2) -> Option<Handle> {
        self.handles(state).into_iter().find(|(_, p)| p.distance(pos) <= HANDLE_RADIUS + 3.0).map(|(h, _)| h)
    }

    /// Draws the viewport and handles its input.
    pub fn ui(&mut self, ui: &mut egui::Ui, state: &mut AppState) {
        let (rect, response) = ui.allocate_exact_size(ui.available_size().max(Vec2::splat(16.0)), Sense::click_and_drag());
        self.rect = Some(rect);
        self.pixels_per_point = ui.ctx().pixels_per_point();
        let aspect = rect.width() / rect.height().max(1.0);
        if let Some(v) = state.pending_view.take() {
            state.camera.set_preset(&state.scene, v, aspect);
        }
        let (modifiers, alt) = ui.input(|i| (i.modifiers, i.modifiers.alt));

        // Start of a drag.
        if response.drag_started() {
            let origin = ui.input(|i| i.pointer.press_origin()).unwrap_or(rect.center());
            let button = if response.dragged_by(PointerButton::Primary) { PointerButton::Primary } else { PointerButton::Secondary };
            self.drag = Some(self.begin_drag(state, origin, button, modifiers.shift, modifiers.command));
        }
        if let (Some(drag), true) = (self.drag.clone(), response.dragged()) {
            let delta = response.drag_delta();
            let pos = response.interact_pointer_pos().unwrap_or(rect.center());
            let snap = state.snap != alt;
            self.continue_drag(state, &drag, delta, pos, snap);
        }
        if response.drag_stopped()
            && let Some(drag) = self.drag.take()
            && let Some(id) = &drag.id
        {
            let what = match drag.kind {
                DragKind::Move { .. } => "move",
                DragKind::Rotate { .. } => "rotate",
                DragKind::Scale { .. } => "resize",
                _ => "",
            };
            if !what.is_empty() {
                state.commit_preview(&format!("{what} {id}"));
            }
        }

        // Clicks.
        if response.double_clicked() {
            if let Some(pos) = response.interact_pointer_pos()
                && let Some(hit) = self.pick_at(state, pos)
            {
                let o = state.scene.objects[hit.index].clone();
                state.select(Some(o.id.clone()));
                state.camera.focus(&o, aspect);
            }
        } else if response.clicked() {
            // A click on a handle (without dragging it) keeps the selection.
            if let Some(pos) = response.interact_pointer_pos().filter(|p| self.handle_at(state, *p).is_none()) {
                let hit = self.pick_at(state, pos);
                let id = hit.map(|h| state.scene.objects[h.index].id.clone());
                state.status = match &id {
                    Some(i) => format!("selected {i}"),
                    None => "nothing selected".into(),
                };
                state.select(id);
            }
        }

        // Wheel zoom.
        if response.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            if scroll != 0.0 {
                state.camera.zoom((-scroll * 0.0015).exp());
            }
            if zoom != 1.0 {
                state.camera.zoom(1.0 / zoom);
            }
        }

        // The scene itself.
        // A denoising step (live or scrubbed) replaces the scene: real meshes for what it
        // leaves as it was, translucent boxes for the rest.
        let (scene, ghosts) = match &state.overlay {
            Some(o) => (o.scene.clone(), o.ghosts.clone()),
            None => (state.scene.clone(), Vec::new()),
        };
        let input = FrameInput {
            scene,
            camera: state.camera,
            selected: state.highlight.clone().or_else(|| state.selection.clone()),
            flagged: if state.overlay.is_some() { Vec::new() } else { state.issues.flagged() },
            ghosts,
            options: state.render,
        };
        // On a software rasterizer, drags render at half resolution (4× fewer pixels) and the
        // full picture returns when the drag ends.
        let scale = if state.software_renderer && self.drag.is_some() { 0.5 } else { 1.0 } * self.pixels_per_point;
        let size = [(rect.width() * scale).round().max(1.0) as u32, (rect.height() * scale).round().max(1.0) as u32];
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(rect, SceneCallback { input, catalog: state.catalog.clone(), size }));

        // Handles of the selection, and the step's labels ("?" on a masked node).
        let painter = ui.painter_at(rect);
        for (p, text) in state.overlay.iter().flat_map(|o| o.labels.iter()) {
            if let Some(at) = self.to_screen(&state.camera, *p) {
                painter.text(at, egui::Align2::CENTER_CENTER, text, egui::FontId::proportional(18.0), Color32::WHITE);
            }
        }
        let hover_handle = response.hover_pos().and_then(|p| self.handle_at(state, p));
        for (h, p) in self.handles(state) {
            let hot = hover_handle == Some(h);
            let fill = if hot { Color32::from_rgb(255, 200, 90) } else { Color32::from_rgb(255, 158, 26) };
            match h {
                Handle::Rotate => {
                    painter.circle(p, HANDLE_RADIUS, fill, Stroke::new(1.5, Color32::from_gray(30)));
                    painter.circle_stroke(p, HANDLE_RADIUS * 0.45, Stroke::new(1.5, Color32::from_gray(30)));
                }
                Handle::Scale => {
                    painter.rect(Rect::from_center_size(p, Vec2::splat(HANDLE_RADIUS * 1.6)), 2.0, fill, Stroke::new(1.5, Color32::from_gray(30)), egui::StrokeKind::Middle);
                }
            }
        }
        if hover_handle.is_some() {
            ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
        }
        // Axis hint in the corner: +x right / back wall.
        let hint = if state.snap { "snap on (G toggles, Alt inverts)" } else { "snap off (G toggles, Alt inverts)" };
        painter.text(rect.left_bottom() + Vec2::new(8.0, -8.0), egui::Align2::LEFT_BOTTOM, hint, egui::FontId::proportional(11.0), Color32::from_gray(170));
    }

    fn begin_drag(&self, state: &mut AppState, origin: Pos2, button: PointerButton, shift: bool, ctrl: bool) -> Drag {
        if button != PointerButton::Primary {
            return Drag { kind: DragKind::Pan, id: None };
        }
        let handle = self.handle_at(state, origin);
        let target = match handle {
            Some(_) => state.selected().cloned().map(|o| (o, None)),
            None => self.pick_at(state, origin).map(|h| (state.scene.objects[h.index].clone(), Some(h))),
        };
        let Some((o, hit)) = target else { return Drag { kind: DragKind::Orbit, id: None } };
        state.select(Some(o.id.clone()));
        let ray = self.ray_at(&state.camera, origin);
        let floor = ray.and_then(|r| pick::ray_plane_y(&r, o.bottom().max(0.0)));
        let kind = match (handle, shift, ctrl) {
            (Some(Handle::Rotate), _, _) | (None, true, false) => {
                let p = floor.unwrap_or(Vec3::from(o.position));
                DragKind::Rotate { start_angle: angle_around(&o, p), start_yaw: o.yaw }
            }
            (Some(Handle::Scale), _, _) | (None, false, true) => {
                let p = floor.unwrap_or(Vec3::from(o.position) + Vec3::X);
                DragKind::Scale { start_dist: dist_xz(&o, p).max(0.05), start_size: o.size, bottom: o.bottom() }
            }
            _ => {
                let plane_y = hit.map(|h| h.point.y).unwrap_or(o.position[1]);
                let p = ray.and_then(|r| pick::ray_plane_y(&r, plane_y)).unwrap_or(Vec3::from(o.position));
                DragKind::Move { offset: [o.position[0] - p.x, o.position[2] - p.z], plane_y }
            }
        };
        Drag { kind, id: Some(o.id) }
    }

    fn continue_drag(&self, state: &mut AppState, drag: &Drag, delta: Vec2, pos: Pos2, snap: bool) {
        let [_, h] = self.size_px();
        let ppp = self.pixels_per_point;
        match drag.kind {
            DragKind::Orbit => state.camera.orbit(delta.x * ppp, delta.y * ppp),
            DragKind::Pan => state.camera.pan(delta.x * ppp, delta.y * ppp, h),
            DragKind::Move { offset, plane_y } => {
                let Some(id) = &drag.id else { return };
                let Some(p) = self.ray_at(&state.camera, pos).and_then(|r| pick::ray_plane_y(&r, plane_y)) else { return };
                let mut x = p.x + offset[0];
                let mut z = p.z + offset[1];
                if snap {
                    x = (x / MOVE_SNAP).round() * MOVE_SNAP;
                    z = (z / MOVE_SNAP).round() * MOVE_SNAP;
                }
                let mut s = state.history.current().clone();
                if let Some(o) = s.get_mut(id) {
                    o.position[0] = x;
                    o.position[2] = z;
                }
                state.preview(s);
            }
            DragKind::Rotate { start_angle, start_yaw } => {
                let Some(id) = &drag.id else { return };
                let Some(o) = state.history.current().get(id).cloned() else { return };
                let Some(p) = self.ray_at(&state.camera, pos).and_then(|r| pick::ray_plane_y(&r, o.bottom().max(0.0))) else { return };
                let mut yaw = start_yaw + (angle_around(&o, p) - start_angle);
                if snap {
                    yaw = (yaw / ANGLE_SNAP).round() * ANGLE_SNAP;
                }
                let mut s = state.history.current().clone();
                if let Some(x) = s.get_mut(id) {
                    x.yaw = wrap_degrees(yaw);
                }
                state.preview(s);
            }
            DragKind::Scale { start_dist, start_size, bottom } => {
                let Some(id) = &drag.id else { return };
                let Some(o) = state.history.current().get(id).cloned() else { return };
                let Some(p) = self.ray_at(&state.camera, pos).and_then(|r| pick::ray_plane_y(&r, o.bottom().max(0.0))) else { return };
                let mut f = (dist_xz(&o, p) / start_dist).clamp(0.2, 5.0);
                if snap {
                    f = ((f / SCALE_SNAP).round() * SCALE_SNAP).max(SCALE_SNAP);
                }
                let mut s = state.history.current().clone();
                if let Some(x) = s.get_mut(id) {
                    x.size = start_size.map(|v| v * f);
                    // Floor-standing things stay on the floor; lamps keep their top.
                    if o.category.is_lamp() {
                        let top = o.top();
                        x.position[1] = top - x.size[1] / 2.0;
                    } else {
                        x.position[1] = bottom + x.size[1] / 2.0;
                    }
                }
                state.preview(s);
            }
        }
    }
}

/// The yaw (degrees) that points an object's front at `p`.
fn angle_around(o: &Object, p: Vec3) -> f32 {
    (p.x - o.position[0]).atan2(p.z - o.position[2]).to_degrees()
}

fn dist_xz(o: &Object, p: Vec3) -> f32 {
    ((p.x - o.position[0]).powi(2) + (p.z - o.position[2]).powi(2)).sqrt()
}
