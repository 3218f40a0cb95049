//! The view: what is selected, the camera, view options and what the 3D view shows over the
//! scene (a denoising step, a highlighted object). Not part of the document: none of it is
//! saved with the scene or undone. Panels read it; commands change it.

use crate::render::{OrbitCamera, RenderOptions};
use crate::scene::{Object, Opening, Scene};

use super::timeline::Overlay;

pub struct ViewState {
    selection: Option<String>,
    camera: OrbitCamera,
    render: RenderOptions,
    snap: bool,
    overlay: Option<Overlay>,
    highlight: Option<String>,
    software_renderer: bool,
    compare: Option<(usize, usize)>,
    snap_steps: [f32; 3],
}

impl ViewState {
    pub fn new(software_renderer: bool) -> ViewState {
        ViewState {
            selection: None,
            camera: OrbitCamera::default(),
            render: RenderOptions::default(),
            snap: true,
            overlay: None,
            highlight: None,
            software_renderer,
            compare: None,
            snap_steps: [0.1, 15.0, 0.05],
        }
    }

    pub fn selection(&self) -> Option<&str> {
        self.selection.as_deref()
    }

    /// The selected object of `scene`.
    pub fn selected<'a>(&self, scene: &'a Scene) -> Option<&'a Object> {
        self.selection.as_deref().and_then(|id| scene.get(id))
    }

    /// The selected door or window of `scene`.
    pub fn selected_opening<'a>(&self, scene: &'a Scene) -> Option<&'a Opening> {
        self.selection.as_deref().and_then(|id| scene.room.opening(id))
    }

    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }

    pub fn render(&self) -> RenderOptions {
        self.render
    }

    /// Drags snap to 10 cm, 15° and 5 %.
    pub fn snap(&self) -> bool {
        self.snap
    }

    /// What the 3D view shows instead of the scene: a denoising step (live or scrubbed).
    pub fn overlay(&self) -> Option<&Overlay> {
        self.overlay.as_ref()
    }

    /// A chat chip under the pointer names this object.
    pub fn highlight(&self) -> Option<&str> {
        self.highlight.as_deref()
    }

    /// The object drawn highlighted: a chat chip under the pointer, else the selection.
    pub fn highlighted(&self) -> Option<&str> {
        self.highlight.as_deref().or(self.selection.as_deref())
    }

    /// The 3D view runs on a software rasterizer (draw less, at lower resolution while dragging).
    pub fn software_renderer(&self) -> bool {
        self.software_renderer
    }

    /// What drags snap to: metres, degrees, scale fraction.
    pub fn snap_steps(&self) -> [f32; 3] {
        self.snap_steps
    }

    pub(super) fn set_snap_steps(&mut self, s: [f32; 3]) {
        self.snap_steps = s;
    }

    /// The history nodes being compared (A, B).
    pub fn compare(&self) -> Option<(usize, usize)> {
        self.compare
    }

    pub(super) fn set_compare(&mut self, c: Option<(usize, usize)>) {
        self.compare = c;
    }

    /// Selects `id` if `scene` has it as an object, a door or a window (else nothing).
    pub(super) fn select(&mut self, id: Option<String>, scene: &Scene) {
        self.selection = id.filter(|i| selectable(scene, i));
    }

    /// Drops a selection the scene no longer has.
    pub(super) fn follow(&mut self, scene: &Scene) {
        if self.selection.as_deref().is_some_and(|id| !selectable(scene, id)) {
            self.selection = None;
        }
    }

    pub(super) fn set_camera(&mut self, c: OrbitCamera) {
        self.camera = c;
    }

    pub(super) fn set_render(&mut self, r: RenderOptions) {
        self.render = r;
    }

    pub(super) fn set_snap(&mut self, on: bool) {
        self.snap = on;
    }

    pub(super) fn set_overlay(&mut self, o: Option<Overlay>) {
        self.overlay = o;
    }

    pub(super) fn set_highlight(&mut self, id: Option<String>) {
        self.highlight = id;
    }
}

/// An object's, a door's or a window's id in `scene` (ids are unique across all three).
fn selectable(scene: &Scene, id: &str) -> bool {
    scene.get(id).is_some() || scene.room.opening(id).is_some()
}
