//! The Problems panel (docs/USER_GUIDE.md, "The Problems panel"): what the usability judge
//! (`crate::layout::judge`, docs/FORMATS.md, "Usable rooms") finds in the committed scene:
//! collisions, pieces outside the room, blocked doors, covered windows, pieces no walkway
//! reaches with the reason, and the walkable share of the floor. Clicking an entry selects the
//! piece. The scene is judged once per history node (a millisecond or two in a release
//! build, more in a debug one), never every frame; the status bar shows the count.

use super::command::{Command, CommandSender};
use super::document::Document;
use crate::scene::Scene;

/// One line of the panel and what clicking it selects.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub text: String,
    pub select: String,
    /// A covered window: worth knowing, the room is still usable.
    pub warning: bool,
}

/// The judge's findings on one scene, by id.
#[derive(Debug, Clone, PartialEq)]
pub struct Problems {
    pub entries: Vec<Problem>,
    pub walkable: f32,
    pub has_door: bool,
}

impl Problems {
    pub fn of(scene: &Scene) -> Problems {
        let v = crate::layout::judge(scene);
        let id = |i: usize| scene.objects[i].id.clone();
        let opening = |k: usize| scene.room.openings[k].id.clone();
        let entry = |text: String, select: String, warning: bool| Problem { text, select, warning };
        let mut entries = Vec::new();
        entries.extend(v.collisions.iter().map(|&(a, b)| entry(format!("{} overlaps {}", id(a), id(b)), id(a), false)));
        entries.extend(v.outside.iter().map(|&i| entry(format!("{} leaves the room", id(i)), id(i), false)));
        for (list, what, warning) in [(&v.blocked, "blocked by", false), (&v.covered, "covered by", true)] {
            entries.extend(list.iter().flat_map(|(k, by)| by.iter().map(move |&i| (*k, i))).map(|(k, i)| entry(format!("{} {what} {}", opening(k), id(i)), id(i), warning)));
        }
        entries.extend(v.unreachable.iter().map(|u| entry(crate::layout::unreachable_reason(scene, u), id(u.object), false)));
        Problems { entries, walkable: v.walkable, has_door: v.has_door }
    }

    /// "walkable: 62 % of the floor", or why it is not judged.
    pub fn walkable_line(&self) -> String {
        if self.has_door { format!("walkable: {:.0} % of the floor", self.walkable * 100.0) } else { "no door: walkways are not judged".into() }
    }
}

/// The panel's own state: whether it is open, and the last judgement with the node it is of.
#[derive(Default)]
pub struct ProblemsPanel {
    open: bool,
    judged: Option<(u64, Problems)>,
}

impl ProblemsPanel {
    pub fn show(&mut self) {
        self.open = true;
    }

    pub fn is_open(&self) -> bool {
        self.open
    }

    /// Judges the committed scene if its history node changed since the last call.
    pub fn update(&mut self, doc: &Document) {
        if self.judged.as_ref().is_none_or(|(rev, _)| *rev != doc.revision()) {
            self.judged = Some((doc.revision(), Problems::of(doc.committed())));
        }
    }

    /// The last judgement (none before the first [`update`](Self::update)).
    pub fn problems(&self) -> Option<&Problems> {
        self.judged.as_ref().map(|(_, p)| p)
    }

    /// How many entries the panel lists.
    pub fn count(&self) -> usize {
        self.problems().map_or(0, |p| p.entries.len())
    }

    pub fn ui(&mut self, ctx: &egui::Context, selection: Option<&str>, tx: &CommandSender) {
        let Some(p) = self.judged.as_ref().map(|(_, p)| p) else { return };
        let mut open = self.open;
        egui::Window::new(format!("Problems ({})", p.entries.len())).id(egui::Id::unique("problems")).open(&mut open).default_width(320.0).show(ctx, |ui| {
            if p.entries.is_empty() {
                ui.label(egui::RichText::new("No problems: nothing overlaps or leaves the room, every door is free and every piece can be reached.").weak());
            }
            egui::ScrollArea::vertical().max_height(320.0).show(ui, |ui| {
                for e in &p.entries {
                    let colour = if e.warning { egui::Color32::from_rgb(220, 170, 60) } else { egui::Color32::from_rgb(230, 80, 60) };
                    let text = egui::RichText::new(&e.text).color(colour);
                    if ui.selectable_label(selection == Some(e.select.as_str()), text).clicked() {
                        tx.send(Command::Select(Some(e.select.clone())));
                    }
                }
            });
            ui.separator();
            ui.label(p.walkable_line());
        });
        self.open = open;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bedroom() -> Scene {
        crate::scene::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    #[test]
    fn a_wardrobe_before_the_door_is_listed_and_selects_itself() {
        let mut s = bedroom();
        let clean = Problems::of(&s);
        assert!(clean.entries.is_empty(), "{:?}", clean.entries);
        assert!(clean.has_door && clean.walkable > 0.1, "{}", clean.walkable);
        // door-1 spans z −1.3 … −0.5 of the left wall; its zone reaches 0.9 m into the room.
        s.get_mut("wardrobe-1").unwrap().position[2] = -0.9;
        let p = Problems::of(&s);
        let e = p.entries.iter().find(|e| e.text == "door-1 blocked by wardrobe-1").unwrap_or_else(|| panic!("{:?}", p.entries));
        assert_eq!((e.select.as_str(), e.warning), ("wardrobe-1", false));
        assert!(p.walkable_line().starts_with("walkable: "), "{}", p.walkable_line());
        s.room.openings.clear();
        assert_eq!(Problems::of(&s).walkable_line(), "no door: walkways are not judged");
    }
}
