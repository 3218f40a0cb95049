//! Doors and windows for a furnished room that has none, where a designer would put them (the
//! room generator and the bundled rooms use it): a door on a wall where its zone is free and
//! every piece stays reachable, with the most room in front of it; a window on a wall away from
//! the door where no tall piece covers it.

use super::{judge, Verdict};
use crate::scene::{Opening, OpeningKind, Scene};

/// Candidate offsets along a wall are this far apart (m), and this far from its corners.
const STEP: f32 = 0.1;
const CORNER: f32 = 0.1;

/// A door of `width` (or, where none fits, up to 10 cm narrower; 2.05 m high) where the room
/// stays usable: of the spots whose zone is free and that keep [`DOOR_SPACING`] from the other
/// doors, the one with the most room in front of it that keeps every piece reachable.
pub fn best_door(scene: &Scene, id: &str, width: f32) -> Option<Opening> {
    [width, width - 0.05, width - 0.1].into_iter().find_map(|w| best_door_of(scene, id, w))
}

/// Spots judged in full per door width, the ones with the most room in front of them first.
const JUDGED: usize = 12;

/// Least wall between two doors (m): doors side by side read as one double door.
pub const DOOR_SPACING: f32 = 1.0;

/// Whether `door` keeps [`DOOR_SPACING`] from every door of the room (centre to centre, less
/// their half widths, so doors on two walls meeting at a corner count too).
fn apart_from_doors(scene: &Scene, floor: &[[f32; 2]], door: &Opening) -> bool {
    let Some(s) = door.span(floor) else { return false };
    scene.room.doors().filter_map(|d| Some((d.span(floor)?, d.width))).all(|(t, w)| {
        let (a, b) = (s.centre(), t.centre());
        (a[0] - b[0]).hypot(a[1] - b[1]) >= (door.width + w) / 2.0 + DOOR_SPACING
    })
}

fn best_door_of(scene: &Scene, id: &str, width: f32) -> Option<Opening> {
    let door = |wall, offset| Opening { id: id.into(), kind: OpeningKind::Door, wall, offset, width, height: 2.05_f32.min(scene.room.height()), sill: 0.0, swing: None, hinge: None };
    let floor = scene.room.floor_polygon();
    // Cheap first: the zone must be free; then the spots with the most room around the zone.
    let mut free: Vec<(f32, Opening)> = candidates(scene, width)
        .into_iter()
        .map(|(wall, offset)| door(wall, offset))
        .filter(|d| apart_from_doors(scene, &floor, d) && !scene.objects.iter().any(|o| super::in_door_zone(&floor, d, o)))
        .map(|d| (room_in_front(scene, &floor, &d), d))
        .collect();
    free.sort_by(|a, b| b.0.total_cmp(&a.0));
    free.into_iter()
        .take(JUDGED)
        .map(|(_, d)| d)
        .find(|d| {
            let mut s = scene.clone();
            s.room.openings.push(d.clone());
            usable_with(&judge(&s), scene)
        })
}

/// A window of `width` × `height` at `sill`, uncovered, as far from the doors as the walls allow.
pub fn best_window(scene: &Scene, id: &str, width: f32, height: f32, sill: f32) -> Option<Opening> {
    let floor = scene.room.floor_polygon();
    let height = height.min(scene.room.height() - sill - 0.1);
    if height <= 0.3 {
        return None;
    }
    let doors: Vec<[f32; 2]> = scene.room.doors().filter_map(|d| d.span(&floor)).map(|s| s.centre()).collect();
    candidates(scene, width)
        .into_iter()
        .map(|(wall, offset)| Opening { id: id.into(), kind: OpeningKind::Window, wall, offset, width, height, sill, swing: None, hinge: None })
        .filter(|w| !super::window_coverers_in(scene, w))
        .filter_map(|w| {
            let c = w.span(&floor)?.centre();
            let away = doors.iter().map(|d| (d[0] - c[0]).hypot(d[1] - c[1])).fold(f32::INFINITY, f32::min);
            Some((if away.is_finite() { away } else { 0.0 }, w))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, w)| w)
}

/// How far the nearest floor piece stands from the door's zone (m, up to 2).
fn room_in_front(scene: &Scene, floor: &[[f32; 2]], d: &Opening) -> f32 {
    let Some(zone) = d.door_zone(floor) else { return 0.0 };
    scene
        .objects
        .iter()
        .filter(|o| super::walkway::blocks_walkways(o))
        .map(|o| crate::scene::collision::polygon_distance(&zone, &o.footprint()))
        .fold(2.0, f32::min)
}

/// The room is as usable with the opening as without: nothing newly blocked or cut off.
fn usable_with(v: &Verdict, before: &Scene) -> bool {
    v.blocked.is_empty() && v.unreachable.is_empty() && v.collisions.len() <= crate::scene::collision::collisions(before).len()
}

/// (wall, offset) spots for an opening of `width`, on walls long enough, clear of the
/// openings already there.
fn candidates(scene: &Scene, width: f32) -> Vec<(usize, f32)> {
    let floor = scene.room.floor_polygon();
    let n = floor.len();
    let mut out = Vec::new();
    for wall in 0..n {
        let (a, b) = (floor[wall], floor[(wall + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        // Whole centimetres, so that files keep round numbers.
        let spots = ((len - width - 2.0 * CORNER) / STEP + 1e-3).floor().max(-1.0) as i32 + 1;
        for k in 0..spots {
            let offset = ((width / 2.0 + CORNER + k as f32 * STEP) * 100.0).round() / 100.0;
            let free = scene.room.openings.iter().all(|o| o.wall != wall || (o.offset - offset).abs() >= (o.width + width) / 2.0 + CORNER);
            if free {
                out.push((wall, offset));
            }
        }
    }
    out
}
