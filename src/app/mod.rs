//! The desktop app (eframe 0.37 on wgpu). One state struct ([`state::AppState`]); one small
//! file per panel (viewport, inspector, catalog, chat, timeline, status); data flows one way:
//! UI → [`edit::Edit`] or a chat command → [`worker`] (planner and models on their own thread)
//! → new scene → [`history::History`] → renderer. [`edit_loop`] joins the chat, the worker and
//! the timeline.

pub mod catalog_panel;
pub mod chat;
pub mod edit;
pub mod edit_loop;
pub mod history;
pub mod inspector;
pub mod state;
pub mod status;
pub mod timeline;
pub mod viewport;
pub mod worker;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use egui::{Key, KeyboardShortcut, Modifiers};

use crate::catalog::Catalog;
use crate::render::callback::ViewportResources;
use crate::render::{Style, ViewPreset};
use state::{AfterConfirm, AppState};

/// The window's app: state plus the panels' own UI state.
pub struct EditRoomApp {
    pub state: AppState,
    pub viewport: viewport::Viewport,
    inspector: inspector::Inspector,
    catalog_panel: catalog_panel::CatalogPanel,
    status_file: status::StatusFile,
    /// The chat, the worker and the timeline.
    pub edits: edit_loop::EditLoop,
    /// The left panel shows the inspector (true) or the catalog.
    inspector_tab: bool,
    last_selection: Option<String>,
    /// When the 3D view last took a new denoising step.
    last_overlay: std::time::Instant,
    ctx_repaint_soon: bool,
    fps: edit_loop::FrameRate,
    frame: u64,
    last_title: String,
    /// Smoothed time spent building the UI (CPU), for the status bar.
    frame_ms: f32,
}

/// What to open at start.
#[derive(Debug, Clone)]
pub enum Startup {
    Demo,
    File(PathBuf),
}

