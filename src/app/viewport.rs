//! The 3D viewport panel: draws the scene through the renderer's paint callback and turns
//! pointer input into camera moves, selection and edits.
//!
//! * left-drag on empty space: orbit; right/middle-drag: pan; wheel: zoom
//! * click: select (ray picking against meshes, then doors and windows, then boxes); click on
//!   nothing: deselect
//! * double-click: focus the camera on the object
//! * left-drag a door or window: slide it along its wall
//! * left-drag an object: move it on the floor; Shift+drag or the round handle: rotate;
//!   Ctrl+drag or the square handle: scale. Snapping (10 cm, 15°, 5 % unless the settings say
//!   otherwise) is on unless toggled;
//!   holding Alt inverts it for one drag. Each completed drag is one undo step.

use std::sync::Arc;

use eframe::egui_wgpu;
use egui::{Color32, PointerButton, Pos2, Rect, Sense, Stroke, Vec2};
use glam::Vec3;

use super::command::{Command, CommandSender};
use super::document::Document;
use super::edit::{Edit, wrap_degrees};
use super::opening_pick;
use super::view::ViewState;
use crate::catalog::Catalog;
use crate::render::callback::SceneCallback;
use crate::render::pick::{self, Hit, Ray};
use crate::render::{FrameInput, OrbitCamera, ViewPreset};
use crate::scene::{Object, Scene};

const HANDLE_RADIUS: f32 = 9.0;

#[derive(Debug, Clone, Copy, PartialEq)]
enum DragKind {
    Orbit,
    Pan,
    Move { offset: [f32; 2], plane_y: f32 },
    Rotate { start_angle: f32, start_yaw: f32 },
    Scale { start_dist: f32, start_size: [f32; 3], bottom: f32 },
    /// A door or window along its wall; `grab`: its offset minus the wall point under the press.
    Slide { grab: f32 },
}

/// What a click lands on: a piece (its pick hit) or a door or window (its index).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    Object(Hit),
    Opening(usize),
}

#[derive(Debug, Clone)]
struct Drag {
    kind: DragKind,
    id: Option<String>,
}

/// The viewport's own UI state (not part of the document).
pub struct Viewport {
    drag: Option<Drag>,
    /// A camera preset to apply once the viewport knows its aspect ratio.
    pending_view: Option<ViewPreset>,
    /// The viewport's rectangle (points) and pixels per point, from the last frame.
    pub rect: Option<Rect>,
    pub pixels_per_point: f32,
}

impl Default for Viewport {
    fn default() -> Self {
        Viewport { drag: None, pending_view: Some(ViewPreset::Iso), rect: None, pixels_per_point: 1.0 }
    }
}

