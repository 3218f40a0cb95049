//! Whether a layout is usable, and why not (docs/FORMATS.md, "Usable rooms"): the one judge
//! that `check`, the edits' conflict resolution and placement, `eval` and the app's Problems
//! panel ask. Pure core, above `scene` and below `ops`.
//!
//! A room is usable when nothing collides, everything is inside, no piece stands in a door's
//! zone, and a walkway at least 0.6 m wide leads from a door to the side every floor piece is
//! used from. Covered windows are a warning.

pub mod arrange;
pub mod fit;
pub mod walkway;

use crate::scene::collision::{collisions, out_of_room, polygon_overlap_depth, EPS};
use crate::scene::{Object, Opening, Scene};
pub use walkway::{Blocked, Obstacle, Walkways};

/// A piece that cannot be reached, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Unreachable {
    pub object: usize,
    pub why: Blocked,
}

/// Every problem of a layout, by object and opening index.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub collisions: Vec<(usize, usize)>,
    pub outside: Vec<usize>,
    /// Doors with pieces in their zone: (opening index, object indices).
    pub blocked: Vec<(usize, Vec<usize>)>,
    /// Windows with tall pieces against them: (opening index, object indices).
    pub covered: Vec<(usize, Vec<usize>)>,
    /// Empty when the room has no door (reachability is then not judged).
    pub unreachable: Vec<Unreachable>,
    /// The share of the floor a person can stand on, reached from a door (0–1).
    pub walkable: f32,
    /// Whether the room has a door to walk in from.
    pub has_door: bool,
}

impl Verdict {
    /// No collision, nothing outside, no door blocked, every piece reachable (a covered
    /// window is a warning only).
    pub fn is_usable(&self) -> bool {
        self.collisions.is_empty() && self.outside.is_empty() && self.blocked.is_empty() && self.unreachable.is_empty()
    }
}

/// Judges the whole layout.
pub fn judge(scene: &Scene) -> Verdict {
    let walkways = Walkways::compute(scene);
    let has_door = walkways.doors > 0;
    let unreachable = if has_door {
        (0..scene.objects.len()).filter(|&i| walkway::on_floor(&scene.objects[i])).filter_map(|i| walkways.reach(scene, i).err().map(|why| Unreachable { object: i, why })).collect()
    } else {
        Vec::new()
    };
    let per_opening = |f: fn(&Scene, &Opening) -> Vec<usize>| -> Vec<(usize, Vec<usize>)> {
        scene.room.openings.iter().enumerate().map(|(k, o)| (k, f(scene, o))).filter(|(_, by)| !by.is_empty()).collect()
    };
    Verdict {
        collisions: collisions(scene),
        outside: out_of_room(scene),
        blocked: per_opening(door_blockers),
        covered: per_opening(window_coverers),
        unreachable,
        walkable: walkways.walkable(),
        has_door,
    }
}

/// Whether piece `o` stands in door `d`'s zone (pieces hung above the door's top excepted).
pub fn in_door_zone(floor: &[[f32; 2]], d: &Opening, o: &Object) -> bool {
    d.door_zone(floor).is_some_and(|z| o.bottom() < d.top() && polygon_overlap_depth(&z, &o.footprint()) > EPS)
}

/// Whether piece `o` covers window `w`: taller than its sill, within 0.3 m of its wall across it.
pub fn covers_window(floor: &[[f32; 2]], w: &Opening, o: &Object) -> bool {
    w.window_strip(floor).is_some_and(|z| o.top() > w.sill + EPS && o.bottom() < w.top() && polygon_overlap_depth(&z, &o.footprint()) > EPS)
}

/// The pieces in a door's zone (none for a window).
pub fn door_blockers(scene: &Scene, d: &Opening) -> Vec<usize> {
    let floor = scene.room.floor_polygon();
    (0..scene.objects.len()).filter(|&i| in_door_zone(&floor, d, &scene.objects[i])).collect()
}

/// The pieces covering a window (none for a door).
pub fn window_coverers(scene: &Scene, w: &Opening) -> Vec<usize> {
    let floor = scene.room.floor_polygon();
    (0..scene.objects.len()).filter(|&i| covers_window(&floor, w, &scene.objects[i])).collect()
}

/// Whether any piece of `scene` covers window `w` (which need not be in the scene yet).
pub fn window_coverers_in(scene: &Scene, w: &Opening) -> bool {
    let floor = scene.room.floor_polygon();
    scene.objects.iter().any(|o| covers_window(&floor, w, o))
}

/// The doors piece `o` would block, by id.
pub fn doors_blocked_by(scene: &Scene, o: &Object) -> Vec<String> {
    let floor = scene.room.floor_polygon();
    scene.room.doors().filter(|d| in_door_zone(&floor, d, o)).map(|d| d.id.clone()).collect()
}

/// The pieces reachable in `scene` (all floor pieces when the room has no door).
pub fn reachable(scene: &Scene) -> Vec<bool> {
    let w = Walkways::compute(scene);
    (0..scene.objects.len()).map(|i| w.doors == 0 || !walkway::on_floor(&scene.objects[i]) || w.reach(scene, i).is_ok()).collect()
}

/// What a name is in messages: an object's id, "the wall", or an opening's id.
pub fn obstacle_name(scene: &Scene, o: Option<Obstacle>) -> String {
    match o {
        Some(Obstacle::Piece(i)) => scene.objects.get(i).map_or_else(|| "a piece".into(), |o| o.id.clone()),
        Some(Obstacle::Wall(_)) | None => "the wall".into(),
    }
}

/// "bed-1: the way between desk-1 and wardrobe-1 is 0.42 m wide".
pub fn unreachable_reason(scene: &Scene, u: &Unreachable) -> String {
    let id = &scene.objects[u.object].id;
    let side = match walkway::access_sides(scene.objects[u.object].category).len() {
        1 => "its front",
        2 => "either long side",
        _ => "any side",
    };
    match &u.why {
        Blocked::NoAccessSide => format!("{id}: there is no floor 0.6 m wide at {side}"),
        Blocked::NotConnected => format!("{id}: no floor joins {side} to a door"),
        Blocked::Narrow { width, between: [a, _] } if *width <= EPS => format!("{id}: {} stands across the way", obstacle_name(scene, *a)),
        Blocked::Narrow { width, between: [a, b] } => {
            let (a, b) = (obstacle_name(scene, *a), obstacle_name(scene, *b));
            if a == b { format!("{id}: the way beside {a} is {width:.2} m wide") } else { format!("{id}: the way between {a} and {b} is {width:.2} m wide") }
        }
    }
}

#[cfg(test)]
mod tests;
