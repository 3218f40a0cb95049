//! The desktop app (eframe 0.37 on wgpu). The state is split in two: the [`document::Document`]
//! (scene and history) and the [`view::ViewState`] (selection, camera, overlays); each panel
//! (viewport, inspector, doors and windows, catalog, chat, timeline, problems, status, menu)
//! has its own small file and state. Data flows one way: a panel sends a [`command::Command`]
//! (a manual [`edit::Edit`], or a chat command that [`edit_loop`] hands to the [`worker`],
//! whose result comes back as a command) → the app handles the queue once per frame → new
//! node of the project's [`crate::project::HistoryTree`] → renderer.

pub mod catalog_panel;
pub mod chat;
pub mod command;
pub mod document;
pub mod edit;
pub mod edit_loop;
mod files;
pub mod history_panel;
pub mod homes;
pub mod inspector;
pub mod menu;
pub mod opening_edit;
pub mod opening_inspector;
pub mod opening_pick;
pub mod openings_panel;
pub mod problems_panel;
pub mod recent;
pub mod settings;
pub mod settings_window;
pub mod status;
pub mod thumbnails;
pub mod timeline;
pub mod view;
pub mod viewport;
pub mod worker;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use egui::{Key, KeyboardShortcut, Modifiers};

use crate::catalog::Catalog;
use crate::render::callback::ViewportResources;
use crate::render::{Style, ViewPreset};
use command::{Command, CommandReceiver, CommandSender};
use document::Document;
use edit::Edit;
use view::ViewState;

/// What a file dialog that did not appear leaves us to say.
const NO_DIALOG: &str = "no file chosen (if no dialog appeared: install xdg-desktop-portal or zenity)";

/// How often, at most, the worker's progress is drawn.
const WORKER_REDRAW: std::time::Duration = std::time::Duration::from_millis(100);

/// What to do once the "unsaved changes" question is answered.
#[derive(Debug, Clone, PartialEq)]
enum AfterConfirm {
    Quit,
    Open(Option<PathBuf>),
}

/// The window's app: the document, the view, the panels (each with its own state) and the
/// command queue that is the only way the first two change.
pub struct EditRoomApp {
    doc: Document,
    view: ViewState,
    catalog: Arc<Catalog>,
    tx: CommandSender,
    rx: CommandReceiver,
    /// The status bar's line: the last thing the app said.
    status_line: String,
    recent: recent::RecentFiles,
    confirm: Option<AfterConfirm>,
    /// The unsaved-changes question's buttons as drawn last frame (label, centre in points),
    /// for the status file.
    dialog_buttons: Vec<(String, egui::Pos2)>,
    allow_close: bool,
    viewport: viewport::Viewport,
    inspector: inspector::Inspector,
    catalog_panel: catalog_panel::CatalogPanel,
    status_file: status::StatusFile,
    /// The chat, the worker and the timeline.
    edits: edit_loop::EditLoop,
    history_panel: history_panel::HistoryPanel,
    problems_panel: problems_panel::ProblemsPanel,
    settings: settings::Settings,
    settings_window: settings_window::SettingsWindow,
    /// What the left panel shows.
    tab: Tab,
    /// The document's change count at the last recovery write, and when that was.
    autosaved: Option<u64>,
    last_autosave: std::time::Instant,
    /// A recovery file left by a crashed session, offered at start.
    recovery_offer: Option<crate::project::recovery::Offer>,
    /// The checked-out node and the tree's size last frame (a walk in the tree shows that
    /// branch's chat).
    last_node: (usize, usize),
    last_selection: Option<String>,
    /// When the 3D view last took a new denoising step.
    last_overlay: std::time::Instant,
    fps: edit_loop::FrameRate,
    frame: u64,
    last_title: String,
    /// Smoothed time spent building the UI (CPU), for the status bar.
    frame_ms: f32,
    /// Repaint every frame (`EDITROOM_CONTINUOUS_REPAINT=1`): measures the UI's own frame rate.
    continuous: bool,
    /// A Sweet Home 3D home with several rooms, waiting for the designer to pick one.
    room_choice: Option<homes::RoomChoice>,
}

