//! The inspector: category, description, position, size and yaw of the selection, editable.
//! Dragging a number previews; releasing (or typing a value) records one undo step. A selected
//! door or window has its own inspector ([`super::opening_inspector`]).

use super::command::{Command, CommandSender};
use super::document::Document;
use super::edit::Edit;
use super::view::ViewState;
use crate::catalog::Catalog;

#[derive(Default)]
pub struct Inspector {
    /// The description being typed, for which object.
    desc: Option<(String, String)>,
}

impl Inspector {
    pub fn ui(&mut self, ui: &mut egui::Ui, doc: &Document, view: &ViewState, catalog: &Catalog, tx: &CommandSender) {
        ui.heading("Inspector");
        if let Some(o) = view.selected_opening(doc.scene()) {
            return super::opening_inspector::ui(ui, doc, o, tx);
        }
        let Some(o) = view.selected(doc.scene()).cloned() else {
            ui.label("Click an object, a door or a window to select it.");
            ui.add_space(6.0);
            ui.label(egui::RichText::new("Drag: move · Shift+drag: rotate · Ctrl+drag: scale\nDel: delete · Ctrl+D: duplicate · Ctrl+Z / Ctrl+Shift+Z\nT / F / I: top, front, iso view").small().weak());
            return;
        };
        ui.label(egui::RichText::new(&o.id).strong().monospace());
        if self.identity(ui, doc, &o, tx) {
            return;
        }
        Self::box_editor(ui, doc, &o, tx);
        Self::provenance(ui, doc, &o, catalog);
    }

    /// Category and description; true when the category changed (the object's id changes too).
    fn identity(&mut self, ui: &mut egui::Ui, doc: &Document, o: &crate::scene::Object, tx: &CommandSender) -> bool {
        let mut category = o.category;
        egui::ComboBox::from_label("category").selected_text(o.category.label()).show_ui(ui, |ui| {
            for &c in doc.scene().room.room_type.categories() {
                ui.selectable_value(&mut category, c, c.label());
            }
        });
        if category != o.category {
            tx.send(Command::Edit(Edit::Recategorize { id: o.id.clone(), category }));
            return true;
        }
        ui.label("description");
        let buf = match &mut self.desc {
            Some((id, text)) if *id == o.id => text,
            _ => {
                self.desc = Some((o.id.clone(), o.description.clone()));
                &mut self.desc.as_mut().expect("just set").1
            }
        };
        let r = ui.add(egui::TextEdit::multiline(buf).desired_rows(3).desired_width(f32::INFINITY));
        if r.lost_focus() && *buf != o.description {
            tx.send(Command::Edit(Edit::Describe { id: o.id.clone(), description: buf.clone() }));
        }
        false
    }

    /// Position, size and yaw: dragging a number previews, releasing or typing commits.
    fn box_editor(ui: &mut egui::Ui, doc: &Document, o: &crate::scene::Object, tx: &CommandSender) {
        let (mut pos, mut size, mut yaw) = (o.position, o.size, o.yaw);
        let mut dragging = false;
        let mut released = false;
        let mut changed = false;
        egui::Grid::new("box").num_columns(4).spacing([6.0, 4.0]).show(ui, |ui| {
            let mut row = |ui: &mut egui::Ui, name: &str, v: &mut [f32; 3], min: f32| {
                ui.label(name);
                for x in v.iter_mut() {
                    let r = ui.add(egui::DragValue::new(x).speed(0.01).range(min..=50.0).max_decimals(3).suffix(" m"));
                    changed |= r.changed();
                    dragging |= r.dragged();
                    released |= r.drag_stopped();
                }
                ui.end_row();
            };
            row(ui, "position", &mut pos, -50.0);
            row(ui, "size", &mut size, 0.01);
            ui.label("yaw");
            let r = ui.add(egui::DragValue::new(&mut yaw).speed(1.0).range(-360.0..=360.0).max_decimals(1).suffix("°"));
            changed |= r.changed();
            dragging |= r.dragged();
            released |= r.drag_stopped();
            ui.end_row();
        });
        if changed {
            if dragging && !released {
                let mut s = doc.committed().clone();
                if let Some(x) = s.get_mut(&o.id) {
                    x.position = pos;
                    x.size = size;
                    x.yaw = yaw;
                }
                tx.send(Command::Preview(s));
            } else {
                tx.send(Command::Edit(Edit::Place { id: o.id.clone(), position: pos, size, yaw }));
            }
        } else if released {
            tx.send(Command::CommitPreview(format!("edit {}", o.id)));
        }
        if ui.small_button("put on the floor").clicked() {
            let mut p = o.position;
            p[1] = o.size[1] / 2.0;
            tx.send(Command::Edit(Edit::Place { id: o.id.clone(), position: p, size: o.size, yaw: o.yaw }));
        }

        ui.horizontal(|ui| {
            if ui.button("Duplicate").clicked() {
                tx.send(Command::Edit(Edit::Duplicate { id: o.id.clone() }));
            }
            if ui.button("Delete").clicked() {
                tx.send(Command::Edit(Edit::Delete { id: o.id.clone() }));
            }
        });
    }

    /// What it renders with, and its problems.
    fn provenance(ui: &mut egui::Ui, doc: &Document, o: &crate::scene::Object, catalog: &Catalog) {
        ui.separator();
        let r = catalog.resolve_object(o);
        match r.item.as_deref().and_then(|i| catalog.get(i)) {
            Some(item) => {
                ui.label(egui::RichText::new(format!("mesh: {}", item.name)).small());
                ui.label(egui::RichText::new(item.attribution()).small().weak());
            }
            None => {
                ui.label(egui::RichText::new(format!("mesh: procedural {} stand-in", o.category.label())).small());
            }
        }
        let mut problems = Vec::new();
        for (a, b) in &doc.issues().collisions {
            if *a == o.id {
                problems.push(format!("overlaps {b}"));
            } else if *b == o.id {
                problems.push(format!("overlaps {a}"));
            }
        }
        if doc.issues().outside.contains(&o.id) {
            problems.push("leaves the room".into());
        }
        for d in crate::layout::doors_blocked_by(doc.scene(), o) {
            problems.push(format!("blocks {d}"));
        }
        for p in problems {
            ui.colored_label(egui::Color32::from_rgb(230, 80, 60), p);
        }
    }
}
