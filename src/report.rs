//! Human-readable summaries of scenes for the CLI (`editroom check`).

use std::fmt::Write;

use crate::scene::collision::{collisions, out_of_room, signed_area};
use crate::scene::graph::SceneGraph;
use crate::scene::Scene;

/// Collisions (and objects outside) listed one per line before the rest are counted.
const MAX_LISTED: usize = 50;

/// What `check` reports: the problems a designer must know about, with object ids.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSummary {
    pub collisions: Vec<(String, String)>,
    pub outside: Vec<String>,
    pub relations: usize,
    text: String,
}

impl SceneSummary {
    pub fn of(scene: &Scene) -> SceneSummary {
        let id = |i: usize| scene.objects[i].id.clone();
        let collisions: Vec<_> = collisions(scene).into_iter().map(|(i, j)| (id(i), id(j))).collect();
        let outside: Vec<_> = out_of_room(scene).into_iter().map(id).collect();
        let relations = SceneGraph::build(scene).edges().count();
        let r = &scene.room;
        let mut t = String::new();
        let area = signed_area(&r.floor_polygon());
        let _ = writeln!(
            t,
            "{}  {:.2} × {:.2} m, height {:.2} m, floor {area:.2} m², {} objects (max {})",
            r.room_type,
            r.size[0],
            r.size[2],
            r.size[1],
            scene.objects.len(),
            r.room_type.max_objects()
        );
        let _ = writeln!(t, "  {:<24} {:<20} {:>22} {:>20} {:>7}", "id", "category", "position (m)", "size (m)", "yaw°");
        for o in &scene.objects {
            let p = o.position;
            let s = o.size;
            let _ = writeln!(
                t,
                "  {:<24} {:<20} {:>6.2} {:>6.2} {:>6.2}   {:>5.2} {:>5.2} {:>5.2} {:>7.1}",
                o.id, o.category.name(), p[0], p[1], p[2], s[0], s[1], s[2], o.yaw
            );
        }
        let _ = writeln!(t, "  {relations} directed relations");
        if scene.objects.len() > r.room_type.max_objects() {
            let _ = writeln!(t, "  warning: more objects than the editor models handle for a {}", r.room_type);
        }
        // Long lists are summarised: a file of a thousand stacked objects is not a million lines.
        for (a, b) in collisions.iter().take(MAX_LISTED) {
            let _ = writeln!(t, "  warning: {a} collides with {b}");
        }
        if collisions.len() > MAX_LISTED {
            let _ = writeln!(t, "  warning: … and {} more collisions ({} in all)", collisions.len() - MAX_LISTED, collisions.len());
        }
        for a in outside.iter().take(MAX_LISTED) {
            let _ = writeln!(t, "  warning: {a} is not inside the room");
        }
        if outside.len() > MAX_LISTED {
            let _ = writeln!(t, "  warning: … and {} more objects outside the room ({} in all)", outside.len() - MAX_LISTED, outside.len());
        }
        if collisions.is_empty() && outside.is_empty() {
            let _ = writeln!(t, "  ok: no collisions, everything inside the room");
        }
        SceneSummary { collisions, outside, relations, text: t }
    }

    pub fn is_clean(&self) -> bool {
        self.collisions.is_empty() && self.outside.is_empty()
    }

    /// The one-screen summary, headed by the file name.
    pub fn render(&self, file: &str) -> String {
        format!("{file}: valid scene\n{}", self.text)
    }
}