/// The left panel's tabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tab {
    Inspector,
    Catalog,
    History,
}

/// What to open at start.
#[derive(Debug, Clone)]
pub enum Startup {
    /// The bundled bedroom; a recovery file left by a crash is offered.
    Demo,
    /// A project or a scene file.
    File(PathBuf),
    /// The newest recovery file, without asking (`editroom --recover`).
    Recover,
}

impl EditRoomApp {
    /// Builds the app with the stored settings and the planner they and the environment name
    /// (the offline rules planner by default); installs the renderer when the context runs on
    /// wgpu.
    pub fn new(cc: &eframe::CreationContext<'_>, startup: Startup, catalog: Arc<Catalog>) -> EditRoomApp {
        let (stored, warning) = settings::Settings::load();
        let (planner, note) = stored.planner(&|k| std::env::var(k).ok());
        EditRoomApp::build(cc, startup, catalog, planner, note.or(warning), stored)
    }

    /// [`new`](Self::new) with a given planner; `note` opens the chat (why a planner is not used).
    pub fn with_planner(cc: &eframe::CreationContext<'_>, startup: Startup, catalog: Arc<Catalog>, planner: worker::PlannerSetting, note: Option<String>) -> EditRoomApp {
        let (stored, _) = settings::Settings::load();
        EditRoomApp::build(cc, startup, catalog, planner, note, stored)
    }