impl EditRoomApp {
    /// Builds the app; installs the renderer when the context runs on wgpu.
    pub fn new(cc: &eframe::CreationContext<'_>, startup: Startup, catalog: Arc<Catalog>) -> EditRoomApp {
        let mut software = false;
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            // 4× MSAA on a GPU; none on a software rasterizer, where it costs more than the rest.
            software = rs.adapter.get_info().device_type == eframe::wgpu::DeviceType::Cpu;
            let msaa = std::env::var("EDITROOM_MSAA").ok().and_then(|v| v.parse().ok()).unwrap_or(if software { 1 } else { 4 });
            ViewportResources::install(rs, msaa);
        }
        let mut state = AppState::new(AppState::demo_scene(), None, "bedroom (demo)".into(), catalog);
        state.software_renderer = software;
        if let Startup::File(p) = &startup
            && let Err(e) = state.open(p)
        {
            state.status = format!("could not open {}: {e}", p.display());
        }
        for w in state.catalog.warnings.iter().take(3) {
            tracing::warn!("catalog: {w}");
        }
        EditRoomApp {
            state,
            viewport: viewport::Viewport::default(),
            inspector: inspector::Inspector::default(),
            catalog_panel: catalog_panel::CatalogPanel::default(),
            status_file: status::StatusFile::from_env(),
            edits: {
                let ctx = cc.egui_ctx.clone();
                edit_loop::EditLoop::new(Arc::new(move || ctx.request_repaint()))
            },
            inspector_tab: false,
            last_selection: None,
            last_overlay: std::time::Instant::now(),
            ctx_repaint_soon: false,
            fps: edit_loop::FrameRate::default(),
            frame: 0,
            last_title: String::new(),
            frame_ms: 0.0,
        }
    }

    fn open_dialog(&mut self) {
        match rfd::FileDialog::new().add_filter("EditRoom scene", &["json"]).pick_file() {
            Some(p) => self.request_open(Some(p)),
            None => self.state.status = "no file chosen (if no dialog appeared: install xdg-desktop-portal or zenity)".into(),
        }
    }

    /// Opens a file (or asks first when there are unsaved changes).
    pub fn request_open(&mut self, path: Option<PathBuf>) {
        if self.state.dirty() {
            self.state.confirm = Some(AfterConfirm::Open(path));
            return;
        }
        self.do_open(path);
    }

    fn do_open(&mut self, path: Option<PathBuf>) {
        match path {
            Some(p) => {
                if let Err(e) = self.state.open(&p) {
                    self.state.status = format!("could not open {}: {e}", p.display());
                }
            }
            None => self.open_dialog(),
        }
    }

    /// Saves; returns false when cancelled or failed.
    fn save(&mut self, save_as: bool) -> bool {
        if !save_as {
            match self.state.save() {
                Ok(true) => return true,
                Ok(false) => {}
                Err(e) => {
                    self.state.status = format!("save failed: {e}");
                    return false;
                }
            }
        }
        let name = self.state.path.as_ref().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "room.room.json".into());
        match rfd::FileDialog::new().add_filter("EditRoom scene", &["json"]).set_file_name(name).save_file() {
            Some(p) => match self.state.save_as(&p) {
                Ok(()) => true,
                Err(e) => {
                    self.state.status = format!("save failed: {e}");
                    false
                }
            },
            None => {
                self.state.status = "not saved: no file chosen (if no dialog appeared: install xdg-desktop-portal or zenity)".into();
                false
            }
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        let cmd = Modifiers::COMMAND;
        let shift_cmd = Modifiers::COMMAND | Modifiers::SHIFT;
        let pressed = |m: Modifiers, k: Key| ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(m, k)));
        if pressed(shift_cmd, Key::Z) || pressed(cmd, Key::Y) {
            self.state.redo();
        }
        if pressed(cmd, Key::Z) {
            self.state.undo();
        }
        if pressed(shift_cmd, Key::S) {
            self.save(true);
        }
        if pressed(cmd, Key::S) {
            self.save(false);
        }
        if pressed(cmd, Key::O) {
            self.request_open(None);
        }
        if pressed(cmd, Key::D)
            && let Some(id) = self.state.selection.clone()
        {
            let _ = self.state.execute(edit::Edit::Duplicate { id });
        }
        if pressed(cmd, Key::L) {
            self.edits.chat.focus();
        }
        if self.edits.busy() && ctx.input(|i| i.key_pressed(Key::Escape)) {
            self.edits.cancel();
        }
        let key = |k: Key| ctx.input(|i| i.key_pressed(k) && !i.modifiers.command);
        // Plain keys only when no text field has focus.
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        if key(Key::Comma) {
            self.edits.timeline.step_by(-1);
        }
        if key(Key::Period) {
            self.edits.timeline.step_by(1);
        }
        if (key(Key::Delete) || key(Key::Backspace))
            && let Some(id) = self.state.selection.clone()
        {
            let _ = self.state.execute(edit::Edit::Delete { id });
        }
        if key(Key::Escape) && !self.edits.busy() {
            self.state.select(None);
        }
        for (k, v) in [(Key::T, ViewPreset::Top), (Key::Num7, ViewPreset::Top), (Key::F, ViewPreset::Front), (Key::Num1, ViewPreset::Front), (Key::I, ViewPreset::Iso), (Key::Num3, ViewPreset::Iso)] {
            if key(k) {
                self.state.pending_view = Some(v);
            }
        }
        if key(Key::G) {
            self.state.snap = !self.state.snap;
        }
        if key(Key::B) {
            self.state.render.style = if self.state.render.style == Style::Boxes { Style::Shaded } else { Style::Boxes };
        }
    }

    fn menu(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…  (Ctrl+O)").clicked() {
                    ui.close();
                    self.request_open(None);
                }
                if ui.button("Save  (Ctrl+S)").clicked() {
                    ui.close();
                    self.save(false);
                }
                if ui.button("Save as…  (Ctrl+Shift+S)").clicked() {
                    ui.close();
                    self.save(true);
                }
                ui.menu_button("Open recent", |ui| {
                    if self.state.recent.is_empty() {
                        ui.label("(none yet)");
                    }
                    for p in self.state.recent.clone() {
                        if ui.button(p.display().to_string()).clicked() {
                            ui.close();
                            self.request_open(Some(p));
                        }
                    }
                });
                ui.menu_button("Open demo room", |ui| {
                    for name in ["bedroom", "living_room", "dining_room"] {
                        if ui.button(name).clicked() {
                            ui.close();
                            let p = crate::catalog::paths::assets_dir().join(format!("scenes/{name}.room.json"));
                            self.request_open(Some(p));
                        }
                    }
                });
                ui.separator();
                if ui.button("Quit").clicked() {
                    ui.close();
                    ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                }
            });
            ui.menu_button("Edit", |ui| {
                let undo = self.state.history.undo_label().map(|l| format!("Undo {l}  (Ctrl+Z)")).unwrap_or_else(|| "Undo".into());
                if ui.add_enabled(self.state.history.can_undo(), egui::Button::new(undo)).clicked() {
                    self.state.undo();
                }
                let redo = self.state.history.redo_label().map(|l| format!("Redo {l}  (Ctrl+Shift+Z)")).unwrap_or_else(|| "Redo".into());
                if ui.add_enabled(self.state.history.can_redo(), egui::Button::new(redo)).clicked() {
                    self.state.redo();
                }
                ui.separator();
                let sel = self.state.selection.clone();
                if ui.add_enabled(sel.is_some(), egui::Button::new("Duplicate  (Ctrl+D)")).clicked() {
                    let _ = self.state.execute(edit::Edit::Duplicate { id: sel.clone().unwrap_or_default() });
                }
                if ui.add_enabled(sel.is_some(), egui::Button::new("Delete  (Del)")).clicked() {
                    let _ = self.state.execute(edit::Edit::Delete { id: sel.unwrap_or_default() });
                }
                ui.checkbox(&mut self.state.snap, "Snap to grid and 15°  (G)");
            });
            ui.menu_button("View", |ui| {
                for (label, v) in [("Top  (T)", ViewPreset::Top), ("Front  (F)", ViewPreset::Front), ("Iso  (I)", ViewPreset::Iso)] {
                    if ui.button(label).clicked() {
                        self.state.pending_view = Some(v);
                    }
                }
                ui.separator();
                ui.radio_value(&mut self.state.render.style, Style::Shaded, "Shaded");
                ui.radio_value(&mut self.state.render.style, Style::Flat, "Category colours");
                ui.radio_value(&mut self.state.render.style, Style::Boxes, "Boxes  (B)");
                ui.checkbox(&mut self.state.render.grid, "Grid");
                ui.checkbox(&mut self.state.render.shadows, "Shadows");
            });
        });
    }

    /// What the 3D view shows of the denoising: every scrubbed step at once; live steps at
    /// most every `LIVE_REDRAW_S` on a software rasterizer, where one 3D frame costs ~0.1 s
    /// and the UI must keep its frame rate (steps in between are skipped).
    fn update_overlay(&mut self) {
        const LIVE_REDRAW_S: f32 = 0.25;
        let live = self.edits.busy();
        let due = self.last_overlay.elapsed().as_secs_f32() >= LIVE_REDRAW_S;
        if !live || !self.state.software_renderer || due {
            let shown = self.edits.timeline.shown();
            if shown != self.state.overlay {
                self.state.overlay = shown;
                self.last_overlay = std::time::Instant::now();
            }
        }
        if live {
            // The spinner and progress text animate while the worker runs.
            self.ctx_repaint_soon = true;
        }
    }

    /// The left panel: the inspector or the catalog browser, as tabs; selecting an object
    /// brings the inspector up.
    fn tools(&mut self, ui: &mut egui::Ui) {
        if self.state.selection.is_some() && self.state.selection != self.last_selection {
            self.inspector_tab = true;
        }
        self.last_selection = self.state.selection.clone();
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.inspector_tab, true, "Inspector");
            ui.selectable_value(&mut self.inspector_tab, false, "Catalog");
        });
        ui.separator();
        if self.inspector_tab {
            egui::ScrollArea::vertical().show(ui, |ui| {
                self.inspector.ui(ui, &mut self.state);
                ui.separator();
                status::problems(ui, &mut self.state);
            });
        } else {
            self.catalog_panel.ui(ui, &mut self.state);
        }
    }

    /// The editing loop's part of the status file.
    fn live_status(&self, ctx: &egui::Context) -> status::LiveStatus {
        let (state, stage, step, total) = self.edits.job_state();
        let focus = ctx.memory(|m| m.focused()).map(|id| if id == egui::Id::unique(chat::INPUT_ID) { "chat".to_string() } else { format!("{id:?}") });
        let chat = self.edits.chat.entries().iter().rev().take(12).rev().map(|e| e.text()).collect();
        status::LiveStatus {
            scene: crate::scene::io::to_value(&self.state.scene),
            job: status::JobStatus { state: state.into(), stage: stage.into(), step, total },
            chat,
            history: status::HistoryStatus { entries: self.state.history.len(), current: self.state.history.cursor() },
            fps: self.fps.ui_fps(),
            view_fps: self.fps.view_fps(),
            focus,
        }
    }

    fn confirm_dialog(&mut self, ctx: &egui::Context) {
        let Some(after) = self.state.confirm.clone() else { return };
        let mut choice = None;
        egui::Modal::new(egui::Id::unique("unsaved")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!("Save the changes to {} first?", self.state.file_label()));
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    choice = Some(0);
                }
                if ui.button("Discard").clicked() {
                    choice = Some(1);
                }
                if ui.button("Cancel").clicked() {
                    choice = Some(2);
                }
            });
        });
        let Some(c) = choice else { return };
        self.state.confirm = None;
        let proceed = match c {
            0 => self.save(false),
            1 => true,
            _ => false,
        };
        if proceed {
            match after {
                AfterConfirm::Quit => {
                    self.state.allow_close = true;
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
                AfterConfirm::Open(p) => {
                    // Discarding means the next open must not ask again.
                    self.state.saved_revision = Some(self.state.history.revision());
                    self.state.cancel_preview();
                    self.do_open(p);
                }
            }
        }
    }
}

