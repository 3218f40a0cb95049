//! The room's shell as triangles: the floor (the triangulated room polygon) and walls with
//! thickness around it, holed where the doors and windows are (docs/FORMATS.md, "Openings"),
//! and where each opening's frame stands in its hole. Pure, so the renderer draws it and the
//! glTF export writes it.

use glam::{Mat4, Quat, Vec3};

use crate::scene::collision::signed_area;
use crate::scene::vertex::Vertex;
use crate::scene::{Hinge, Opening, Room};

/// Wall thickness drawn outside the floor polygon (m).
pub const WALL_THICKNESS: f32 = 0.1;
/// Height of the skirting left when a wall between the eye and the room is cut away (m).
pub const SKIRTING: f32 = 0.1;

/// Ear-clipping triangulation of a simple polygon with positive shoelace area on `(x, z)`.
pub fn triangulate(poly: &[[f32; 2]]) -> Vec<[usize; 3]> {
    let n = poly.len();
    if n < 3 {
        return Vec::new();
    }
    let mut idx: Vec<usize> = (0..n).collect();
    if signed_area(poly) < 0.0 {
        idx.reverse();
    }
    let cross = |o: [f32; 2], a: [f32; 2], b: [f32; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let inside = |p: [f32; 2], a: [f32; 2], b: [f32; 2], c: [f32; 2]| cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0;
    let mut out = Vec::new();
    let mut guard = 0;
    while idx.len() > 3 && guard < 10_000 {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for i in 0..m {
            let (ia, ib, ic) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let (a, b, c) = (poly[ia], poly[ib], poly[ic]);
            if cross(a, b, c) <= 1e-9 {
                continue;
            }
            if idx.iter().any(|&j| j != ia && j != ib && j != ic && inside(poly[j], a, b, c)) {
                continue;
            }
            out.push([ia, ib, ic]);
            idx.remove(i);
            clipped = true;
            break;
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

pub(crate) fn v(p: [f32; 3], n: [f32; 3]) -> Vertex {
    Vertex { position: p, normal: n, uv: [p[0], p[2]] }
}

/// Floor triangles at y = 0, normal up.
pub fn floor_vertices(room: &Room) -> Vec<Vertex> {
    let poly = room.floor_polygon();
    let mut out = Vec::new();
    for t in triangulate(&poly) {
        for &i in &t {
            out.push(v([poly[i][0], 0.0, poly[i][1]], [0.0, 1.0, 0.0]));
        }
    }
    out
}

fn push_quad(out: &mut Vec<Vertex>, q: [[f32; 3]; 4], n: [f32; 3]) {
    for &i in &[0usize, 1, 2, 0, 2, 3] {
        out.push(v(q[i], n));
    }
}

/// A hole in one wall, in the wall's own coordinates: `t` metres along the floor edge from
/// its start, `y` metres above the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Hole {
    t0: f32,
    t1: f32,
    y0: f32,
    y1: f32,
}

/// The holes the openings of wall `wall` cut, clipped to the wall (`len` long, `h` high),
/// sorted along it; openings that overlap (the scene file refuses them, docs/FORMATS.md,
/// "Openings") make one hole spanning both.
fn holes(room: &Room, wall: usize, len: f32, h: f32) -> Vec<Hole> {
    let mut out: Vec<Hole> = room
        .openings
        .iter()
        .filter(|o| o.wall == wall)
        .map(|o| Hole { t0: (o.offset - o.width / 2.0).max(0.0), t1: (o.offset + o.width / 2.0).min(len), y0: o.sill.max(0.0), y1: o.top().min(h) })
        .filter(|k| k.t1 - k.t0 > 1e-4 && k.y1 - k.y0 > 1e-4)
        .collect();
    out.sort_by(|a, b| a.t0.total_cmp(&b.t0));
    let mut merged: Vec<Hole> = Vec::with_capacity(out.len());
    for k in out {
        match merged.last_mut() {
            Some(m) if k.t0 < m.t1 => *m = Hole { t0: m.t0, t1: m.t1.max(k.t1), y0: m.y0.min(k.y0), y1: m.y1.max(k.y1) },
            _ => merged.push(k),
        }
    }
    merged
}

/// The wall `[0, len] × [0, h]` minus the holes, as rectangles `(t0, t1, y0, y1)`: full-height
/// piers between the holes, and the wall below each sill and above each head.
fn pieces(len: f32, h: f32, holes: &[Hole]) -> Vec<[f32; 4]> {
    let mut out = Vec::new();
    let mut from = 0.0;
    for k in holes {
        if k.t0 > from {
            out.push([from, k.t0, 0.0, h]);
        }
        if k.y0 > 0.0 {
            out.push([k.t0, k.t1, 0.0, k.y0]);
        }
        if k.y1 < h {
            out.push([k.t0, k.t1, k.y1, h]);
        }
        from = k.t1;
    }
    if len > from {
        out.push([from, len, 0.0, h]);
    }
    out
}

/// One wall's slab (inner face on the floor edge `a → b`, outer face `WALL_THICKNESS` out),
/// writing into the solid or the faded triangles.
struct Slab<'a> {
    a: [f32; 2],
    along: [f32; 2],
    inward: [f32; 2],
    /// Cut away (between the eye and the room): only what is under the skirting is solid.
    between: bool,
    solid: &'a mut Vec<Vertex>,
    faded: &'a mut Vec<Vertex>,
}

impl Slab<'_> {
    /// The point `t` along the wall, `y` up, `depth` into the wall from its inner face.
    fn at(&self, t: f32, y: f32, depth: f32) -> [f32; 3] {
        [self.a[0] + self.along[0] * t - self.inward[0] * depth, y, self.a[1] + self.along[1] * t - self.inward[1] * depth]
    }

    /// `y0..y1` in the parts that go to one list: `(y0, y1, solid)`.
    fn split(&self, y0: f32, y1: f32) -> Vec<(f32, f32, bool)> {
        if !self.between || y1 <= SKIRTING {
            vec![(y0, y1, true)]
        } else if y0 >= SKIRTING {
            vec![(y0, y1, false)]
        } else {
            vec![(y0, SKIRTING, true), (SKIRTING, y1, false)]
        }
    }

    fn push(&mut self, solid: bool, q: [[f32; 3]; 4], n: [f32; 3]) {
        push_quad(if solid { &mut *self.solid } else { &mut *self.faded }, q, n);
    }

    /// The inner and outer faces of the rectangle `t0..t1 × y0..y1`, its top when it is the
    /// wall's top, and the skirting's top where the cut-away wall is split.
    fn face(&mut self, [t0, t1, y0, y1]: [f32; 4], top: bool) {
        let (in_n, out_n) = ([self.inward[0], 0.0, self.inward[1]], [-self.inward[0], 0.0, -self.inward[1]]);
        let parts = self.split(y0, y1);
        let t = WALL_THICKNESS;
        for &(y0, y1, solid) in &parts {
            self.push(solid, [self.at(t0, y0, 0.0), self.at(t1, y0, 0.0), self.at(t1, y1, 0.0), self.at(t0, y1, 0.0)], in_n);
            self.push(solid, [self.at(t1, y0, t), self.at(t0, y0, t), self.at(t0, y1, t), self.at(t1, y1, t)], out_n);
        }
        if parts.len() == 2 {
            self.cap(t0, t1, SKIRTING, 1.0);
        }
        if top {
            self.cap(t0, t1, y1, 1.0);
        }
    }

    /// A horizontal face through the wall's thickness at height `y`, facing up (`ny` 1) or
    /// down (−1).
    fn cap(&mut self, t0: f32, t1: f32, y: f32, ny: f32) {
        let solid = !self.between || y <= SKIRTING + 1e-4;
        let t = WALL_THICKNESS;
        self.push(solid, [self.at(t0, y, t), self.at(t1, y, t), self.at(t1, y, 0.0), self.at(t0, y, 0.0)], [0.0, ny, 0.0]);
    }

    /// A vertical face through the wall's thickness at `t`, facing along the wall (`s` 1) or
    /// back (−1).
    fn jamb(&mut self, t: f32, y0: f32, y1: f32, s: f32) {
        let n = [self.along[0] * s, 0.0, self.along[1] * s];
        for (y0, y1, solid) in self.split(y0, y1) {
            self.push(solid, [self.at(t, y0, 0.0), self.at(t, y0, WALL_THICKNESS), self.at(t, y1, WALL_THICKNESS), self.at(t, y1, 0.0)], n);
        }
    }

    /// The reveals that close a hole through the thickness: jambs, sill and head (not where
    /// the hole meets the wall's end, floor or top).
    fn reveals(&mut self, k: &Hole, len: f32, h: f32) {
        if k.t0 > 0.0 {
            self.jamb(k.t0, k.y0, k.y1, 1.0);
        }
        if k.t1 < len {
            self.jamb(k.t1, k.y0, k.y1, -1.0);
        }
        if k.y0 > 0.0 {
            self.cap(k.t0, k.t1, k.y0, 1.0);
        }
        if k.y1 < h {
            self.cap(k.t0, k.t1, k.y1, -1.0);
        }
    }
}

/// Whether a wall through `on_wall` with unit normal `inward` stands between the eye and the
/// room (the eye on its outer side): such a wall is cut away, and so are its doors and windows.
pub fn is_cut_away(on_wall: [f32; 2], inward: [f32; 2], eye: Vec3) -> bool {
    (eye.x - on_wall[0]) * inward[0] + (eye.z - on_wall[1]) * inward[1] < 0.0
}

/// Wall triangles: `(solid, faded)`, with a hole through the thickness for every door and
/// window, its reveals closed. A wall whose plane has the eye on its outer side stands between
/// the eye and the room: only its skirting stays solid, the rest is faded.
pub fn wall_vertices(room: &Room, eye: Vec3) -> (Vec<Vertex>, Vec<Vertex>) {
    let poly = room.floor_polygon();
    // The room is to the left of each edge for a positive-area polygon.
    let sign = if signed_area(&poly) < 0.0 { -1.0 } else { 1.0 };
    let h = room.height();
    let (mut solid, mut faded) = (Vec::new(), Vec::new());
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if len < 1e-6 {
            continue;
        }
        let along = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let inward = [-along[1] * sign, along[0] * sign];
        let between = is_cut_away(a, inward, eye);
        let mut slab = Slab { a, along, inward, between, solid: &mut solid, faded: &mut faded };
        let holes = holes(room, i, len, h);
        for r in pieces(len, h, &holes) {
            slab.face(r, r[3] >= h);
        }
        for k in &holes {
            slab.reveals(k, len, h);
        }
    }
    (solid, faded)
}