    fn build(cc: &eframe::CreationContext<'_>, startup: Startup, catalog: Arc<Catalog>, planner: worker::PlannerSetting, note: Option<String>, stored: settings::Settings) -> EditRoomApp {
        let mut software = false;
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            // 4× MSAA on a GPU; none on a software rasterizer, where it costs more than the rest.
            software = rs.adapter.get_info().device_type == eframe::wgpu::DeviceType::Cpu;
            let msaa = std::env::var("EDITROOM_MSAA").ok().and_then(|v| v.parse().ok()).unwrap_or(if software { 1 } else { 4 });
            ViewportResources::install(rs, msaa);
        }
        if software {
            // Feathered (anti-aliased) shape edges cost a software rasterizer more triangles and
            // blending than they are worth; text keeps its anti-aliasing.
            cc.egui_ctx.tessellation_options_mut(|o| o.feathering = false);
        }
        for w in catalog.warnings.iter().take(3) {
            tracing::warn!("catalog: {w}");
        }
        let (tx, rx) = command::channel();
        let ctx = cc.egui_ctx.clone();
        let mut app = EditRoomApp {
            doc: Document::demo(),
            view: ViewState::new(software),
            catalog,
            tx,
            rx,
            status_line: String::new(),
            recent: recent::RecentFiles::load(),
            confirm: None,
            dialog_buttons: Vec::new(),
            allow_close: false,
            viewport: viewport::Viewport::default(),
            inspector: inspector::Inspector::default(),
            catalog_panel: catalog_panel::CatalogPanel::default(),
            status_file: status::StatusFile::from_env(),
            // The worker's events (progress every denoising step) are drawn ten times a second at
            // most: a frame on a software rasterizer takes both cores the worker needs. Input
            // still gets its frames at once.
            edits: edit_loop::EditLoop::new(Arc::new(move || ctx.request_repaint_after(WORKER_REDRAW)), planner, note),
            history_panel: history_panel::HistoryPanel::default(),
            problems_panel: problems_panel::ProblemsPanel::default(),
            settings: settings::Settings::default(),
            settings_window: settings_window::SettingsWindow::default(),
            tab: Tab::Inspector,
            autosaved: Some(0),
            last_autosave: std::time::Instant::now(),
            recovery_offer: None,
            last_node: (0, 1),
            last_selection: None,
            last_overlay: std::time::Instant::now(),
            fps: edit_loop::FrameRate::default(),
            frame: 0,
            last_title: String::new(),
            frame_ms: 0.0,
            continuous: std::env::var("EDITROOM_CONTINUOUS_REPAINT").is_ok_and(|v| v == "1"),
            room_choice: None,
        };
        app.apply_settings(stored, false);
        let offers = crate::project::recovery::offers();
        match startup {
            Startup::File(p) => app.open_file(&p),
            Startup::Recover => match offers.first() {
                Some(o) => app.restore(o.clone()),
                None => app.status_line = "nothing to recover".into(),
            },
            Startup::Demo => app.recovery_offer = offers.into_iter().next(),
        }
        app
    }

    pub fn doc(&self) -> &Document {
        &self.doc
    }

    pub fn view(&self) -> &ViewState {
        &self.view
    }

    pub fn viewport(&self) -> &viewport::Viewport {
        &self.viewport
    }

    pub fn edits(&self) -> &edit_loop::EditLoop {
        &self.edits
    }

    /// Takes settings for this run only: not stored, the planner kept (as at start). Tests use it
    /// to make a job long enough that a cancel surely lands while it runs.
    pub fn use_settings_unsaved(&mut self, s: settings::Settings) {
        self.apply_settings(s, false);
    }

    pub fn catalog(&self) -> &Arc<Catalog> {
        &self.catalog
    }

    pub fn catalog_panel_mut(&mut self) -> &mut catalog_panel::CatalogPanel {
        &mut self.catalog_panel
    }

    pub fn status_line(&self) -> &str {
        &self.status_line
    }

    pub fn problems_panel(&self) -> &problems_panel::ProblemsPanel {
        &self.problems_panel
    }

    /// Queues a command, as a panel would (handled at the end of the next frame).
    pub fn send(&self, c: Command) {
        self.tx.send(c);
    }

    /// For each object, a window pixel where a click selects it (tests, the status file).
    pub fn click_targets(&self) -> std::collections::BTreeMap<String, [f32; 2]> {
        status::click_targets(self.doc.scene(), self.view.camera(), &self.catalog, &self.viewport)
    }

    /// For each door and window in view, a window pixel where a click selects it (tests).
    pub fn opening_click_targets(&self) -> std::collections::BTreeMap<String, [f32; 2]> {
        status::opening_click_targets(self.doc.scene(), self.view.camera(), &self.catalog, &self.viewport)
    }

    /// Handles every queued command, in order; true when there were any.
    /// Handles the queued commands; true when one changed what the next frame shows. While
    /// the worker runs, a status line (its progress) alone is not worth a frame at once: the
    /// worker's wake asks for one within `WORKER_REDRAW`. (Counting it drew a frame per
    /// denoising step, 40–50 a second, and on a software rasterizer made the worker's edit
    /// take 1.8× its time.)
    fn handle_commands(&mut self, ctx: &egui::Context) -> bool {
        let commands = self.rx.drain();
        let busy = self.edits.busy();
        let any = commands.iter().any(|c| !(busy && matches!(c, Command::Status(_))));
        for c in commands {
            self.handle(ctx, c);
        }
        self.view.follow(self.doc.scene());
        any
    }

    fn handle(&mut self, ctx: &egui::Context, c: Command) {
        match c {
            Command::Open(p) => self.request_open(p),
            Command::Save { ask } => {
                self.save(ask);
            }
            Command::SaveTo(p) => {
                self.save_to(&p);
            }
            Command::SaveScene => self.save_scene(),
            Command::OpenHomeRoom { path, room } => self.open_home(&path, Some(room)),
            Command::ExportSh3d(p) => self.export_sh3d(p),
            Command::ExportGlb(p) => self.export_glb(p),
            Command::ImportModel { path, category } => match catalog_panel::import_file(&mut self.catalog, &path, category) {
                Ok(id) => {
                    self.status_line = format!("imported {} as {id}", path.display());
                    self.catalog_panel.show_category(category);
                }
                Err(e) => self.status_line = format!("import failed: {e}"),
            },
            Command::Quit => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
            Command::Status(s) => self.status_line = s,
            Command::ShowSettings => self.settings_window.show(&self.settings),
            Command::ShowProblems => self.problems_panel.show(),
            Command::Rerun(id) => self.rerun(id),
            Command::ApplySettings(s) => self.apply_settings(*s, true),
            c => {
                if !self.handle_view(&c) {
                    self.handle_edit(c);
                }
            }
        }
    }

    /// Commands that change only the view; false for any other.
    fn handle_view(&mut self, c: &Command) -> bool {
        match c {
            Command::Select(id) => self.view.select(id.clone(), self.doc.scene()),
            Command::SetCamera(cam) => self.view.set_camera(*cam),
            Command::SetView(v) => self.viewport.show_preset(*v),
            Command::SetRenderOptions(r) => self.view.set_render(*r),
            Command::SetSnap(on) => self.view.set_snap(*on),
            Command::SetOverlay(o) => self.view.set_overlay(o.clone()),
            Command::Highlight(id) => self.view.set_highlight(id.clone()),
            Command::Compare(pair) => self.view.set_compare(*pair),
            _ => return false,
        }
        true
    }

    /// Commands that change the document: each is one node of the history tree, a walk in it,
    /// or a preview.
    fn handle_edit(&mut self, c: Command) {
        let said = match c {
            Command::Edit(e) => match self.doc.execute(&e) {
                Ok(change) => {
                    if let Some(sel) = change.select {
                        self.view.select(sel, self.doc.scene());
                    }
                    Some(change.label)
                }
                Err(m) => Some(format!("cannot: {m}")),
            },
            Command::Preview(s) => {
                self.doc.preview(s);
                None
            }
            Command::CommitPreview(label) => match self.doc.commit_preview(&label) {
                Ok(true) => Some(label),
                Ok(false) => None,
                Err(m) => Some(format!("cannot: {m}")),
            },
            Command::CancelPreview => {
                self.doc.cancel_preview();
                None
            }
            Command::ApplyScene { scene, info, chat, select, supersedes } => match self.doc.room_for_a_node() {
                Err(m) => Some(format!("cannot: {m}")),
                Ok(()) => self.apply_scene(scene, info, chat, select, supersedes),
            },
            Command::Undo => self.doc.undo().map(|l| format!("undo {l}")),
            Command::Redo => self.doc.redo().map(|l| format!("redo {l}")),
            Command::Checkout(id) => self.doc.checkout(id).then(|| format!("checked out node {id}")),
            Command::RenameNode(id, name) => {
                self.doc.rename(id, name);
                None
            }
            Command::StarNode(id, on) => {
                self.doc.star(id, on);
                None
            }
            _ => None,
        };
        if let Some(s) = said {
            self.status_line = s;
        }
    }

    /// A chat result (or a choice of one) becomes a node; a choice takes the place of the
    /// result it `supersedes` when that is still the current step: the result stays in the tree
    /// as a sibling, named superseded, so the history shows which one the designer chose.
    fn apply_scene(&mut self, scene: crate::scene::Scene, info: crate::project::NodeInfo, chat: Vec<String>, select: Option<String>, supersedes: Option<String>) -> Option<String> {
        if let Some(old) = supersedes
            && self.doc.history().undo_label() == Some(old.as_str())
        {
            let id = self.doc.history().current_id();
            if self.doc.history().node(id).is_some_and(|n| n.name.is_none()) {
                self.doc.rename(id, Some(format!("superseded by: {}", info.label)));
            }
            self.doc.undo();
        }
        let (label, from_chat) = (info.label.clone(), info.origin == crate::project::Origin::Chat);
        self.doc.apply_scene(scene, info, chat).then(|| {
            if select.is_some() {
                self.view.select(select, self.doc.scene());
            }
            if from_chat {
                self.edits.keep_trace(self.doc.history().current_id());
            }
            label
        })
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        let tx = self.tx.clone();
        let cmd = Modifiers::COMMAND;
        let shift_cmd = Modifiers::COMMAND | Modifiers::SHIFT;
        let pressed = |m: Modifiers, k: Key| ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(m, k)));
        let selection = self.view.selection().map(str::to_string);
        let chords = [
            (shift_cmd, Key::Z, Some(Command::Redo)),
            (cmd, Key::Y, Some(Command::Redo)),
            (cmd, Key::Z, Some(Command::Undo)),
            (shift_cmd, Key::S, Some(Command::Save { ask: true })),
            (cmd, Key::S, Some(Command::Save { ask: false })),
            (cmd, Key::O, Some(Command::Open(None))),
            (cmd, Key::Q, Some(Command::Quit)),
            (cmd, Key::D, selection.clone().map(|id| Command::Edit(Edit::Duplicate { id }))),
        ];
        for (m, k, c) in chords {
            if pressed(m, k)
                && let Some(c) = c
            {
                tx.send(c);
            }
        }
        if pressed(cmd, Key::L) {
            self.edits.chat.focus();
        }
        if self.edits.busy() && ctx.input(|i| i.key_pressed(Key::Escape)) {
            self.edits.cancel();
        }
        // Plain keys only when no text field has focus.
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let key = |k: Key| ctx.input(|i| i.key_pressed(k) && !i.modifiers.command);
        if key(Key::Comma) {
            self.edits.timeline.step_by(-1);
        }
        if key(Key::Period) {
            self.edits.timeline.step_by(1);
        }
        if (key(Key::Delete) || key(Key::Backspace))
            && let Some(id) = selection
        {
            tx.send(Command::Edit(Edit::Delete { id }));
        }
        if key(Key::Escape) && !self.edits.busy() {
            tx.send(Command::Select(None));
        }
        for (k, v) in [(Key::T, ViewPreset::Top), (Key::Num7, ViewPreset::Top), (Key::F, ViewPreset::Front), (Key::Num1, ViewPreset::Front), (Key::I, ViewPreset::Iso), (Key::Num3, ViewPreset::Iso)] {
            if key(k) {
                tx.send(Command::SetView(v));
            }
        }
        if key(Key::G) {
            tx.send(Command::SetSnap(!self.view.snap()));
        }
        for (k, style) in [(Key::B, Style::Boxes), (Key::C, Style::Flat)] {
            if key(k) {
                let mut r = self.view.render();
                r.style = if r.style == style { Style::Shaded } else { style };
                tx.send(Command::SetRenderOptions(r));
            }
        }
    }

    /// What the 3D view shows of the denoising: every scrubbed step at once; live steps at
    /// most every `LIVE_REDRAW_S` (twice a second) on a software rasterizer, where one 3D frame costs ~0.1 s
    /// and the UI must keep its frame rate (steps in between are skipped).
    fn update_overlay(&mut self) {
        const LIVE_REDRAW_S: f32 = 0.5;
        let live = self.edits.busy();
        let due = self.last_overlay.elapsed().as_secs_f32() >= LIVE_REDRAW_S;
        if !live || !self.view.software_renderer() || due {
            let compared = self.view.compare().and_then(|(a, b)| history_panel::compare_overlay(self.doc.history(), a, b));
            let shown = self.edits.shown().or(compared);
            if shown.as_ref() != self.view.overlay() {
                self.tx.send(Command::SetOverlay(shown));
                self.last_overlay = std::time::Instant::now();
            }
        }
        let hovered = self.edits.chat.hovered.clone();
        if hovered.as_deref() != self.view.highlight() {
            self.tx.send(Command::Highlight(hovered));
        }
    }

    /// The left panel: the inspector or the catalog browser, as tabs; selecting an object
    /// brings the inspector up.
    fn tools(&mut self, ui: &mut egui::Ui) {
        let selection = self.view.selection().map(str::to_string);
        if selection.is_some() && selection != self.last_selection {
            self.tab = Tab::Inspector;
        }
        self.last_selection = selection;
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tab, Tab::Inspector, "Inspector");
            ui.selectable_value(&mut self.tab, Tab::Catalog, "Catalog");
            ui.selectable_value(&mut self.tab, Tab::History, "History");
        });
        ui.separator();
        match self.tab {
            Tab::Inspector => {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.inspector.ui(ui, &self.doc, &self.view, &self.catalog, &self.tx);
                    ui.separator();
                    openings_panel::ui(ui, &self.doc, &self.view, &self.tx);
                });
            }
            Tab::Catalog => self.catalog_panel.ui(ui, &self.doc, &self.view, &self.catalog, &self.tx),
            Tab::History => self.history_panel.ui(ui, &self.doc, &self.tx),
        }
    }

    /// The editing loop's part of the status file.
    fn live_status(&self, ctx: &egui::Context) -> status::LiveStatus {
        let (state, stage, step, total) = self.edits.job_state();
        let focus = ctx.memory(|m| m.focused()).map(|id| if id == egui::Id::unique(chat::INPUT_ID) { "chat".to_string() } else { format!("{id:?}") });
        let chat = self.edits.chat.entries().iter().rev().take(12).rev().map(|e| e.text()).collect();
        let ppp = ctx.pixels_per_point();
        status::LiveStatus {
            scene: crate::scene::io::to_value(self.doc.scene()),
            job: status::JobStatus { state: state.into(), stage: stage.into(), step, total },
            chat,
            history: status::HistoryStatus { entries: self.doc.history().len(), current: self.doc.history().current_id(), branches: self.doc.history().branches() },
            recovery: status::RecoveryStatus { offered: self.recovery_offer.is_some(), nodes: self.recovery_offer.as_ref().map_or(0, |o| o.nodes) },
            fps: self.fps.ui_fps(),
            view_fps: self.fps.view_fps(),
            ui_ms: self.frame_ms.round() as u32,
            focus,
            dialog: self.dialog_buttons.iter().map(|(label, p)| (label.clone(), format!("{} {}", (p.x * ppp).round() as i64, (p.y * ppp).round() as i64))).collect(),
        }
    }

    /// Checks out a chat node's parent and runs its command again there: the result is a
    /// sibling of the node.
    fn rerun(&mut self, id: usize) {
        let Some(n) = self.doc.history().node(id) else { return };
        let (Some(parent), Some(command), seed) = (n.parent, n.info.command.clone(), n.info.seed) else { return };
        if self.edits.busy() {
            self.status_line = "an edit is running".into();
            return;
        }
        self.doc.cancel_preview();
        self.doc.checkout(parent);
        self.follow_branch();
        self.edits.rerun(&self.doc, &self.view, command, seed);
    }

    /// Takes new settings: the editing loop's (planner, editor, variants, seed) and snapping;
    /// `store`: also write them to the settings file.
    fn apply_settings(&mut self, s: settings::Settings, store: bool) {
        let (planner, note) = s.planner(&|k| std::env::var(k).ok());
        let keep_planner = !store;
        let planner = if keep_planner { self.edits.planner().clone() } else { planner };
        if let Err(e) = self.edits.configure(&s, planner) {
            self.status_line = e;
        }
        self.view.set_snap_steps([s.snap_move, s.snap_angle, s.snap_scale]);
        if store {
            self.status_line = match settings::settings_file().map(|p| s.save(&p)) {
                Some(Ok(())) => note.unwrap_or_else(|| "settings saved".into()),
                Some(Err(e)) => format!("settings not saved: {e}"),
                None => "settings not saved: no config folder (set EDITROOM_CONFIG_DIR or HOME)".into(),
            };
        }
        self.settings = s;
    }

    /// A walk in the tree (undo, redo, checkout) shows the chat of the branch now checked out;
    /// a new node keeps the chat as it is.
    fn follow_branch(&mut self) {
        let t = self.doc.history();
        let now = (t.current_id(), t.len());
        if now.0 != self.last_node.0 && now.1 == self.last_node.1 {
            self.edits.show_branch(t.branch_chat());
            self.edits.show_trace_of(now.0);
        }
        self.last_node = now;
    }

    /// The renderer's counters: triangles of the last 3D frame and 3D frames drawn so far.
    fn render_stats(frame: &eframe::Frame) -> (usize, u64) {
        frame
            .wgpu_render_state()
            .and_then(|rs| rs.renderer.read().callback_resources.get::<ViewportResources>().map(|r| (r.last_stats.triangles, r.rendered_frames)))
            .unwrap_or((0, 0))
    }

    fn panels(&mut self, ui: &mut egui::Ui, triangles: usize) {
        let frame = bare_panel_frame(ui.style());
        egui::Panel::top("menu").frame(frame).show(ui, |ui| menu::menu_bar(ui, &self.doc, &self.view, self.recent.list(), &self.tx));
        self.problems_panel.update(&self.doc);
        let problems = self.problems_panel.count();
        egui::Panel::bottom("status").frame(frame).show(ui, |ui| {
            let bar = status::Bar { line: &self.status_line, problems, frame_ms: self.frame_ms, triangles };
            status::status_bar(ui, &self.doc, &self.view, &bar, &self.tx)
        });
        egui::Panel::bottom("timeline").frame(frame).resizable(false).show(ui, |ui| self.edits.timeline.ui(ui));
        egui::Panel::left("tools").frame(frame).default_size(290.0).resizable(true).show(ui, |ui| self.tools(ui));
        let room = self.doc.scene().room.room_type;
        let busy = self.edits.busy();
        let actions = egui::Panel::right("chat").frame(frame).default_size(300.0).resizable(true).show(ui, |ui| self.edits.chat.ui(ui, room, busy)).inner;
        self.edits.act(&self.doc, &self.view, &self.tx, actions);
        self.update_overlay();
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.viewport.ui(ui, &self.doc, &self.view, &self.catalog, &self.tx));
    }
}

