//! Manual edits of doors and windows (docs/FORMATS.md, "Openings"): set one's wall, offset,
//! size, sill, swing and hinge; add a door or a window where a designer would put one
//! (`crate::layout::fit`, else the longest free stretch of wall); delete one. Pure: each
//! returns the next scene, checked like a loaded scene file, or a one-line refusal.

use super::edit::Outcome;
use crate::scene::{Opening, OpeningKind, Scene, SceneError, io};

/// The door the "Add door" button asks for (m); `fit` narrows it by up to 10 cm where needed.
pub const DOOR_WIDTH: f32 = 0.9;
pub const DOOR_HEIGHT: f32 = 2.05;
/// The window the "Add window" button asks for: width, height and sill (m).
pub const WINDOW: [f32; 3] = [1.2, 1.2, 0.9];
/// How far an opening added on a free stretch keeps from corners and its neighbours (m).
const MARGIN: f32 = 0.1;

fn index(scene: &Scene, id: &str) -> Result<usize, String> {
    scene.room.openings.iter().position(|o| o.id == id).ok_or_else(|| format!("no door or window \"{id}\""))
}

/// The scene file's rules on the result; the refusal is the rule's own words, without the path.
fn checked(out: Outcome) -> Result<Outcome, String> {
    match io::validate(&out.scene) {
        Ok(()) => Ok(out),
        Err(SceneError::Invalid { message, .. }) => Err(message),
        Err(e) => Err(e.to_string()),
    }
}

/// "move door-1" (wall or offset), "resize door-1" (width or height), else "edit door-1".
pub fn label(old: &Opening, new: &Opening) -> String {
    let what = if old.width != new.width || old.height != new.height {
        "resize"
    } else if old.wall != new.wall || old.offset != new.offset {
        "move"
    } else {
        "edit"
    };
    format!("{what} {}", new.id)
}

/// Replaces the opening with `opening`'s id by `opening` (its kind stays what it was).
pub fn set(scene: &Scene, opening: &Opening) -> Result<Outcome, String> {
    let k = index(scene, &opening.id)?;
    let old = &scene.room.openings[k];
    if old.kind != opening.kind {
        return Err(format!("{} is a {}; delete it and add a {}", old.id, old.kind.name(), opening.kind.name()));
    }
    if ![opening.offset, opening.width, opening.height, opening.sill].iter().all(|v| v.is_finite()) {
        return Err("numbers must be finite".into());
    }
    let mut o = opening.clone();
    if !o.is_door() {
        (o.swing, o.hinge) = (None, None);
    }
    let mut next = scene.clone();
    next.room.openings[k] = o;
    checked(Outcome { scene: next, label: label(old, opening), select: None })
}

pub fn delete(scene: &Scene, id: &str) -> Result<Outcome, String> {
    let k = index(scene, id)?;
    let mut next = scene.clone();
    next.room.openings.remove(k);
    checked(Outcome { scene: next, label: format!("delete {id}"), select: Some(None) })
}

/// A new door or window, selected: where `fit` puts it (the room stays usable, the window
/// uncovered), else in the middle of the longest free stretch of wall.
pub fn add(scene: &Scene, kind: OpeningKind) -> Result<Outcome, String> {
    let id = next_id(scene, kind);
    let fitted = match kind {
        OpeningKind::Door => crate::layout::fit::best_door(scene, &id, DOOR_WIDTH),
        OpeningKind::Window => crate::layout::fit::best_window(scene, &id, WINDOW[0], WINDOW[1], WINDOW[2]),
    };
    let o = fitted.or_else(|| on_free_stretch(scene, &id, kind)).ok_or_else(|| {
        let width = if kind == OpeningKind::Door { DOOR_WIDTH } else { WINDOW[0] };
        format!("no wall has {:.2} m free for a {}", width + 2.0 * MARGIN, kind.name())
    })?;
    let mut next = scene.clone();
    next.room.openings.push(o);
    checked(Outcome { scene: next, label: format!("add {id}"), select: Some(Some(id)) })
}

/// The first `door-N` / `window-N` that no opening and no object has.
pub fn next_id(scene: &Scene, kind: OpeningKind) -> String {
    (1..)
        .map(|n| format!("{}-{n}", kind.name()))
        .find(|id| scene.get(id).is_none() && scene.room.opening(id).is_none())
        .expect("an unbounded range always has a free id")
}

