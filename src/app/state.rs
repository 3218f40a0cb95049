//! The app's one state struct: the document (history, working scene, file), the selection,
//! the camera, view options and the catalog. Panels read it and change it only through the
//! methods here (edits go through [`super::edit`] and the history).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::catalog::{Catalog, paths};
use crate::render::{OrbitCamera, RenderOptions, ViewPreset};
use crate::scene::collision::{collisions, out_of_room};
use crate::scene::{self, Category, Scene};

use super::edit::{self, Edit};
use super::history::History;

/// Collisions and objects outside the room, by id.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Issues {
    pub collisions: Vec<(String, String)>,
    pub outside: Vec<String>,
}

impl Issues {
    pub fn of(s: &Scene) -> Issues {
        let id = |i: usize| s.objects[i].id.clone();
        Issues { collisions: collisions(s).into_iter().map(|(i, j)| (id(i), id(j))).collect(), outside: out_of_room(s).into_iter().map(id).collect() }
    }

    /// Every id involved in an issue (drawn tinted).
    pub fn flagged(&self) -> Vec<String> {
        let mut v: Vec<String> = self.collisions.iter().flat_map(|(a, b)| [a.clone(), b.clone()]).chain(self.outside.iter().cloned()).collect();
        v.sort();
        v.dedup();
        v
    }

    pub fn is_empty(&self) -> bool {
        self.collisions.is_empty() && self.outside.is_empty()
    }
}

/// What to do once the "unsaved changes" question is answered.
#[derive(Debug, Clone, PartialEq)]
pub enum AfterConfirm {
    Quit,
    Open(Option<PathBuf>),
}

/// The catalog browser's filter.
#[derive(Debug, Clone, Default)]
pub struct CatalogFilter {
    pub text: String,
    pub category: Option<Category>,
    pub with_mesh_only: bool,
}

const MAX_RECENT: usize = 10;

pub struct AppState {
    pub history: History,
    /// The scene shown: the history's current scene, or a preview while a drag is under way.
    pub scene: Scene,
    pub path: Option<PathBuf>,
    /// A name for the title when there is no path (the bundled demo).
    pub name: String,
    pub saved_revision: Option<u64>,
    pub selection: Option<String>,
    pub camera: OrbitCamera,
    /// A preset to apply once the viewport knows its aspect ratio.
    pub pending_view: Option<ViewPreset>,
    pub render: RenderOptions,
    pub snap: bool,
    pub catalog: Arc<Catalog>,
    pub catalog_filter: CatalogFilter,
    pub issues: Issues,
    pub recent: Vec<PathBuf>,
    pub status: String,
    pub confirm: Option<AfterConfirm>,
    pub allow_close: bool,
    /// Set when the app should close (after confirmation).
    pub quit_requested: bool,
    /// The 3D view runs on a software rasterizer: render at half resolution while dragging.
    pub software_renderer: bool,
    /// What the 3D view shows instead of the scene: a denoising step (live or scrubbed).
    pub overlay: Option<super::timeline::Overlay>,
    /// An object to highlight (a chat chip under the pointer).
    pub highlight: Option<String>,
}

impl AppState {
    pub fn new(scene: Scene, path: Option<PathBuf>, name: String, catalog: Arc<Catalog>) -> AppState {
        let issues = Issues::of(&scene);
        AppState {
            history: History::new(scene.clone()),
            scene,
            path,
            name,
            saved_revision: Some(0),
            selection: None,
            camera: OrbitCamera::default(),
            pending_view: Some(ViewPreset::Iso),
            render: RenderOptions::default(),
            snap: true,
            catalog,
            catalog_filter: CatalogFilter { with_mesh_only: true, ..Default::default() },
            issues,
            recent: load_recent(),
            status: String::new(),
            confirm: None,
            allow_close: false,
            quit_requested: false,
            software_renderer: false,
            overlay: None,
            highlight: None,
        }
    }