/// A side or top panel's frame without its fill: the window is cleared to the panel colour
/// (see `clear_color`), so a fill would only shade every pixel of the panel a second time, and
/// on a software rasterizer that textured draw is most of an idle frame's cost.
fn bare_panel_frame(style: &egui::Style) -> egui::Frame {
    egui::Frame::side_top_panel(style).fill(egui::Color32::TRANSPARENT)
}

impl eframe::App for EditRoomApp {
    /// The panels' colour, which they then need not paint (see [`bare_panel_frame`]).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let started = std::time::Instant::now();
        self.frame += 1;

        if ctx.input(|i| i.viewport().close_requested()) && self.doc.dirty() && !self.allow_close {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.confirm = Some(AfterConfirm::Quit);
        }
        self.shortcuts(&ctx);
        self.edits.pump(&self.doc, &self.catalog, &self.tx);
        let (triangles, rendered) = Self::render_stats(frame);
        self.panels(ui, triangles);
        self.confirm_dialog(&ctx);
        self.recovery_dialog(&ctx);
        self.room_choice_dialog(&ctx);
        self.settings_window.ui(&ctx, &self.tx);
        self.problems_panel.ui(&ctx, self.view.selection(), &self.tx);
        if self.handle_commands(&ctx) {
            // Show what the commands changed.
            ctx.request_repaint();
        }
        self.follow_branch();
        self.autosave();

        let title = self.doc.title();
        if title != self.last_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.last_title = title;
        }
        self.fps.tick(rendered);
        if self.status_file.enabled() {
            let live = self.live_status(&ctx);
            self.status_file.update(&self.doc, &self.view, &self.status_line, &self.catalog, &self.viewport, self.frame, live);
        }
        if self.continuous {
            ctx.request_repaint();
        }
        let ms = started.elapsed().as_secs_f32() * 1000.0;
        self.frame_ms = if self.frame_ms == 0.0 { ms } else { self.frame_ms * 0.8 + ms * 0.2 };
    }

    /// A clean close: the recovery file is not needed.
    fn on_exit(&mut self) {
        crate::project::recovery::remove_own();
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
        // Frames are drawn on demand (input, the worker's progress ten times a second), so waiting
        // for vsync only adds latency; on a software rasterizer it costs a tenth of the frame rate.
        wgpu_options: egui_wgpu::WgpuConfiguration { surface: egui_wgpu::SurfaceConfig { present_mode: eframe::wgpu::PresentMode::AutoNoVsync, desired_maximum_frame_latency: Some(1) }, ..Default::default() },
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
