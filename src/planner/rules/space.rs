//! Room geometry the rules planner reasons with: the floor's bounds and centre, free floor to
//! the walls and between boxes, an object's front and head ends, facing yaws.

use crate::layout::arrange;
use crate::planner::aabb_half;
use crate::ops::{self, Direction};
use crate::scene::graph::Relation;
use crate::scene::{Category, Object, Scene};

pub(super) fn vec_dir(v: [f32; 2]) -> Option<Direction> {
    if v == [0.0, 0.0] {
        return None;
    }
    Some(if v[0].abs() >= v[1].abs() {
        if v[0] < 0.0 { Direction::Left } else { Direction::Right }
    } else if v[1] < 0.0 {
        Direction::Back
    } else {
        Direction::Front
    })
}

/// The relation on `r`'s own front side, in the room frame.
pub(super) fn front_relation(r: &Object) -> Relation {
    let f = r.front_xz();
    if f[0].abs() > f[1].abs() {
        if f[0] > 0.0 { Relation::RightOf } else { Relation::LeftOf }
    } else if f[1] < 0.0 {
        Relation::Behind
    } else {
        Relation::InFrontOf
    }
}

/// The floor's bounding box `(min x, max x, min z, max z)`.
pub(super) fn floor_bounds(scene: &Scene) -> (f32, f32, f32, f32) {
    let poly = scene.room.floor_polygon();
    let mut b = (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
    for p in poly {
        b.0 = b.0.min(p[0]);
        b.1 = b.1.max(p[0]);
        b.2 = b.2.min(p[1]);
        b.3 = b.3.max(p[1]);
    }
    if !b.0.is_finite() {
        let (hx, hz) = (scene.room.size[0] / 2.0, scene.room.size[2] / 2.0);
        return (-hx, hx, -hz, hz);
    }
    b
}

pub(super) fn floor_center(scene: &Scene) -> [f32; 2] {
    let b = floor_bounds(scene);
    [(b.0 + b.1) / 2.0, (b.2 + b.3) / 2.0]
}

/// Free floor between `o`'s box and the wall in direction `d`.
pub(super) fn wall_gap(scene: &Scene, o: &Object, d: Direction) -> f32 {
    let (x0, x1, z0, z1) = floor_bounds(scene);
    let (hx, hz) = aabb_half(o);
    let (x, z) = (o.position[0], o.position[2]);
    let g = match d {
        Direction::Left => (x - hx) - x0,
        Direction::Right => x1 - (x + hx),
        Direction::Back => (z - hz) - z0,
        Direction::Front => z1 - (z + hz),
    };
    g.max(0.0)
}

/// Free space between the boxes of `o` and `r` along direction `d` (0 when they overlap).
pub(super) fn axis_gap(o: &Object, r: &Object, d: Direction) -> f32 {
    let (ohx, ohz) = aabb_half(o);
    let (rhx, rhz) = aabb_half(r);
    let g = match d {
        Direction::Left => (o.position[0] - ohx) - (r.position[0] + rhx),
        Direction::Right => (r.position[0] - rhx) - (o.position[0] + ohx),
        Direction::Back => (o.position[2] - ohz) - (r.position[2] + rhz),
        Direction::Front => (r.position[2] - rhz) - (o.position[2] + ohz),
    };
    g.max(0.0)
}

/// Free floor to the left and right of `r` (room directions): to the nearest object beside it
/// or the wall.
pub(super) fn side_gaps(scene: &Scene, r: &Object) -> (f32, f32) {
    (free_toward(scene, r, Direction::Left), free_toward(scene, r, Direction::Right))
}

/// What "at the head of" (or "at") `r` names, in its own frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum HeadAt {
    /// Its front: a desk or dressing table (used from the front), and anything but a table or bed.
    Front,
    /// A table longer front to back: its two ends are its front and back.
    FrontAndBack,
    /// A table longer side to side (its ends are its sides), or beside a bed's head.
    Sides,
}

pub(super) fn head_at(r: &Object) -> HeadAt {
    let desk_like = matches!(r.category, Category::Desk | Category::DressingTable);
    let table = arrange::is_served_table(r.category) && !desk_like;
    match (table, r.category.is_bed()) {
        (true, _) if r.size[2] > r.size[0] => HeadAt::FrontAndBack,
        (true, _) | (_, true) => HeadAt::Sides,
        _ => HeadAt::Front,
    }
}

/// Free floor beside `r`'s own left and right sides (its local −x and +x): to the nearest
/// object beside it or the wall, in the room direction each side faces.
pub(super) fn local_side_gaps(scene: &Scene, r: &Object) -> (f32, f32) {
    let toward = |rel: Relation| relation_direction(ops::object_to_room(rel, r.yaw));
    (free_toward(scene, r, toward(Relation::LeftOf)), free_toward(scene, r, toward(Relation::RightOf)))
}

/// The room direction of a horizontal room-frame relation.
fn relation_direction(rel: Relation) -> Direction {
    match rel.loose() {
        Relation::LeftOf => Direction::Left,
        Relation::RightOf => Direction::Right,
        Relation::Behind => Direction::Back,
        _ => Direction::Front,
    }
}

/// Free floor from `r`'s box in room direction `d`: to the wall or the nearest object in the
/// way (one whose box overlaps `r`'s across `d` and starts past `r`'s side, 1 cm slack; lamps
/// hang out of the way).
fn free_toward(scene: &Scene, r: &Object, d: Direction) -> f32 {
    let (hx, hz) = aabb_half(r);
    let across_x = matches!(d, Direction::Left | Direction::Right);
    let beyond = |o: &Object| {
        let (ohx, ohz) = aabb_half(o);
        let overlaps = if across_x { (o.position[2] - r.position[2]).abs() < ohz + hz } else { (o.position[0] - r.position[0]).abs() < ohx + hx };
        let v = d.vector();
        let (gap_x, gap_z) = ((o.position[0] - r.position[0]) * v[0] - ohx - hx, (o.position[2] - r.position[2]) * v[1] - ohz - hz);
        overlaps && if across_x { gap_x } else { gap_z } >= -0.01
    };
    scene
        .objects
        .iter()
        .filter(|o| o.id != r.id && !o.category.is_lamp() && beyond(o))
        .map(|o| axis_gap(r, o, d))
        .fold(wall_gap(scene, r, d), f32::min)
}

/// The yaw (degrees) at which `o` faces the point `p`, or `None` when it is at `p`.
pub(super) fn yaw_to(o: &Object, p: [f32; 2]) -> Option<f32> {
    let (dx, dz) = (p[0] - o.position[0], p[1] - o.position[2]);
    if dx.abs() < 1e-4 && dz.abs() < 1e-4 {
        return None;
    }
    Some(dx.atan2(dz).to_degrees())
}

/// The yaw at which an object faces room direction `d` (front faces +z at yaw 0).
pub(super) fn dir_yaw(d: Direction) -> f32 {
    match d {
        Direction::Front => 0.0,
        Direction::Right => 90.0,
        Direction::Back => 180.0,
        Direction::Left => -90.0,
    }
}