/// The opening of `kind`'s default size centred on the longest free stretch of any wall (the
/// first wall on a tie), keeping `MARGIN` from corners and other openings.
fn on_free_stretch(scene: &Scene, id: &str, kind: OpeningKind) -> Option<Opening> {
    let h = scene.room.height();
    let (width, height, sill) = match kind {
        OpeningKind::Door => (DOOR_WIDTH, DOOR_HEIGHT.min(h), 0.0),
        OpeningKind::Window => (WINDOW[0], WINDOW[1].min(h - WINDOW[2] - MARGIN), WINDOW[2]),
    };
    if height <= 0.3 {
        return None;
    }
    let (wall, a, b) = free_stretches(scene).into_iter().filter(|(_, a, b)| b - a >= width + 2.0 * MARGIN).max_by(|x, y| (x.2 - x.1).total_cmp(&(y.2 - y.1)).then(y.0.cmp(&x.0)))?;
    let offset = (((a + b) / 2.0) * 100.0).round() / 100.0;
    Some(Opening { id: id.into(), kind, wall, offset, width, height, sill, swing: None, hinge: None })
}

/// Every stretch of wall between corners and openings: (wall, from, to) in metres along it.
fn free_stretches(scene: &Scene) -> Vec<(usize, f32, f32)> {
    let floor = scene.room.floor_polygon();
    let n = floor.len();
    let mut out = Vec::new();
    for wall in 0..n {
        let (p, q) = (floor[wall], floor[(wall + 1) % n]);
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        out.extend(crate::scene::openings::wall_stretches(scene.room.openings.iter().filter(|o| o.wall == wall), len).into_iter().map(|(a, b)| (wall, a, b)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bedroom() -> Scene {
        crate::scene::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    #[test]
    fn an_edit_off_its_wall_is_refused_in_the_rules_words_and_a_move_is_labelled() {
        let s = bedroom();
        let mut d = s.room.opening("door-1").unwrap().clone();
        d.offset = 3.0;
        let out = set(&s, &d).unwrap();
        assert_eq!(out.label, "move door-1");
        assert_eq!(out.scene.room.opening("door-1").unwrap().offset, 3.0);
        d.offset = 3.5;
        let e = set(&s, &d).unwrap_err();
        assert!(e.starts_with("door-1 runs from 3.10 m to 3.90 m along wall 3, which is 3.60 m long"), "{e}");
        d.offset = 2.7;
        d.width = 1.0;
        assert_eq!(set(&s, &d).unwrap().label, "resize door-1");
        let mut w = s.room.opening("window-1").unwrap().clone();
        w.sill = 2.0;
        assert!(set(&s, &w).unwrap_err().contains("above the room's 2.80 m"));
        w.kind = OpeningKind::Door;
        assert!(set(&s, &w).unwrap_err().contains("window-1 is a window"));
    }

    #[test]
    fn added_openings_get_free_ids_and_a_place_on_a_wall_and_delete_removes_them() {
        let s = bedroom();
        let out = add(&s, OpeningKind::Window).unwrap();
        assert_eq!(out.select, Some(Some("window-2".to_string())));
        assert_eq!(out.scene.room.openings.len(), 3);
        let w = out.scene.room.opening("window-2").unwrap();
        assert!(!crate::layout::window_coverers_in(&s, w), "placed where nothing covers it");
        let out = add(&out.scene, OpeningKind::Door).unwrap();
        assert_eq!(out.label, "add door-2");
        let out = delete(&out.scene, "window-1").unwrap();
        assert!(out.scene.room.opening("window-1").is_none());
        assert_eq!(next_id(&out.scene, OpeningKind::Window), "window-1");
        assert!(delete(&s, "bed").is_err());
    }

    #[test]
    fn a_wall_full_of_windows_leaves_the_longest_stretch_elsewhere_and_none_when_all_are_full() {
        let mut s = bedroom();
        s.objects.clear();
        s.room.openings.clear();
        assert_eq!(on_free_stretch(&s, "door-9", OpeningKind::Door).map(|o| (o.wall, o.offset)), Some((0, 2.2)), "the first of the long walls");
        let walls = [4.4f32, 3.6, 4.4, 3.6];
        for (wall, len) in walls.iter().enumerate() {
            let k = (len / 0.5).floor() as usize;
            for j in 0..k {
                s.room.openings.push(Opening { id: format!("w{wall}-{j}"), kind: OpeningKind::Window, wall, offset: 0.25 + j as f32 * 0.5, width: 0.5, height: 1.0, sill: 1.0, swing: None, hinge: None });
            }
        }
        assert!(on_free_stretch(&s, "door-9", OpeningKind::Door).is_none());
        assert!(add(&s, OpeningKind::Door).unwrap_err().starts_with("no wall has 1.10 m free"));
    }
}
