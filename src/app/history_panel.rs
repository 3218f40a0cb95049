//! The history panel: the project's edit tree, one node per line, indented by depth, the
//! checked-out node marked, branches visible. Clicking a node checks it out; a node can be
//! renamed (double-click its line) and starred; two nodes picked as A and B are compared
//! (what differs is listed here and drawn in the 3D view).

use super::command::{Command, CommandSender};
use super::document::Document;
use crate::project::{HistoryTree, compare};

#[derive(Default)]
pub struct HistoryPanel {
    /// The node being renamed and the name typed so far.
    renaming: Option<(usize, String)>,
    /// The nodes picked for comparison.
    a: Option<usize>,
    b: Option<usize>,
}

/// The 3D view of a comparison: `b`'s room drawn normally, `a`'s boxes of every object that
/// differs as translucent ghosts, and what changed written over each.
pub fn compare_overlay(t: &HistoryTree, a: usize, b: usize) -> Option<super::timeline::Overlay> {
    let (na, nb) = (t.node(a)?, t.node(b)?);
    let mut out = super::timeline::Overlay { scene: nb.scene.clone(), ghosts: Vec::new(), labels: Vec::new() };
    for d in compare(&na.scene, &nb.scene) {
        if let Some(o) = na.scene.get(d.id()) {
            out.ghosts.push(crate::render::GhostBox { position: o.position, size: o.size, yaw: o.yaw, color: [1.0, 0.6, 0.1, 0.35] });
        }
        if let Some(o) = nb.scene.get(d.id()).or_else(|| na.scene.get(d.id())) {
            out.labels.push(([o.position[0], o.top() + 0.15, o.position[2]], d.describe()));
        }
    }
    Some(out)
}

impl HistoryPanel {
    /// The nodes compared, once both are picked.
    pub fn comparing(&self) -> Option<(usize, usize)> {
        self.a.zip(self.b).filter(|(a, b)| a != b)
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, doc: &Document, tx: &CommandSender) {
        let t = doc.history();
        ui.heading("History");
        ui.label(egui::RichText::new(format!("{} nodes · {} branch(es) · click to check out, double-click to rename", t.len(), t.branches())).small().weak());
        let before = self.comparing();
        egui::ScrollArea::vertical().max_height(ui.available_height() * 0.6).auto_shrink([false, true]).show(ui, |ui| {
            for (id, depth) in t.depth_first() {
                self.node_ui(ui, t, id, depth, tx);
            }
        });
        self.compare_ui(ui, t);
        if self.comparing() != before {
            tx.send(Command::Compare(self.comparing()));
        }
    }

    fn node_ui(&mut self, ui: &mut egui::Ui, t: &HistoryTree, id: usize, depth: usize, tx: &CommandSender) {
        let Some(n) = t.node(id) else { return };
        ui.horizontal(|ui| {
            ui.add_space(depth as f32 * 10.0);
            let star = if n.starred { "*" } else { "." };
            if ui.small_button(star).on_hover_text("star this node").clicked() {
                tx.send(Command::StarNode(id, !n.starred));
            }
            if let Some((rid, text)) = &mut self.renaming
                && *rid == id
            {
                let r = ui.add(egui::TextEdit::singleline(text).desired_width(140.0));
                r.request_focus();
                if r.lost_focus() {
                    let name = (!text.trim().is_empty()).then(|| text.clone());
                    tx.send(Command::RenameNode(id, name));
                    self.renaming = None;
                }
                return;
            }
            let current = id == t.current_id();
            let text = format!("{}{} {}", if current { "> " } else { "" }, id, n.title());
            let label = if current { egui::RichText::new(text).strong() } else { egui::RichText::new(text) };
            let r = ui.selectable_label(current, label).on_hover_text(format!("{}\n{}", n.info.label, n.info.command.as_deref().unwrap_or("")));
            if r.double_clicked() {
                self.renaming = Some((id, n.title().to_string()));
            } else if r.clicked() {
                tx.send(Command::Checkout(id));
            }
            if n.info.command.is_some() && ui.small_button("again").on_hover_text("run this command again on its parent with another seed (a sibling)").clicked() {
                tx.send(Command::Rerun(id));
            }
            ui.selectable_value(&mut self.a, Some(id), "A").on_hover_text("compare from this node");
            ui.selectable_value(&mut self.b, Some(id), "B").on_hover_text("compare to this node");
        });
    }

    /// What differs from A to B.
    fn compare_ui(&mut self, ui: &mut egui::Ui, t: &HistoryTree) {
        let Some((a, b)) = self.comparing() else {
            ui.label(egui::RichText::new("Pick A and B to compare two nodes.").small().weak());
            return;
        };
        let (Some(na), Some(nb)) = (t.node(a), t.node(b)) else { return };
        ui.separator();
        ui.label(egui::RichText::new(format!("From {a} to {b}:")).strong());
        let diffs = compare(&na.scene, &nb.scene);
        if diffs.is_empty() {
            ui.label("the same room");
        }
        for d in diffs {
            ui.label(d.describe());
        }
        if ui.button("stop comparing").clicked() {
            self.a = None;
            self.b = None;
        }
    }
}