/// What one frame of the viewport reads.
struct Frame<'a> {
    doc: &'a Document,
    view: &'a ViewState,
    catalog: &'a Arc<Catalog>,
    tx: &'a CommandSender,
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

    /// Applies `v` to the camera on the next frame (when the aspect ratio is known).
    pub fn show_preset(&mut self, v: ViewPreset) {
        self.pending_view = Some(v);
    }

    /// Keeps the camera as it is (a project opened with its own camera).
    pub fn keep_camera(&mut self) {
        self.pending_view = None;
    }

    /// The object under a screen position (meshes first, then boxes).
    pub fn pick_at(&self, scene: &Scene, camera: &OrbitCamera, catalog: &Catalog, pos: Pos2) -> Option<Hit> {
        let ray = self.ray_at(camera, pos)?;
        pick::pick(scene, &ray, &|o: &Object| Some(catalog.resolve_object(o).mesh))
    }

    /// What a click at a screen position selects: a piece's mesh, else the nearer of a door or
    /// window and a piece's box (the room's pieces stand in front of its far walls, and a
    /// faded near wall does not hide what is behind it).
    pub fn target_at(&self, scene: &Scene, camera: &OrbitCamera, catalog: &Catalog, pos: Pos2) -> Option<Target> {
        let hit = self.pick_at(scene, camera, catalog, pos);
        let hole = self.ray_at(camera, pos).and_then(|r| opening_pick::pick(scene, &r));
        match (hit, hole) {
            (Some(h), Some((k, t))) if !h.on_mesh && t < h.distance => Some(Target::Opening(k)),
            (Some(h), _) => Some(Target::Object(h)),
            (None, Some((k, _))) => Some(Target::Opening(k)),
            (None, None) => None,
        }
    }

    /// The id a click at a screen position selects.
    pub fn selectable_at(&self, scene: &Scene, camera: &OrbitCamera, catalog: &Catalog, pos: Pos2) -> Option<String> {
        self.target_at(scene, camera, catalog, pos).map(|t| match t {
            Target::Object(h) => scene.objects[h.index].id.clone(),
            Target::Opening(k) => scene.room.openings[k].id.clone(),
        })
    }

    fn handles(&self, f: &Frame<'_>, camera: &OrbitCamera) -> Vec<(Handle, Pos2)> {
        let Some(o) = f.view.selected(f.doc.scene()) else { return Vec::new() };
        let y = o.bottom().max(0.0) + 0.01;
        let f = o.front_xz();
        let reach = o.size[2] / 2.0 + 0.3;
        let rot = [o.position[0] + f[0] * reach, y, o.position[2] + f[1] * reach];
        let c = o.local_to_world_xz([o.size[0] / 2.0, o.size[2] / 2.0]);
        let scale = [c[0], y, c[1]];
        let mut out = Vec::new();
        if let Some(p) = self.to_screen(camera, rot) {
            out.push((Handle::Rotate, p));
        }
        if let Some(p) = self.to_screen(camera, scale) {
            out.push((Handle::Scale, p));
        }
        out
    }

    fn handle_at(&self, f: &Frame<'_>, camera: &OrbitCamera, pos: Pos2) -> Option<Handle> {
        self.handles(f, camera).into_iter().find(|(_, p)| p.distance(pos) <= HANDLE_RADIUS + 3.0).map(|(h, _)| h)
    }

    /// Draws the viewport and turns its input into commands (camera, selection, previews).
    pub fn ui(&mut self, ui: &mut egui::Ui, doc: &Document, view: &ViewState, catalog: &Arc<Catalog>, tx: &CommandSender) {
        let f = Frame { doc, view, catalog, tx };
        let (rect, response) = ui.allocate_exact_size(ui.available_size().max(Vec2::splat(16.0)), Sense::click_and_drag());
        self.rect = Some(rect);
        self.pixels_per_point = ui.ctx().pixels_per_point();
        let aspect = rect.width() / rect.height().max(1.0);
        let mut camera = *view.camera();
        if let Some(v) = self.pending_view.take() {
            camera.set_preset(f.doc.scene(), v, aspect);
        }
        self.pointer(ui, &f, &response, &mut camera, aspect);
        if camera != *view.camera() {
            tx.send(Command::SetCamera(camera));
        }
        self.draw(ui, &f, &response, &camera, rect);
    }

    /// Drags, clicks and the wheel.
    fn pointer(&mut self, ui: &egui::Ui, f: &Frame<'_>, response: &egui::Response, camera: &mut OrbitCamera, aspect: f32) {
        let rect = response.rect;
        let (modifiers, alt) = ui.input(|i| (i.modifiers, i.modifiers.alt));
        if response.drag_started() {
            let origin = ui.input(|i| i.pointer.press_origin()).unwrap_or(rect.center());
            let button = if response.dragged_by(PointerButton::Primary) { PointerButton::Primary } else { PointerButton::Secondary };
            self.drag = Some(self.begin_drag(f, camera, origin, button, modifiers.shift, modifiers.command));
        }
        if let (Some(drag), true) = (self.drag.clone(), response.dragged()) {
            let delta = response.drag_delta();
            let pos = response.interact_pointer_pos().unwrap_or(rect.center());
            let snap = f.view.snap() != alt;
            self.continue_drag(f, camera, &drag, delta, pos, snap);
        }
        if response.drag_stopped()
            && let Some(drag) = self.drag.take()
            && let Some(id) = &drag.id
        {
            let what = match drag.kind {
                DragKind::Move { .. } | DragKind::Slide { .. } => "move",
                DragKind::Rotate { .. } => "rotate",
                DragKind::Scale { .. } => "resize",
                _ => "",
            };
            if !what.is_empty() {
                f.tx.send(Command::CommitPreview(format!("{what} {id}")));
            }
        }

        if response.double_clicked() {
            if let Some(pos) = response.interact_pointer_pos()
                && let Some(t) = self.target_at(f.doc.scene(), camera, f.catalog, pos)
            {
                let scene = f.doc.scene();
                match t {
                    Target::Object(hit) => {
                        let o = &scene.objects[hit.index];
                        f.tx.send(Command::Select(Some(o.id.clone())));
                        camera.focus(o, aspect);
                    }
                    Target::Opening(k) => f.tx.send(Command::Select(Some(scene.room.openings[k].id.clone()))),
                }
            }
        } else if response.clicked() {
            // A click on a handle (without dragging it) keeps the selection.
            if let Some(pos) = response.interact_pointer_pos().filter(|p| self.handle_at(f, camera, *p).is_none()) {
                let id = self.selectable_at(f.doc.scene(), camera, f.catalog, pos);
                f.tx.send(Command::Status(match &id {
                    Some(i) => format!("selected {i}"),
                    None => "nothing selected".into(),
                }));
                f.tx.send(Command::Select(id));
            }
        }

        if response.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            if scroll != 0.0 {
                camera.zoom((-scroll * 0.0015).exp());
            }
            if zoom != 1.0 {
                camera.zoom(1.0 / zoom);
            }
        }
    }

    /// The scene (or the denoising step shown over it), the selection's handles and labels.
    fn draw(&self, ui: &egui::Ui, f: &Frame<'_>, response: &egui::Response, camera: &OrbitCamera, rect: Rect) {
        // A denoising step (live or scrubbed) replaces the scene: real meshes for what it
        // leaves as it was, translucent boxes for the rest.
        let overlay = f.view.overlay();
        let (scene, ghosts) = match overlay {
            Some(o) => (o.scene.clone(), o.ghosts.clone()),
            None => (f.doc.scene().clone(), Vec::new()),
        };
        let input = FrameInput {
            scene,
            camera: *camera,
            selected: f.view.highlighted().map(str::to_string),
            flagged: if overlay.is_some() { Vec::new() } else { f.doc.issues().flagged() },
            ghosts,
            options: f.view.render(),
        };
        // On a software rasterizer, drags and denoising steps (translucent boxes) render at half
        // resolution (4× fewer pixels); the full picture returns when the drag or edit ends.
        let denoising = overlay.is_some() && f.view.compare().is_none();
        let reduced = f.view.software_renderer() && (self.drag.is_some() || denoising);
        let scale = if reduced { 0.5 } else { 1.0 } * self.pixels_per_point;
        let size = [(rect.width() * scale).round().max(1.0) as u32, (rect.height() * scale).round().max(1.0) as u32];
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(rect, SceneCallback { input, catalog: f.catalog.clone(), size }));

        let painter = ui.painter_at(rect);
        for (p, text) in overlay.iter().flat_map(|o| o.labels.iter()) {
            if let Some(at) = self.to_screen(camera, *p) {
                painter.text(at, egui::Align2::CENTER_CENTER, text, egui::FontId::proportional(18.0), Color32::WHITE);
            }
        }
        self.draw_selected_opening(&painter, f, camera);
        let hover_handle = response.hover_pos().and_then(|p| self.handle_at(f, camera, p));
        for (h, p) in self.handles(f, camera) {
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
        let hint = if f.view.snap() { "snap on (G toggles, Alt inverts)" } else { "snap off (G toggles, Alt inverts)" };
        painter.text(rect.left_bottom() + Vec2::new(8.0, -8.0), egui::Align2::LEFT_BOTTOM, hint, egui::FontId::proportional(11.0), Color32::from_gray(170));
    }

    /// The selected door or window, outlined on its wall.
    fn draw_selected_opening(&self, painter: &egui::Painter, f: &Frame<'_>, camera: &OrbitCamera) {
        let scene = f.doc.scene();
        let Some(o) = f.view.selected_opening(scene) else { return };
        let Some(corners) = opening_pick::outline(o, &scene.room.floor_polygon()) else { return };
        let points: Option<Vec<Pos2>> = corners.iter().map(|c| self.to_screen(camera, *c)).collect();
        if let Some(points) = points {
            painter.add(egui::Shape::closed_line(points, Stroke::new(2.5, Color32::from_rgb(255, 158, 26))));
        }
    }

    fn begin_drag(&self, f: &Frame<'_>, camera: &OrbitCamera, origin: Pos2, button: PointerButton, shift: bool, ctrl: bool) -> Drag {
        if button != PointerButton::Primary {
            return Drag { kind: DragKind::Pan, id: None };
        }
        let handle = self.handle_at(f, camera, origin);
        let target = match (handle, self.target_at(f.doc.scene(), camera, f.catalog, origin)) {
            (Some(_), _) => f.view.selected(f.doc.scene()).cloned().map(|o| (o, None)),
            (None, Some(Target::Opening(k))) => return self.begin_slide(f, camera, origin, k),
            (None, Some(Target::Object(h))) => Some((f.doc.scene().objects[h.index].clone(), Some(h))),
            (None, None) => None,
        };
        let Some((o, hit)) = target else { return Drag { kind: DragKind::Orbit, id: None } };
        f.tx.send(Command::Select(Some(o.id.clone())));
        let ray = self.ray_at(camera, origin);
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

    /// Selects door or window `k` and starts sliding it along its wall.
    fn begin_slide(&self, f: &Frame<'_>, camera: &OrbitCamera, origin: Pos2, k: usize) -> Drag {
        let scene = f.doc.scene();
        let o = &scene.room.openings[k];
        f.tx.send(Command::Select(Some(o.id.clone())));
        let at = self.ray_at(camera, origin).and_then(|r| opening_pick::along_wall(&scene.room.floor_polygon(), o.wall, &r));
        Drag { kind: DragKind::Slide { grab: at.map_or(0.0, |a| o.offset - a) }, id: Some(o.id.clone()) }
    }

    /// Previews the slid opening where the room's rules accept it; says why not elsewhere.
    fn continue_slide(&self, f: &Frame<'_>, camera: &OrbitCamera, id: &str, grab: f32, pos: Pos2, snap: bool) {
        let committed = f.doc.committed();
        let Some(o) = committed.room.opening(id) else { return };
        let Some(at) = self.ray_at(camera, pos).and_then(|r| opening_pick::along_wall(&committed.room.floor_polygon(), o.wall, &r)) else { return };
        let step = f.view.snap_steps()[0];
        let offset = if snap { ((at + grab) / step).round() * step } else { at + grab };
        let moved = crate::scene::Opening { offset: (offset * 1000.0).round() / 1000.0, ..o.clone() };
        match super::edit::apply(committed, &Edit::SetOpening(moved)) {
            Ok(out) => f.tx.send(Command::Preview(out.scene)),
            Err(e) => f.tx.send(Command::Status(format!("cannot: {e}"))),
        }
    }

    fn continue_drag(&self, f: &Frame<'_>, camera: &mut OrbitCamera, drag: &Drag, delta: Vec2, pos: Pos2, snap: bool) {
        let [_, h] = self.size_px();
        let ppp = self.pixels_per_point;
        match (&drag.kind, &drag.id) {
            (DragKind::Orbit, _) => camera.orbit(delta.x * ppp, delta.y * ppp),
            (DragKind::Pan, _) => camera.pan(delta.x * ppp, delta.y * ppp, h),
            (DragKind::Slide { grab }, Some(id)) => self.continue_slide(f, camera, id, *grab, pos, snap),
            _ => self.continue_piece_drag(f, camera, drag, pos, snap),
        }
    }

    /// Moves, turns or scales the dragged piece (a preview until the drag ends).
    fn continue_piece_drag(&self, f: &Frame<'_>, camera: &OrbitCamera, drag: &Drag, pos: Pos2, snap: bool) {
        let Some(id) = &drag.id else { return };
        let Some(o) = f.doc.committed().get(id) else { return };
        let floor_y = match drag.kind {
            DragKind::Move { plane_y, .. } => plane_y,
            _ => o.bottom().max(0.0),
        };
        let Some(p) = self.ray_at(camera, pos).and_then(|r| pick::ray_plane_y(&r, floor_y)) else { return };
        let [move_snap, angle_snap, scale_snap] = f.view.snap_steps();
        let mut s = f.doc.committed().clone();
        let Some(x) = s.get_mut(id) else { return };
        match drag.kind {
            DragKind::Move { offset, .. } => {
                let (mut px, mut pz) = (p.x + offset[0], p.z + offset[1]);
                if snap {
                    px = (px / move_snap).round() * move_snap;
                    pz = (pz / move_snap).round() * move_snap;
                }
                x.position[0] = px;
                x.position[2] = pz;
            }
            DragKind::Rotate { start_angle, start_yaw } => {
                let mut yaw = start_yaw + (angle_around(o, p) - start_angle);
                if snap {
                    yaw = (yaw / angle_snap).round() * angle_snap;
                }
                x.yaw = wrap_degrees(yaw);
            }
            DragKind::Scale { start_dist, start_size, bottom } => {
                let mut k = (dist_xz(o, p) / start_dist).clamp(0.2, 5.0);
                if snap {
                    k = ((k / scale_snap).round() * scale_snap).max(scale_snap);
                }
                x.size = start_size.map(|v| v * k);
                // Floor-standing things stay on the floor; lamps keep their top.
                x.position[1] = if o.category.is_lamp() { o.top() - x.size[1] / 2.0 } else { bottom + x.size[1] / 2.0 };
            }
            DragKind::Orbit | DragKind::Pan | DragKind::Slide { .. } => {}
        }
        f.tx.send(Command::Preview(s));
    }
}

/// The yaw (degrees) that points an object's front at `p`.
fn angle_around(o: &Object, p: Vec3) -> f32 {
    (p.x - o.position[0]).atan2(p.z - o.position[2]).to_degrees()
}

fn dist_xz(o: &Object, p: Vec3) -> f32 {
    ((p.x - o.position[0]).powi(2) + (p.z - o.position[2]).powi(2)).sqrt()
}
