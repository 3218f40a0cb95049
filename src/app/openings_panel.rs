//! The room's doors and windows as a list under the inspector (docs/USER_GUIDE.md, "Doors
//! and windows"): click one to select it, and the inspector edits it; "Add door" and "Add
//! window" put a new one where it fits best (`crate::layout::fit`), as one undo step each.

use super::command::{Command, CommandSender};
use super::document::Document;
use super::edit::Edit;
use super::view::ViewState;
use crate::scene::OpeningKind;

pub fn ui(ui: &mut egui::Ui, doc: &Document, view: &ViewState, tx: &CommandSender) {
    let openings = &doc.scene().room.openings;
    egui::CollapsingHeader::new(format!("Doors and windows ({})", openings.len())).default_open(true).show(ui, |ui| {
        if openings.is_empty() {
            ui.label(egui::RichText::new("None yet: a room without a door has no walkways to judge.").small().weak());
        }
        for o in openings {
            let selected = view.selection() == Some(o.id.as_str());
            if ui.selectable_label(selected, o.describe()).clicked() {
                tx.send(Command::Select(Some(o.id.clone())));
            }
        }
        ui.horizontal(|ui| {
            for (label, kind) in [("Add door", OpeningKind::Door), ("Add window", OpeningKind::Window)] {
                if ui.button(label).clicked() {
                    tx.send(Command::Edit(Edit::AddOpening(kind)));
                }
            }
        });
    });
}
