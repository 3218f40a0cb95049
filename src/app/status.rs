//! The status bar (with the Problems panel's count), and the machine-readable status file
//! (`EDITROOM_STATUS_FILE`) that window tests read: selection, counts, the window pixel
//! where each object can be clicked, and the editing loop's state (scene, job, chat,
//! history, frame rates, focus). The app's tests also get a pixel for each door and window.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;

use super::command::{Command, CommandSender};
use super::document::Document;
use super::view::ViewState;
use super::viewport::Viewport;
use crate::catalog::Catalog;
use crate::render::OrbitCamera;
use crate::scene::Scene;

/// What the status bar says besides the document and the view.
pub struct Bar<'a> {
    /// The last thing the app said.
    pub line: &'a str,
    /// The Problems panel's count.
    pub problems: usize,
    pub frame_ms: f32,
    pub triangles: usize,
}

/// The bottom line: the last thing the app said, the problems (a click opens their panel),
/// counts and the selection.
pub fn status_bar(ui: &mut egui::Ui, doc: &Document, view: &ViewState, bar: &Bar<'_>, tx: &CommandSender) {
    ui.horizontal(|ui| {
        ui.label(bar.line);
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            ui.label(egui::RichText::new(format!("ui {:.1} ms · {} triangles", bar.frame_ms, bar.triangles)).small().weak());
            ui.separator();
            let text = match bar.problems {
                0 => egui::RichText::new("no problems").small().weak(),
                n => egui::RichText::new(format!("{n} problem(s)")).color(egui::Color32::from_rgb(230, 80, 60)),
            };
            if ui.link(text).on_hover_text("Open the Problems panel").clicked() {
                tx.send(Command::ShowProblems);
            }
            ui.separator();
            ui.label(format!("{} objects", doc.scene().objects.len()));
            if let Some(s) = view.selection() {
                ui.separator();
                ui.label(egui::RichText::new(format!("selected: {s}")).monospace());
            }
        });
    });
}

#[derive(Serialize, PartialEq, Clone, Debug)]
pub struct StatusReport {
    pub ready: bool,
    pub frame: u64,
    pub file: Option<String>,
    pub title: String,
    pub dirty: bool,
    pub selected: Option<String>,
    pub objects: usize,
    pub object_ids: Vec<String>,
    pub undo_steps: usize,
    pub collisions: Vec<(String, String)>,
    pub outside: Vec<String>,
    pub status: String,
    pub pixels_per_point: f32,
    /// Viewport rectangle in window pixels: x, y, width, height.
    pub viewport: [f32; 4],
    /// For each object, a window pixel `"x y"` where a click selects it (checked by picking).
    pub targets: BTreeMap<String, String>,
    /// For each object, its category colour `"r g b"` (sRGB): what the "Category colours"
    /// style draws it in, so a window test can check the picture itself.
    pub colors: BTreeMap<String, String>,
    #[serde(flatten)]
    pub live: LiveStatus,
}

/// The editing loop's part of the status file.
#[derive(Serialize, PartialEq, Clone, Debug, Default)]
pub struct LiveStatus {
    /// The current scene, in the scene file format.
    pub scene: serde_json::Value,
    pub job: JobStatus,
    /// The last chat messages, as text.
    pub chat: Vec<String>,
    pub history: HistoryStatus,
    pub recovery: RecoveryStatus,
    /// UI frames in the last second.
    pub fps: usize,
    /// 3D-view redraws in the last second.
    pub view_fps: u64,
    /// Milliseconds the last frames took to build (CPU, smoothed; rendering not included).
    pub ui_ms: u32,
    /// Which widget has keyboard focus (`chat` for the chat input), if any.
    pub focus: Option<String>,
    /// The unsaved-changes question while it is open: each button's window pixel `"x y"`.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub dialog: BTreeMap<String, String>,
}

#[derive(Serialize, PartialEq, Clone, Debug, Default)]
pub struct JobStatus {
    pub state: String,
    pub stage: String,
    pub step: usize,
    pub total: usize,
}

/// The history tree: nodes, the checked-out one, and leaves (one per branch).
#[derive(Serialize, PartialEq, Clone, Debug, Default)]
pub struct HistoryStatus {
    pub entries: usize,
    pub current: usize,
    pub branches: usize,
}

/// A recovery file offered at start, and how many nodes it holds.
#[derive(Serialize, PartialEq, Clone, Debug, Default)]
pub struct RecoveryStatus {
    pub offered: bool,
    pub nodes: usize,
}

/// Writes the status file when `EDITROOM_STATUS_FILE` is set and something changed.
#[derive(Default)]
pub struct StatusFile {
    path: Option<PathBuf>,
    last: Option<StatusReport>,
    targets_key: Option<String>,
    targets: BTreeMap<String, [f32; 2]>,
}

impl StatusFile {
    pub fn from_env() -> StatusFile {
        StatusFile { path: std::env::var_os("EDITROOM_STATUS_FILE").map(PathBuf::from), ..Default::default() }
    }

    pub fn enabled(&self) -> bool {
        self.path.is_some()
    }