impl eframe::App for EditRoomApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let started = std::time::Instant::now();
        self.frame += 1;

        if ctx.input(|i| i.viewport().close_requested()) && self.state.dirty() && !self.state.allow_close {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.state.confirm = Some(AfterConfirm::Quit);
        }
        self.shortcuts(&ctx);

        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        let tris = frame
            .wgpu_render_state()
            .and_then(|rs| rs.renderer.read().callback_resources.get::<ViewportResources>().map(|r| r.last_stats.triangles))
            .unwrap_or(0);
        self.edits.pump(&mut self.state);
        egui::Panel::bottom("status").show(ui, |ui| status::status_bar(ui, &self.state, self.frame_ms, tris));
        egui::Panel::bottom("timeline").resizable(false).show(ui, |ui| self.edits.timeline.ui(ui));
        egui::Panel::left("tools").default_size(290.0).resizable(true).show(ui, |ui| self.tools(ui));
        let room = self.state.scene.room.room_type;
        let busy = self.edits.busy();
        let actions = egui::Panel::right("chat").default_size(300.0).resizable(true).show(ui, |ui| self.edits.chat.ui(ui, room, busy)).inner;
        self.edits.act(&mut self.state, actions);
        self.state.highlight = self.edits.chat.hovered.clone();
        self.update_overlay();
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.viewport.ui(ui, &mut self.state));
        self.confirm_dialog(&ctx);

        let title = self.state.title();
        if title != self.last_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.last_title = title;
        }
        let rendered = frame
            .wgpu_render_state()
            .and_then(|rs| rs.renderer.read().callback_resources.get::<ViewportResources>().map(|r| r.rendered_frames))
            .unwrap_or(0);
        self.fps.tick(rendered);
        if self.status_file.enabled() {
            let live = self.live_status(&ctx);
            self.status_file.update(&self.state, &self.viewport, self.frame, live);
        }
        if std::mem::take(&mut self.ctx_repaint_soon) {
            ctx.request_repaint();
        }
        let ms = started.elapsed().as_secs_f32() * 1000.0;
        self.frame_ms = if self.frame_ms == 0.0 { ms } else { self.frame_ms * 0.8 + ms * 0.2 };
    }
}

/// Runs the app in a window.
pub fn run(startup: Startup) -> anyhow::Result<()> {
    let catalog = Arc::new(Catalog::standard());
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]).with_min_inner_size([640.0, 400.0]).with_title("EditRoom").with_app_id("editroom"),
        multisampling: 0,
        depth_buffer: 0,
        ..Default::default()
    };
    eframe::run_native("EditRoom", options, Box::new(move |cc| Ok(Box::new(EditRoomApp::new(cc, startup, catalog)))))
        .map_err(|e| anyhow::anyhow!("could not start the window: {e}"))
}

/// Opens a file in the app (the `open` subcommand).
pub fn run_file(path: &Path) -> anyhow::Result<()> {
    anyhow::ensure!(path.is_file(), "{}: no such file", path.display());
    run(Startup::File(path.to_path_buf()))
}