    /// The bundled demo bedroom (embedded, so it opens even without the assets folder).
    pub fn demo_scene() -> Scene {
        scene::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).expect("the bundled bedroom is valid")
    }

    pub fn dirty(&self) -> bool {
        self.saved_revision != Some(self.history.revision()) || self.scene != *self.history.current()
    }

    pub fn file_label(&self) -> String {
        match &self.path {
            Some(p) => p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string()),
            None => self.name.clone(),
        }
    }

    /// "bedroom.room.json ● — EditRoom".
    pub fn title(&self) -> String {
        format!("{}{} — EditRoom", self.file_label(), if self.dirty() { " ●" } else { "" })
    }

    fn refresh(&mut self) {
        self.issues = Issues::of(&self.scene);
        if let Some(id) = &self.selection
            && self.scene.get(id).is_none()
        {
            self.selection = None;
        }
    }

    pub fn selected(&self) -> Option<&scene::Object> {
        self.selection.as_deref().and_then(|id| self.scene.get(id))
    }

    pub fn select(&mut self, id: Option<String>) {
        self.selection = id.filter(|i| self.scene.get(i).is_some());
    }

    /// Applies an edit to the committed scene and records it as one history step.
    pub fn execute(&mut self, e: Edit) -> Result<(), String> {
        let base = self.history.current().clone();
        match edit::apply(&base, &e) {
            Ok(out) => {
                self.history.commit(out.scene.clone(), out.label.clone());
                self.scene = out.scene;
                if let Some(sel) = out.select {
                    self.selection = sel;
                }
                self.status = out.label;
                self.refresh();
                Ok(())
            }
            Err(msg) => {
                self.status = format!("cannot: {msg}");
                Err(msg)
            }
        }
    }

    /// Records a scene made elsewhere (a chat edit) as one history step, selecting `select`.
    pub fn apply_scene(&mut self, scene: Scene, label: String, select: Option<String>) {
        if self.history.commit(scene.clone(), label.clone()) {
            self.scene = scene;
            if select.is_some() {
                self.selection = select;
            }
            self.status = label;
            self.refresh();
        }
    }

    /// Shows a scene without recording it (during a drag).
    pub fn preview(&mut self, s: Scene) {
        self.scene = s;
        self.refresh();
    }

    /// Records the previewed scene as one step (the end of a drag); invalid previews revert.
    pub fn commit_preview(&mut self, label: &str) {
        if scene::io::validate(&self.scene).is_err() {
            self.status = "cannot: the dragged object left valid bounds; reverted".into();
            self.cancel_preview();
            return;
        }
        if self.history.commit(self.scene.clone(), label) {
            self.status = label.to_string();
        }
    }

    pub fn cancel_preview(&mut self) {
        self.scene = self.history.current().clone();
        self.refresh();
    }

    pub fn undo(&mut self) {
        let label = self.history.undo_label().map(|s| s.to_string());
        if let Some(s) = self.history.undo() {
            self.scene = s.clone();
            self.status = format!("undo {}", label.unwrap_or_default());
            self.refresh();
        }
    }

    pub fn redo(&mut self) {
        let label = self.history.redo_label().map(|s| s.to_string());
        if let Some(s) = self.history.redo() {
            self.scene = s.clone();
            self.status = format!("redo {}", label.unwrap_or_default());
            self.refresh();
        }
    }

    /// Replaces the document with a file's scene.
    pub fn open(&mut self, path: &Path) -> Result<(), String> {
        let s = scene::load(path).map_err(|e| e.to_string())?;
        self.history = History::new(s.clone());
        self.scene = s;
        self.path = Some(path.to_path_buf());
        self.saved_revision = Some(self.history.revision());
        self.selection = None;
        self.pending_view = Some(ViewPreset::Iso);
        self.status = format!("opened {}", path.display());
        self.remember(path);
        self.refresh();
        Ok(())
    }

    /// Saves to the current path; `Ok(false)` when there is none (ask for one).
    pub fn save(&mut self) -> Result<bool, String> {
        let Some(p) = self.path.clone() else { return Ok(false) };
        self.save_as(&p)?;
        Ok(true)
    }

    pub fn save_as(&mut self, path: &Path) -> Result<(), String> {
        scene::save(path, &self.scene).map_err(|e| e.to_string())?;
        self.history.commit(self.scene.clone(), "save");
        self.path = Some(path.to_path_buf());
        self.saved_revision = Some(self.history.revision());
        self.status = format!("saved {}", path.display());
        self.remember(path);
        Ok(())
    }

    fn remember(&mut self, path: &Path) {
        let p = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        self.recent.retain(|r| r != &p);
        self.recent.insert(0, p);
        self.recent.truncate(MAX_RECENT);
        save_recent(&self.recent);
    }
}

fn recent_file() -> Option<PathBuf> {
    paths::config_dir().map(|d| d.join("recent.json"))
}

fn load_recent() -> Vec<PathBuf> {
    let Some(f) = recent_file() else { return Vec::new() };
    let Ok(text) = std::fs::read_to_string(f) else { return Vec::new() };
    serde_json::from_str::<Vec<PathBuf>>(&text).unwrap_or_default().into_iter().take(MAX_RECENT).collect()
}

fn save_recent(list: &[PathBuf]) {
    let Some(f) = recent_file() else { return };
    if let Some(d) = f.parent() {
        let _ = std::fs::create_dir_all(d);
    }
    if let Ok(json) = serde_json::to_string_pretty(list) {
        let _ = crate::atomic_file::write_atomic(&f, json.as_bytes());
    }
}