    pub fn update(&mut self, doc: &Document, view: &ViewState, line: &str, catalog: &Catalog, viewport: &Viewport, frame: u64, live: LiveStatus) {
        let Some(path) = self.path.clone() else { return };
        let Some(rect) = viewport.rect else { return };
        let ppp = viewport.pixels_per_point;
        // Targets depend on the scene, camera and viewport only: recompute when those change.
        let key = format!("{:?}{:?}{:?}", view.camera(), rect, doc.scene().objects.iter().map(|o| (&o.id, o.position, o.size, o.yaw)).collect::<Vec<_>>());
        if self.targets_key.as_deref() != Some(&key) {
            self.targets = click_targets(doc.scene(), view.camera(), catalog, viewport);
            self.targets_key = Some(key);
        }
        let mut report = StatusReport {
            ready: true,
            frame: 0,
            file: doc.path().map(|p| p.display().to_string()),
            title: doc.title(),
            dirty: doc.dirty(),
            selected: view.selection().map(str::to_string),
            objects: doc.scene().objects.len(),
            object_ids: doc.scene().objects.iter().map(|o| o.id.clone()).collect(),
            undo_steps: doc.history().len() - 1,
            collisions: doc.issues().collisions.clone(),
            outside: doc.issues().outside.clone(),
            status: line.to_string(),
            pixels_per_point: ppp,
            viewport: [rect.min.x * ppp, rect.min.y * ppp, rect.width() * ppp, rect.height() * ppp],
            targets: self.targets.iter().map(|(k, v)| (k.clone(), format!("{} {}", v[0].round() as i64, v[1].round() as i64))).collect(),
            colors: doc
                .scene()
                .objects
                .iter()
                .map(|o| {
                    let c = crate::render::category_color(o.category).map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
                    (o.id.clone(), format!("{} {} {}", c[0], c[1], c[2]))
                })
                .collect(),
            live,
        };
        if self.last.as_ref() == Some(&report) {
            return;
        }
        self.last = Some(report.clone());
        report.frame = frame;
        if let Ok(json) = serde_json::to_string_pretty(&report) {
            // Rewritten many times a second while a job runs: atomic, not fsynced.
            let _ = crate::atomic_file::write_atomic_volatile(&path, json.as_bytes());
        }
    }
}

/// For each object, a window pixel inside its projection where picking returns it: the
/// projected centre if that works, else points of its top face and box.
pub fn click_targets(scene: &Scene, camera: &OrbitCamera, catalog: &Catalog, viewport: &Viewport) -> BTreeMap<String, [f32; 2]> {
    let mut out = BTreeMap::new();
    let Some(rect) = viewport.rect else { return out };
    let ppp = viewport.pixels_per_point;
    for (i, o) in scene.objects.iter().enumerate() {
        let m = crate::render::pick::object_matrix(o);
        let mut candidates = vec![glam::Vec3::ZERO, glam::Vec3::new(0.0, 0.45, 0.0), glam::Vec3::new(0.0, 0.2, 0.0)];
        for y in [0.45f32, 0.0, -0.2] {
            for (x, z) in [(0.25, 0.25), (-0.25, 0.25), (0.25, -0.25), (-0.25, -0.25), (0.0, 0.4), (0.0, -0.4), (0.4, 0.0), (-0.4, 0.0)] {
                candidates.push(glam::Vec3::new(x, y, z));
            }
        }
        for c in candidates {
            let p = m.transform_point3(c);
            let Some(s) = viewport.to_screen(camera, p.to_array()) else { continue };
            if !rect.shrink(2.0).contains(s) {
                continue;
            }
            if viewport.pick_at(scene, camera, catalog, s).is_some_and(|h| h.index == i) {
                out.insert(o.id.clone(), [s.x * ppp, s.y * ppp]);
                break;
            }
        }
    }
    out
}

/// For each door and window, a window pixel on it where a click selects it: points across
/// its face, its centre first.
pub fn opening_click_targets(scene: &Scene, camera: &OrbitCamera, catalog: &Catalog, viewport: &Viewport) -> BTreeMap<String, [f32; 2]> {
    let mut out = BTreeMap::new();
    let Some(rect) = viewport.rect else { return out };
    let floor = scene.room.floor_polygon();
    for o in &scene.room.openings {
        let Some(c) = super::opening_pick::outline(o, &floor) else { continue };
        let at = |u: f32, v: f32| {
            let (lo, hi) = (glam::Vec3::from(c[0]).lerp(glam::Vec3::from(c[1]), u), glam::Vec3::from(c[3]).lerp(glam::Vec3::from(c[2]), u));
            lo.lerp(hi, v)
        };
        let grid = [0.5f32, 0.3, 0.7, 0.15, 0.85];
        let found = grid.iter().flat_map(|&v| grid.iter().map(move |&u| at(u, v))).find_map(|p| {
            let s = viewport.to_screen(camera, p.to_array()).filter(|s| rect.shrink(2.0).contains(*s))?;
            (viewport.selectable_at(scene, camera, catalog, s).as_deref() == Some(o.id.as_str())).then_some(s)
        });
        if let Some(s) = found {
            out.insert(o.id.clone(), [s.x * viewport.pixels_per_point, s.y * viewport.pixels_per_point]);
        }
    }
    out
}