/// Where an opening's mesh (`catalog::standin::opening_mesh`: the unit box, x along the
/// wall, y up, z through it) stands: filling its hole, centred in the wall's thickness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub translation: [f32; 3],
    /// Radians about +y (the unit box's +x turned onto the wall's direction).
    pub yaw: f32,
    pub scale: [f32; 3],
}

impl Placement {
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(Vec3::from(self.scale), self.rotation(), Vec3::from(self.translation))
    }

    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_y(self.yaw)
    }
}

/// The placement of opening `o` on `floor` (`None` when its wall is not an edge of it). The
/// mesh's +x runs from the span's start to its end; a door hinged at the end is turned half a
/// turn, so its handle is always away from the hinge.
pub fn opening_placement(o: &Opening, floor: &[[f32; 2]]) -> Option<Placement> {
    let s = o.span(floor)?;
    let c = s.centre();
    let half_turn = if o.is_door() && o.hinge() == Hinge::End { std::f32::consts::PI } else { 0.0 };
    Some(Placement {
        translation: [c[0] - s.inward[0] * WALL_THICKNESS / 2.0, o.sill + o.height / 2.0, c[1] - s.inward[1] * WALL_THICKNESS / 2.0],
        // Rotating +x by the yaw gives (cos, 0, −sin): the wall's direction.
        yaw: (-s.along[1]).atan2(s.along[0]) + half_turn,
        scale: [o.width, o.height, WALL_THICKNESS],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::RoomType;

    #[test]
    fn triangulates_an_l_shaped_room() {
        let poly = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [2.0, 2.0], [2.0, 4.0], [0.0, 4.0]];
        let tris = triangulate(&poly);
        assert_eq!(tris.len(), 4);
        let area: f32 = tris.iter().map(|t| {
            let (a, b, c) = (poly[t[0]], poly[t[1]], poly[t[2]]);
            ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) / 2.0
        }).sum();
        assert!((area - 12.0).abs() < 1e-4);
    }

    #[test]
    fn the_wall_facing_the_eye_is_faded() {
        let room = Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0);
        // Eye in front of the room (+z): the front wall is between eye and room.
        let (solid, faded) = wall_vertices(&room, Vec3::new(0.0, 3.0, 8.0));
        assert!(!faded.is_empty());
        assert!(faded.iter().all(|v| (v.position[2] - 2.0).abs() < WALL_THICKNESS + 1e-4));
        assert!(solid.iter().any(|v| v.position[2] < -1.9 && v.position[1] > 2.7));
        // From straight above the centre, nothing is cut.
        let (_, faded) = wall_vertices(&room, Vec3::new(0.0, 10.0, 0.0));
        assert!(faded.is_empty());
    }
    /// A 4 × 4 m room with `openings`; wall 0 runs along z = −2 from x = −2 to x = 2.
    fn room_with(openings: Vec<Opening>) -> Room {
        Room { openings, ..Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0) }
    }

    fn opening(kind: crate::scene::OpeningKind, offset: f32, width: f32, height: f32, sill: f32) -> Opening {
        Opening { id: kind.name().into(), kind, wall: 0, offset, width, height, sill, swing: None, hinge: None }
    }

    /// Whether the segment `p → q` crosses any of the triangles (Möller–Trumbore).
    fn crosses(tris: &[Vertex], p: Vec3, q: Vec3) -> bool {
        let d = q - p;
        tris.chunks_exact(3).any(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(t[k].position));
            let (e1, e2) = (b - a, c - a);
            let h = d.cross(e2);
            let det = e1.dot(h);
            if det.abs() < 1e-9 {
                return false;
            }
            let s = p - a;
            let u = s.dot(h) / det;
            let qv = s.cross(e1);
            let v = d.dot(qv) / det;
            let t = e2.dot(qv) / det;
            (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && (0.0..=1.0).contains(&t)
        })
    }

    /// Through wall 0 at `x`, `y`: from inside the room to beyond the wall's outer face.
    fn through(all: &[Vertex], x: f32, y: f32) -> bool {
        crosses(all, Vec3::new(x, y, -1.9), Vec3::new(x, y, -2.0 - WALL_THICKNESS - 0.1))
    }

    fn all(room: &Room, eye: Vec3) -> Vec<Vertex> {
        let (solid, faded) = wall_vertices(room, eye);
        [solid, faded].concat()
    }

    #[test]
    fn a_door_is_a_hole_through_the_wall_with_closed_reveals() {
        let room = room_with(vec![opening(crate::scene::OpeningKind::Door, 1.0, 0.9, 2.05, 0.0)]);
        // The door spans x = −1.45 … −0.55 on wall 0, up to 2.05 m.
        let tris = all(&room, Vec3::new(0.0, 10.0, 0.0));
        assert!(!through(&tris, -1.0, 1.0), "the middle of the door's hole is open");
        assert!(!through(&tris, -1.0, 0.05), "a door has no wall under it");
        assert!(through(&tris, -1.0, 2.4), "the wall above the door stands");
        assert!(through(&tris, 0.5, 1.0) && through(&tris, -1.8, 1.0), "the wall beside the door stands");
        // Inside the thickness, the jambs and the head close the hole.
        let mid = -2.0 - WALL_THICKNESS / 2.0;
        assert!(crosses(&tris, Vec3::new(-1.0, 1.0, mid), Vec3::new(-0.5, 1.0, mid)), "no jamb at the door's end");
        assert!(crosses(&tris, Vec3::new(-1.0, 1.0, mid), Vec3::new(-1.5, 1.0, mid)), "no jamb at the door's start");
        assert!(crosses(&tris, Vec3::new(-1.0, 1.0, mid), Vec3::new(-1.0, 2.1, mid)), "no head over the door");
        // Without the door, the same ray is stopped.
        assert!(through(&all(&room_with(Vec::new()), Vec3::new(0.0, 10.0, 0.0)), -1.0, 1.0));
    }

    #[test]
    fn a_window_keeps_the_wall_below_its_sill_and_above_its_head() {
        let room = room_with(vec![opening(crate::scene::OpeningKind::Window, 2.0, 1.2, 1.2, 0.9)]);
        let tris = all(&room, Vec3::new(0.0, 10.0, 0.0));
        assert!(!through(&tris, 0.0, 1.5), "the window's middle is open");
        assert!(through(&tris, 0.0, 0.45), "the wall below the sill stands");
        assert!(through(&tris, 0.0, 2.5), "the wall above the head stands");
        let mid = -2.0 - WALL_THICKNESS / 2.0;
        assert!(crosses(&tris, Vec3::new(0.0, 1.5, mid), Vec3::new(0.0, 0.8, mid)), "no sill");
    }

    #[test]
    fn a_cut_away_wall_keeps_its_hole_and_its_solid_skirting() {
        let room = room_with(vec![opening(crate::scene::OpeningKind::Window, 2.0, 1.2, 1.2, 0.9)]);
        // Eye behind wall 0 (−z): that wall is cut away.
        let (solid, faded) = wall_vertices(&room, Vec3::new(0.0, 3.0, -8.0));
        let tris = [solid.clone(), faded.clone()].concat();
        assert!(!through(&tris, 0.0, 1.5), "the cut-away window is still a hole");
        assert!(through(&faded, 0.0, 0.45) && !through(&solid, 0.0, 0.45), "the wall under the sill is faded");
        assert!(through(&solid, 0.0, 0.05), "the skirting under the window stays solid");
        assert!(faded.iter().all(|v| (v.position[2] + 2.0).abs() < WALL_THICKNESS + 1e-4), "only wall 0 is faded");
    }
}
