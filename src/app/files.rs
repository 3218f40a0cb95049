//! The app's files: opening a project or a scene, saving the project or the scene, the
//! "unsaved changes" question, and recovery (the autosave after every node, the offer after a
//! crash). Part of [`EditRoomApp`]; the document changes only through these and the command
//! handler.

use std::path::{Path, PathBuf};

use super::document::Document;
use super::{AfterConfirm, EditRoomApp, NO_DIALOG};
use crate::render::ViewPreset;

impl EditRoomApp {
    /// Opens a file (or asks first when there are unsaved changes); `None` asks for one.
    pub(super) fn request_open(&mut self, path: Option<PathBuf>) {
        if self.doc.dirty() {
            self.confirm = Some(AfterConfirm::Open(path));
            return;
        }
        self.open(path);
    }

    pub(super) fn open(&mut self, path: Option<PathBuf>) {
        let picked = path.or_else(|| rfd::FileDialog::new().add_filter("EditRoom project, scene or Sweet Home 3D home", &["editroom", "json", "sh3d"]).pick_file());
        match picked {
            Some(p) => self.open_file(&p),
            None => self.status_line = NO_DIALOG.into(),
        }
    }

    /// Opens a project, or a scene file as a new project (the old document stays on failure).
    pub(super) fn open_file(&mut self, p: &Path) {
        if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("sh3d")) {
            return self.open_home(p, None);
        }
        let is_project = p.extension().is_some_and(|e| e == "editroom");
        let opened = if is_project { Document::open_project(p) } else { Document::open_scene(p).map(|d| (d, None, None)) };
        match opened {
            Ok((doc, selection, camera)) => {
                self.replace_document(doc, selection, camera);
                self.reload_home_models();
                self.status_line = format!("opened {}", p.display());
                self.recent.remember(p);
            }
            Err(e) => self.status_line = format!("could not open {}: {e}", p.display()),
        }
    }

    /// A new document with its saved selection and camera (or the iso view).
    pub(super) fn replace_document(&mut self, doc: Document, selection: Option<String>, camera: Option<crate::render::OrbitCamera>) {
        self.doc = doc;
        self.view.select(selection, self.doc.scene());
        self.view.set_compare(None);
        match camera {
            Some(c) => {
                self.view.set_camera(c);
                self.viewport.keep_camera();
            }
            None => self.viewport.show_preset(ViewPreset::Iso),
        }
        self.edits.show_branch(self.doc.history().branch_chat());
        // Nothing to recover yet: the file just opened holds it (a restore marks its own).
        crate::project::recovery::remove_own();
        self.autosaved = Some(self.doc.changes());
    }

    /// Saves the project; returns false when cancelled or failed.
    pub(super) fn save(&mut self, ask: bool) -> bool {
        let path = match self.doc.path() {
            Some(p) if !ask => Some(p.to_path_buf()),
            _ => {
                let stem = self.doc.scene_path().or(self.doc.path()).and_then(|p| p.file_name()).map(|n| n.to_string_lossy().replace(".room.json", "").replace(".editroom", "")).unwrap_or_else(|| "room".into());
                rfd::FileDialog::new().add_filter("EditRoom project", &["editroom"]).set_file_name(format!("{stem}.editroom")).save_file()
            }
        };
        let Some(p) = path else {
            self.status_line = format!("not saved: {NO_DIALOG}");
            return false;
        };
        self.save_to(&p)
    }

    /// Writes the project, with the selection and the camera, to `p` (atomically).
    pub(super) fn save_to(&mut self, p: &Path) -> bool {
        let project = self.doc.to_project(self.view.selection(), *self.view.camera());
        match self.doc.save_project(p, &project) {
            Ok(()) => {
                self.status_line = format!("saved {}", p.display());
                self.recent.remember(p);
                true
            }
            Err(e) => {
                self.status_line = format!("save failed: {e}");
                false
            }
        }
    }

    /// File → Save scene as…: the shown room as a scene file.
    pub(super) fn save_scene(&mut self) {
        let name = self.doc.scene_path().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "room.room.json".into());
        let Some(p) = rfd::FileDialog::new().add_filter("EditRoom scene", &["json"]).set_file_name(name).save_file() else {
            self.status_line = format!("not saved: {NO_DIALOG}");
            return;
        };
        self.status_line = match self.doc.save_scene(&p) {
            Ok(()) => format!("saved the scene to {}", p.display()),
            Err(e) => format!("save failed: {e}"),
        };
    }

    /// Restores a recovery file as the document (unsaved: it has no project file yet).
    pub(super) fn restore(&mut self, offer: crate::project::recovery::Offer) {
        match crate::project::recovery::take(&offer) {
            Ok(p) => {
                let (selection, camera) = (p.selection.clone(), p.camera);
                self.replace_document(Document::from_project(p, None), selection, camera);
                self.status_line = format!("restored {} nodes from {}", self.doc.history().len(), offer.path.display());
                self.autosaved = None;
            }
            Err(e) => self.status_line = format!("could not restore {}: {e}", offer.path.display()),
        }
    }

    /// At start, after a crash: restore the unsaved work or not.
    pub(super) fn recovery_dialog(&mut self, ctx: &egui::Context) {
        let Some(offer) = self.recovery_offer.clone() else { return };
        let mut choice = None;
        egui::Modal::new(egui::Id::unique("recovery")).show(ctx, |ui| {
            ui.heading("Restore unsaved work?");
            ui.label(format!("EditRoom did not close cleanly last time. A recovery file is left: {}.", crate::project::recovery::describe(&offer, crate::project::tree::now())));
            ui.horizontal(|ui| {
                if ui.button("Restore").clicked() {
                    choice = Some(true);
                }
                if ui.button("Not now").on_hover_text("kept for one more start").clicked() {
                    choice = Some(false);
                }
            });
        });
        match choice {
            Some(true) => {
                self.recovery_offer = None;
                self.restore(offer);
            }
            Some(false) => {
                self.recovery_offer = None;
                crate::project::recovery::decline(&offer);
            }
            None => {}
        }
    }

    /// After every committed change (and at most every 30 s during a drag) the project goes to
    /// this process's recovery file, atomically.
    pub(super) fn autosave(&mut self) {
        let changed = self.autosaved != Some(self.doc.changes());
        let dragging = self.doc.previewing() && self.last_autosave.elapsed().as_secs() >= 30;
        if !(changed || dragging) || self.recovery_offer.is_some() {
            return;
        }
        let project = self.doc.to_project(self.view.selection(), *self.view.camera());
        match crate::project::recovery::write(&project) {
            Ok(_) => self.autosaved = Some(self.doc.changes()),
            Err(e) => {
                tracing::warn!("recovery file not written: {e}");
                self.autosaved = Some(self.doc.changes());
            }
        }
        self.last_autosave = std::time::Instant::now();
    }

    pub(super) fn confirm_dialog(&mut self, ctx: &egui::Context) {
        self.dialog_buttons.clear();
        let Some(after) = self.confirm.clone() else { return };
        let mut choice = None;
        let mut buttons = Vec::new();
        egui::Modal::new(egui::Id::unique("unsaved")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!("Save the changes to {} first?", self.doc.file_label()));
            ui.horizontal(|ui| {
                for (k, label) in ["Save", "Discard", "Cancel"].into_iter().enumerate() {
                    let r = ui.button(label);
                    buttons.push((label.to_string(), r.rect.center()));
                    if r.clicked() {
                        choice = Some(k);
                    }
                }
            });
        });
        self.dialog_buttons = buttons;
        let Some(c) = choice else { return };
        self.confirm = None;
        self.dialog_buttons.clear();
        let proceed = match c {
            0 => self.save(false),
            1 => true,
            _ => false,
        };
        if !proceed {
            return;
        }
        match after {
            AfterConfirm::Quit => {
                self.allow_close = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            AfterConfirm::Open(p) => {
                self.doc.cancel_preview();
                self.open(p);
            }
        }
    }
}
