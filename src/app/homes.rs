//! Sweet Home 3D homes and glTF in the app: opening a room of a home (asking which when it has
//! several), writing the room back into its home, exporting glTF. Part of [`EditRoomApp`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::command::Command;
use super::document::Document;
use super::{EditRoomApp, NO_DIALOG};
use crate::interchange::{glb, sh3d, sh3d_export};

/// A home whose rooms are listed for the designer to pick one.
#[derive(Debug, Clone)]
pub struct RoomChoice {
    pub path: PathBuf,
    /// "0 \"Living room\" (28.6 m²)", …
    pub rooms: Vec<String>,
}

impl EditRoomApp {
    /// Opens room `room` of the home at `p`; without one, the only room, or asks.
    pub(super) fn open_home(&mut self, p: &Path, room: Option<usize>) {
        let file = match sh3d::open(p, self.catalog.limits()) {
            Ok(f) => f,
            Err(e) => return self.status_line = format!("could not open {e}"),
        };
        let rooms = &file.home.rooms;
        if room.is_none() && rooms.len() > 1 {
            let labels = rooms.iter().enumerate().map(|(i, r)| r.describe(i)).collect();
            self.room_choice = Some(RoomChoice { path: p.to_path_buf(), rooms: labels });
            return;
        }
        let opts = sh3d::ImportOptions { room: room.map(|r| r.to_string()), room_type: None };
        match file.import(&opts, &self.catalog) {
            Ok(mut imported) => {
                self.use_home_models(&file, &mut imported);
                let label = rooms[imported.room_index].label(imported.room_index);
                let summary = imported.summary(&file.home).replace('\n', "; ");
                self.replace_document(Document::from_home(imported.scene, p, &label), None, None);
                self.status_line = format!("opened {}: {summary}", p.display());
                self.recent.remember(p);
            }
            Err(e) => self.status_line = format!("could not open {e}"),
        }
    }

    /// Registers the home's own models in the catalog and points the imported objects at them,
    /// so the room is drawn with its own furniture.
    fn use_home_models(&mut self, file: &sh3d::Sh3dFile, imported: &mut sh3d::Imported) {
        let (library, objects) = file.library(imported);
        let ids = Arc::make_mut(&mut self.catalog).add_home_models(library);
        for (object, item) in objects.iter().zip(ids) {
            if let Some(o) = imported.scene.get_mut(object) {
                o.asset = Some(item);
            }
        }
    }

    /// A reopened project from a home: its pieces' own models again (the room's objects keep
    /// the ids they were imported with). A home that moved or changed is left alone.
    pub(super) fn reload_home_models(&mut self) {
        let Some(home) = self.doc.sh3d_home().map(Path::to_path_buf) else { return };
        let Ok(file) = sh3d::open(&home, self.catalog.limits()) else { return };
        let root = self.doc.history().node(0).map(|n| n.scene.clone());
        let Some(root) = root else { return };
        let Ok(room) = sh3d_export::matching_room(&file, &root, sh3d_export::RoomChoice::ImportedAs(&root), &self.catalog) else { return };
        let opts = sh3d::ImportOptions { room: Some(room.to_string()), room_type: Some(root.room.room_type) };
        if let Ok(mut imported) = file.import(&opts, &self.catalog) {
            self.use_home_models(&file, &mut imported);
        }
    }

    /// The "which room?" question for a home with several.
    pub(super) fn room_choice_dialog(&mut self, ctx: &egui::Context) {
        let Some(choice) = self.room_choice.clone() else { return };
        let mut picked = None;
        let mut cancel = false;
        egui::Modal::new(egui::Id::unique("sh3d-room-choice")).show(ctx, |ui| {
            ui.heading("Which room?");
            ui.label(format!("{} has {} rooms. EditRoom edits one room at a time:", choice.path.display(), choice.rooms.len()));
            for (i, label) in choice.rooms.iter().enumerate() {
                if ui.button(label).clicked() {
                    picked = Some(i);
                }
            }
            cancel = ui.button("Cancel").clicked();
        });
        if let Some(room) = picked {
            self.room_choice = None;
            self.tx.send(Command::OpenHomeRoom { path: choice.path, room });
        } else if cancel {
            self.room_choice = None;
        }
    }

    /// File → Export to Sweet Home 3D: into the home the room came from, else a new home.
    pub(super) fn export_sh3d(&mut self, path: Option<PathBuf>) {
        let base = self.doc.sh3d_home().map(Path::to_path_buf);
        let name = base.as_deref().and_then(Path::file_stem).map(|s| format!("{}-edited.sh3d", s.to_string_lossy())).unwrap_or_else(|| "room.sh3d".into());
        let Some(out) = path.or_else(|| rfd::FileDialog::new().add_filter("Sweet Home 3D home", &["sh3d"]).set_file_name(name).save_file()) else {
            return self.status_line = format!("not exported: {NO_DIALOG}");
        };
        let scene = self.doc.scene();
        // The room as it was opened (the history's root) says which room of the home this is.
        let root = self.doc.history().node(0).map(|n| n.scene.clone());
        let choice = root.as_ref().map_or(sh3d_export::RoomChoice::ByFloor, sh3d_export::RoomChoice::ImportedAs);
        let written = match &base {
            Some(b) => sh3d_export::export(b, scene, choice, &self.catalog, &out, self.catalog.limits()),
            None => sh3d_export::export_new(scene, &self.catalog, &out),
        };
        self.status_line = match written {
            Ok(r) => format!("exported to {}: {r}", out.display()),
            Err(e) => format!("export failed: {e}"),
        };
    }

    /// File → Export glTF.
    pub(super) fn export_glb(&mut self, path: Option<PathBuf>) {
        let Some(out) = path.or_else(|| rfd::FileDialog::new().add_filter("glTF binary", &["glb"]).set_file_name("room.glb").save_file()) else {
            return self.status_line = format!("not exported: {NO_DIALOG}");
        };
        self.status_line = match glb::export(self.doc.scene(), &self.catalog, &out) {
            Ok(r) => format!("exported {}: {r}", out.display()),
            Err(e) => format!("export failed: {e}"),
        };
    }

    /// The rooms waiting to be picked, if any (tests).
    pub fn room_choice(&self) -> Option<&RoomChoice> {
        self.room_choice.as_ref()
    }
}
