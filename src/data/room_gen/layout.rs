//! The layout being built: the room's walls, the pieces placed so far and the keep-clear zones
//! they claim, with the geometry the placements share.

use super::super::furniture::FurnitureItem;
use super::super::wrap_degrees;
use crate::scene::collision::{collides, footprints_overlap, inside_room};
use crate::scene::{Category, Object, Room, Scene};

pub(super) fn cm(x: f32) -> f32 {
    (x * 100.0).round() / 100.0
}

/// The yaw that turns an object's front toward `v` (exact for the four axes).
pub(super) fn yaw_facing(v: [f32; 2]) -> f32 {
    if v[0].abs() < 1e-6 {
        if v[1] > 0.0 { 0.0 } else { 180.0 }
    } else if v[1].abs() < 1e-6 {
        if v[0] > 0.0 { 90.0 } else { -90.0 }
    } else {
        wrap_degrees(v[0].atan2(v[1]).to_degrees())
    }
}

/// One straight wall of the floor polygon, walked counter-clockwise.
#[derive(Debug, Clone, Copy)]
pub(super) struct Wall {
    pub(super) a: [f32; 2],
    pub(super) dir: [f32; 2],
    pub(super) inward: [f32; 2],
    pub(super) len: f32,
    pub(super) yaw: f32,
}

impl Wall {
    pub(super) fn point(&self, t: f32, off: f32) -> [f32; 2] {
        [self.a[0] + self.dir[0] * t + self.inward[0] * off, self.a[1] + self.dir[1] * t + self.inward[1] * off]
    }

    /// The centre of a piece of `size` standing `gap` off this wall at `t`, facing into the room.
    pub(super) fn against(&self, t: f32, size: [f32; 3], gap: f32) -> [f32; 3] {
        let p = self.point(t, size[2] / 2.0 + gap);
        [p[0], size[1] / 2.0, p[1]]
    }

    pub(super) fn project(&self, p: [f32; 2]) -> f32 {
        (p[0] - self.a[0]) * self.dir[0] + (p[1] - self.a[1]) * self.dir[1]
    }

    pub(super) fn faces(&self, v: [f32; 2]) -> bool {
        (self.inward[0] - v[0]).abs() < 1e-4 && (self.inward[1] - v[1]).abs() < 1e-4
    }
}

pub(super) fn walls_of(room: &Room) -> Vec<Wall> {
    let p = room.floor_polygon();
    let n = p.len();
    (0..n)
        .filter_map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if len < 1e-4 {
                return None;
            }
            let dir = [d[0] / len, d[1] / len];
            // Counter-clockwise on (x, z): the room lies to the left of each edge.
            let inward = [-dir[1], dir[0]];
            Some(Wall { a, dir, inward, len, yaw: yaw_facing(inward) })
        })
        .collect()
}

pub(super) fn blank(category: Category, item: &FurnitureItem, position: [f32; 3], yaw: f32) -> Object {
    Object {
        id: String::new(),
        category,
        description: item.description.clone(),
        asset: None,
        position,
        size: item.size_m,
        yaw: wrap_degrees(yaw),
    }
}

/// A keep-clear rectangle around `o`, full room height: `left`/`right` along its local x,
/// `back`/`front` along its local z (the piece itself included).
pub(super) fn zone_around(o: &Object, left: f32, right: f32, back: f32, front: f32, height: f32) -> Object {
    let c = o.local_to_world_xz([(right - left) / 2.0, (front - back) / 2.0]);
    Object {
        id: String::new(),
        category: o.category,
        description: String::new(),
        asset: None,
        position: [c[0], height / 2.0, c[1]],
        size: [o.size[0] + left + right, height, o.size[2] + back + front],
        yaw: o.yaw,
    }
}

/// The walking space in front of `o` (not including `o`).
pub(super) fn front_zone(o: &Object, depth: f32, height: f32) -> Object {
    let c = o.local_to_world_xz([0.0, o.size[2] / 2.0 + depth / 2.0]);
    Object {
        id: String::new(),
        category: o.category,
        description: String::new(),
        asset: None,
        position: [c[0], height / 2.0, c[1]],
        size: [o.size[0], height, depth],
        yaw: o.yaw,
    }
}

pub(super) struct Zone {
    pub(super) rect: Object,
    pub(super) owner: String,
}

pub(super) struct Layout {
    pub(super) scene: Scene,
    pub(super) walls: Vec<Wall>,
    pub(super) zones: Vec<Zone>,
}

/// Whether a new piece's zone must lie inside the room (walking space in front of a wall piece)
/// or only be kept free of other furniture (the sides of a bed in a corner).
#[derive(Clone, Copy, PartialEq)]
pub(super) enum ZoneRule {
    Inside,
    Free,
}

impl Layout {
    pub(super) fn new(room: Room) -> Layout {
        Layout { walls: walls_of(&room), scene: Scene::new(room), zones: Vec::new() }
    }

    pub(super) fn height(&self) -> f32 {
        self.scene.room.height()
    }

    pub(super) fn full(&self) -> bool {
        self.scene.objects.len() >= self.scene.room.room_type.max_objects()
    }

    pub(super) fn get(&self, id: &str) -> Object {
        self.scene.get(id).expect("ids returned by add exist").clone()
    }

    /// Whether `o` may stand here: room not full, inside, no collision, and (for floor pieces)
    /// outside every keep-clear zone except those of `allowed` owners.
    pub(super) fn fits(&self, o: &Object, allowed: &[&str]) -> bool {
        if self.full() || !inside_room(&self.scene.room, o) {
            return false;
        }
        if self.scene.objects.iter().any(|p| collides(o, p)) {
            return false;
        }
        o.category.is_lamp()
            || !self.zones.iter().any(|z| !allowed.contains(&z.owner.as_str()) && footprints_overlap(o, &z.rect))
    }

    pub(super) fn zone_clear(&self, zone: &Object, rule: ZoneRule) -> bool {
        if rule == ZoneRule::Inside && !inside_room(&self.scene.room, zone) {
            return false;
        }
        !self.scene.objects.iter().any(|p| !p.category.is_lamp() && footprints_overlap(zone, p))
    }

    /// Adds `o` with its zones if it fits; returns its new id.
    pub(super) fn try_add(&mut self, mut o: Object, allowed: &[&str], zones: Vec<(Object, ZoneRule)>) -> Option<String> {
        if !self.fits(&o, allowed) || !zones.iter().all(|(z, r)| self.zone_clear(z, *r)) {
            return None;
        }
        let id = self.scene.next_id(o.category);
        o.id = id.clone();
        self.scene.objects.push(o);
        for (rect, _) in zones {
            self.zones.push(Zone { rect, owner: id.clone() });
        }
        Some(id)
    }

    pub(super) fn mark(&self) -> (usize, usize) {
        (self.scene.objects.len(), self.zones.len())
    }

    pub(super) fn rollback(&mut self, m: (usize, usize)) {
        self.scene.objects.truncate(m.0);
        self.zones.truncate(m.1);
    }
}
