//! Human-readable summaries of scenes for the CLI (`editroom check`).

use std::fmt::Write;

use crate::scene::collision::signed_area;
use crate::scene::graph::SceneGraph;
use crate::scene::Scene;

/// Collisions (and objects outside) listed one per line before the rest are counted.
const MAX_LISTED: usize = 50;

/// What `check` reports: the problems a designer must know about, with object and opening
/// ids, as the usability judge (`crate::layout`) finds them.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSummary {
    pub collisions: Vec<(String, String)>,
    pub outside: Vec<String>,
    /// Doors with pieces in their zone, and windows covered: (opening id, object ids).
    pub blocked: Vec<(String, Vec<String>)>,
    pub covered: Vec<(String, Vec<String>)>,
    /// Pieces no walkway reaches: (id, reason).
    pub unreachable: Vec<(String, String)>,
    pub walkable: f32,
    pub has_door: bool,
    pub relations: usize,
    text: String,
}

impl SceneSummary {
    pub fn of(scene: &Scene) -> SceneSummary {
        let id = |i: usize| scene.objects[i].id.clone();
        let v = crate::layout::judge(scene);
        let by_opening = |list: &[(usize, Vec<usize>)]| -> Vec<(String, Vec<String>)> { list.iter().map(|(k, by)| (scene.room.openings[*k].id.clone(), by.iter().map(|&i| id(i)).collect())).collect() };
        let (blocked, covered) = (by_opening(&v.blocked), by_opening(&v.covered));
        let unreachable: Vec<(String, String)> = v.unreachable.iter().map(|u| (id(u.object), crate::layout::unreachable_reason(scene, u))).collect();
        let collisions: Vec<_> = v.collisions.iter().map(|&(i, j)| (id(i), id(j))).collect();
        let outside: Vec<_> = v.outside.iter().map(|&i| id(i)).collect();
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
        usability_lines(&mut t, scene, &blocked, &covered, &unreachable, v.walkable, v.has_door);
        SceneSummary { collisions, outside, blocked, covered, unreachable, walkable: v.walkable, has_door: v.has_door, relations, text: t }
    }

    /// No collision, nothing outside the room.
    pub fn is_clean(&self) -> bool {
        self.collisions.is_empty() && self.outside.is_empty()
    }

    /// Clean, no door blocked and every piece reachable (`check --strict`).
    pub fn is_usable(&self) -> bool {
        self.is_clean() && self.blocked.is_empty() && self.unreachable.is_empty()
    }

    /// `check --json`: `{"collisions": [[a, b]], "outside": [id], "blocked": [{"opening", "by"}],
    /// "covered": [{"opening", "by"}], "unreachable": [{"id", "reason"}], "walkable": 0–1}`.
    pub fn json(&self) -> serde_json::Value {
        let by = |l: &[(String, Vec<String>)]| l.iter().map(|(o, by)| serde_json::json!({"opening": o, "by": by})).collect::<Vec<_>>();
        serde_json::json!({
            "collisions": self.collisions.iter().map(|(a, b)| [a, b]).collect::<Vec<_>>(),
            "outside": self.outside,
            "blocked": by(&self.blocked),
            "covered": by(&self.covered),
            "unreachable": self.unreachable.iter().map(|(id, reason)| serde_json::json!({"id": id, "reason": reason})).collect::<Vec<_>>(),
            "walkable": (self.walkable * 1000.0).round() / 1000.0,
            "doors": self.has_door,
        })
    }

    /// The one-screen summary, headed by the file name.
    pub fn render(&self, file: &str) -> String {
        format!("{file}: valid scene\n{}", self.text)
    }
}

/// Doors, windows and walkways, after the collisions.
fn usability_lines(t: &mut String, scene: &Scene, blocked: &[(String, Vec<String>)], covered: &[(String, Vec<String>)], unreachable: &[(String, String)], walkable: f32, has_door: bool) {
    for o in &scene.room.openings {
        let _ = writeln!(t, "  {}", o.describe());
    }
    for (door, by) in blocked.iter().take(MAX_LISTED) {
        let _ = writeln!(t, "  warning: {door} blocked by {}", by.join(", "));
    }
    for (window, by) in covered.iter().take(MAX_LISTED) {
        let _ = writeln!(t, "  warning: {window} covered by {}", by.join(", "));
    }
    for (_, reason) in unreachable.iter().take(MAX_LISTED) {
        let _ = writeln!(t, "  warning: unreachable: {reason}");
    }
    if unreachable.len() > MAX_LISTED {
        let _ = writeln!(t, "  warning: … and {} more unreachable pieces", unreachable.len() - MAX_LISTED);
    }
    if has_door {
        if blocked.is_empty() && unreachable.is_empty() {
            let _ = writeln!(t, "  ok: every door free, every piece reachable by a walkway of 0.6 m");
        }
        let _ = writeln!(t, "  walkable floor: {:.0} % (reached from a door)", walkable * 100.0);
    } else {
        let _ = writeln!(t, "  no door: reachability not checked; walkable floor {:.0} %", walkable * 100.0);
    }
}
