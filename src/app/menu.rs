//! The menu bar: File, Edit and View (with the Problems panel). Every item sends a command.

use std::path::PathBuf;

use super::command::{Command, CommandSender};
use super::document::Document;
use super::edit::Edit;
use super::view::ViewState;
use crate::render::{Style, ViewPreset};

pub fn menu_bar(ui: &mut egui::Ui, doc: &Document, view: &ViewState, recent: &[PathBuf], tx: &CommandSender) {
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| file_menu(ui, recent, tx));
        ui.menu_button("Edit", |ui| edit_menu(ui, doc, view, tx));
        ui.menu_button("View", |ui| view_menu(ui, view, tx));
    });
}

fn file_menu(ui: &mut egui::Ui, recent: &[PathBuf], tx: &CommandSender) {
    let item = |ui: &mut egui::Ui, label: &str, c: Command| {
        if ui.button(label).clicked() {
            ui.close();
            tx.send(c);
        }
    };
    item(ui, "Open project, scene or home…  (Ctrl+O)", Command::Open(None));
    item(ui, "Save project  (Ctrl+S)", Command::Save { ask: false });
    item(ui, "Save project as…  (Ctrl+Shift+S)", Command::Save { ask: true });
    item(ui, "Save scene as…", Command::SaveScene);
    item(ui, "Export to Sweet Home 3D…", Command::ExportSh3d(None));
    item(ui, "Export glTF…", Command::ExportGlb(None));
    ui.menu_button("Open recent", |ui| {
        if recent.is_empty() {
            ui.label("(none yet)");
        }
        for p in recent {
            item(ui, &p.display().to_string(), Command::Open(Some(p.clone())));
        }
    });
    ui.menu_button("Open demo room", |ui| {
        for name in ["bedroom", "living_room", "dining_room"] {
            let p = crate::catalog::paths::assets_dir().join(format!("scenes/{name}.room.json"));
            item(ui, name, Command::Open(Some(p)));
        }
    });
    ui.separator();
    item(ui, "Quit  (Ctrl+Q)", Command::Quit);
}

fn edit_menu(ui: &mut egui::Ui, doc: &Document, view: &ViewState, tx: &CommandSender) {
    let h = doc.history();
    let undo = h.undo_label().map(|l| format!("Undo {l}  (Ctrl+Z)")).unwrap_or_else(|| "Undo".into());
    if ui.add_enabled(h.can_undo(), egui::Button::new(undo)).clicked() {
        tx.send(Command::Undo);
    }
    let redo = h.redo_label().map(|l| format!("Redo {l}  (Ctrl+Shift+Z)")).unwrap_or_else(|| "Redo".into());
    if ui.add_enabled(h.can_redo(), egui::Button::new(redo)).clicked() {
        tx.send(Command::Redo);
    }
    ui.separator();
    let sel = view.selection().map(str::to_string);
    if ui.add_enabled(sel.is_some(), egui::Button::new("Duplicate  (Ctrl+D)")).clicked() {
        tx.send(Command::Edit(Edit::Duplicate { id: sel.clone().unwrap_or_default() }));
    }
    if ui.add_enabled(sel.is_some(), egui::Button::new("Delete  (Del)")).clicked() {
        tx.send(Command::Edit(Edit::Delete { id: sel.unwrap_or_default() }));
    }
    let mut snap = view.snap();
    if ui.checkbox(&mut snap, "Snap to the grid and angle steps  (G)").changed() {
        tx.send(Command::SetSnap(snap));
    }
    ui.separator();
    if ui.button("Settings…").clicked() {
        ui.close();
        tx.send(Command::ShowSettings);
    }
}

fn view_menu(ui: &mut egui::Ui, view: &ViewState, tx: &CommandSender) {
    for (label, v) in [("Top  (T)", ViewPreset::Top), ("Front  (F)", ViewPreset::Front), ("Iso  (I)", ViewPreset::Iso)] {
        if ui.button(label).clicked() {
            tx.send(Command::SetView(v));
        }
    }
    ui.separator();
    let mut r = view.render();
    ui.radio_value(&mut r.style, Style::Shaded, "Shaded");
    ui.radio_value(&mut r.style, Style::Flat, "Category colours  (C)");
    ui.radio_value(&mut r.style, Style::Boxes, "Boxes  (B)");
    ui.checkbox(&mut r.grid, "Grid");
    ui.checkbox(&mut r.shadows, "Shadows");
    ui.checkbox(&mut r.door_arcs, "Door swing arcs");
    ui.checkbox(&mut r.walkways, "Walkway map");
    if r != view.render() {
        tx.send(Command::SetRenderOptions(r));
    }
    ui.separator();
    if ui.button("Problems…").clicked() {
        ui.close();
        tx.send(Command::ShowProblems);
    }
}
