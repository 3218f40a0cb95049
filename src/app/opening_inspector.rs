//! The inspector for a selected door or window (docs/FORMATS.md, "Openings"): its kind, wall,
//! offset along the wall, width, height, sill, and a door's swing and hinge. Dragging a number
//! previews the change while the room's rules accept it (else the status line says why and
//! the view keeps the last accepted place); releasing records one undo step. A typed value or
//! a new choice is one [`Edit::SetOpening`], refused in the rule's words when it breaks one.

use super::command::{Command, CommandSender};
use super::document::Document;
use super::edit::Edit;
use super::opening_edit;
use crate::scene::{Hinge, Opening, Swing};

/// What the number fields did this frame.
#[derive(Default)]
struct Touched {
    changed: bool,
    dragging: bool,
    released: bool,
}

impl Touched {
    fn note(&mut self, r: &egui::Response) {
        self.changed |= r.changed();
        self.dragging |= r.dragged();
        self.released |= r.drag_stopped();
    }
}

pub fn ui(ui: &mut egui::Ui, doc: &Document, o: &Opening, tx: &CommandSender) {
    ui.label(egui::RichText::new(&o.id).strong().monospace());
    let floor = doc.scene().room.floor_polygon();
    let lengths: Vec<f32> = (0..floor.len()).map(|i| wall_length(&floor, i)).collect();
    ui.label(format!("{} in wall {} ({:.2} m long)", o.kind.name(), o.wall, lengths.get(o.wall).copied().unwrap_or_default()));
    let mut next = o.clone();
    let mut touched = Touched::default();
    let chosen = egui::Grid::new("opening").num_columns(2).spacing([6.0, 4.0]).show(ui, |ui| {
        let chosen = wall_choice(ui, &mut next, &lengths);
        let room_h = doc.scene().room.height();
        number(ui, "offset", &mut next.offset, 50.0, &mut touched);
        number(ui, "width", &mut next.width, 20.0, &mut touched);
        number(ui, "height", &mut next.height, room_h.max(20.0), &mut touched);
        if o.is_door() {
            ui.label("sill");
            ui.label("0 m (a door stands on the floor)");
            ui.end_row();
            chosen | door_choices(ui, &mut next)
        } else {
            number(ui, "sill", &mut next.sill, 20.0, &mut touched);
            chosen
        }
    });
    send(doc, o, next, chosen.inner, &touched, tx);
    ui.horizontal(|ui| {
        if ui.button("Delete").clicked() {
            tx.send(Command::Edit(Edit::Delete { id: o.id.clone() }));
        }
    });
    problems(ui, doc, o);
}

/// A drag previews (when valid), its release commits; a typed value or a choice is an edit.
fn send(doc: &Document, o: &Opening, next: Opening, chosen: bool, t: &Touched, tx: &CommandSender) {
    let mid_drag = t.dragging && !t.released;
    if chosen || (t.changed && !mid_drag) {
        tx.send(Command::Edit(Edit::SetOpening(next)));
    } else if t.changed {
        match opening_edit::set(doc.committed(), &next) {
            Ok(out) => tx.send(Command::Preview(out.scene)),
            Err(e) => tx.send(Command::Status(format!("cannot: {e}"))),
        }
    } else if t.released {
        let label = doc.committed().room.opening(&o.id).map_or_else(|| format!("edit {}", o.id), |old| opening_edit::label(old, o));
        tx.send(Command::CommitPreview(label));
    }
}

/// A length in metres, labelled so that tests and screen readers find it by its name.
fn number(ui: &mut egui::Ui, name: &str, v: &mut f32, max: f32, t: &mut Touched) {
    let l = ui.label(name);
    let r = ui.add(egui::DragValue::new(v).speed(0.01).range(0.0..=max).max_decimals(3).suffix(" m")).labelled_by(l.id);
    t.note(&r);
    ui.end_row();
}

/// The wall, by index and length; a new wall keeps the offset where the opening still fits.
fn wall_choice(ui: &mut egui::Ui, o: &mut Opening, lengths: &[f32]) -> bool {
    let before = o.wall;
    ui.label("wall");
    let text = |i: usize| format!("wall {i} ({:.2} m)", lengths[i]);
    egui::ComboBox::from_id_salt("opening wall").selected_text(lengths.get(o.wall).map(|_| text(o.wall)).unwrap_or_default()).show_ui(ui, |ui| {
        for i in 0..lengths.len() {
            ui.selectable_value(&mut o.wall, i, text(i));
        }
    });
    ui.end_row();
    if o.wall == before {
        return false;
    }
    let len = lengths[o.wall];
    if len >= o.width {
        o.offset = o.offset.clamp(o.width / 2.0, len - o.width / 2.0);
    }
    true
}

/// A door's swing and hinge; true when one changed.
fn door_choices(ui: &mut egui::Ui, o: &mut Opening) -> bool {
    let (mut swing, mut hinge) = (o.swing(), o.hinge());
    ui.label("swing");
    egui::ComboBox::from_id_salt("opening swing").selected_text(swing_name(swing)).show_ui(ui, |ui| {
        for s in [Swing::In, Swing::Out, Swing::Sliding] {
            ui.selectable_value(&mut swing, s, swing_name(s));
        }
    });
    ui.end_row();
    ui.label("hinge");
    egui::ComboBox::from_id_salt("opening hinge").selected_text(hinge_name(hinge)).show_ui(ui, |ui| {
        for h in [Hinge::Start, Hinge::End] {
            ui.selectable_value(&mut hinge, h, hinge_name(h));
        }
    });
    ui.end_row();
    let changed = swing != o.swing() || hinge != o.hinge();
    if changed {
        (o.swing, o.hinge) = (Some(swing), Some(hinge));
    }
    changed
}

fn swing_name(s: Swing) -> &'static str {
    match s {
        Swing::In => "into the room",
        Swing::Out => "out of the room",
        Swing::Sliding => "sliding",
    }
}

fn hinge_name(h: Hinge) -> &'static str {
    match h {
        Hinge::Start => "at the wall's start",
        Hinge::End => "at the wall's end",
    }
}

fn wall_length(floor: &[[f32; 2]], i: usize) -> f32 {
    let (a, b) = (floor[i], floor[(i + 1) % floor.len()]);
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// The pieces in a door's zone or against a window, in red.
fn problems(ui: &mut egui::Ui, doc: &Document, o: &Opening) {
    let s = doc.scene();
    let (by, what) = if o.is_door() { (crate::layout::door_blockers(s, o), "blocked by") } else { (crate::layout::window_coverers(s, o), "covered by") };
    if by.is_empty() {
        return;
    }
    let ids: Vec<&str> = by.iter().map(|&i| s.objects[i].id.as_str()).collect();
    ui.colored_label(egui::Color32::from_rgb(230, 80, 60), format!("{what} {}", ids.join(", ")));
}
