//! An independent oracle for the edit tests: collisions, "inside the room" and the spatial
//! relations, written again from their definitions in docs/FORMATS.md ("Collisions",
//! "Relations") rather than taken from the code under test, so a test does not accept a result
//! because the editor's own filters chose it.

#![allow(dead_code)]

use editroom::scene::{Object, Scene};

const TOL: f32 = 1e-3;

/// The yaw-turned footprint's corners on x/z: the front (+z at yaw 0) turned by the yaw, the
/// width across it.
pub fn footprint(o: &Object) -> [[f32; 2]; 4] {
    let (s, c) = o.yaw.to_radians().sin_cos();
    let front = [s, c];
    let side = [c, -s];
    let (hw, hd) = (o.size[0] / 2.0, o.size[2] / 2.0);
    let p = [o.position[0], o.position[2]];
    let at = |a: f32, b: f32| [p[0] + side[0] * a + front[0] * b, p[1] + side[1] * a + front[1] * b];
    [at(-hw, -hd), at(hw, -hd), at(hw, hd), at(-hw, hd)]
}

/// The separating-axis overlap depth of two convex quads (≤ 0: apart or touching).
fn overlap_depth(a: &[[f32; 2]; 4], b: &[[f32; 2]; 4]) -> f32 {
    let mut depth = f32::MAX;
    for poly in [a, b] {
        for i in 0..4 {
            let (p, q) = (poly[i], poly[(i + 1) % 4]);
            let axis = [q[1] - p[1], p[0] - q[0]];
            let len = (axis[0] * axis[0] + axis[1] * axis[1]).sqrt();
            let proj = |v: &[f32; 2]| (v[0] * axis[0] + v[1] * axis[1]) / len;
            let (amin, amax) = a.iter().map(proj).fold((f32::MAX, f32::MIN), |(l, h), x| (l.min(x), h.max(x)));
            let (bmin, bmax) = b.iter().map(proj).fold((f32::MAX, f32::MIN), |(l, h), x| (l.min(x), h.max(x)));
            depth = depth.min(amax.min(bmax) - amin.max(bmin));
        }
    }
    depth
}

/// Footprints overlapping by more than 1 mm and height intervals by more than 1 mm.
pub fn collide(a: &Object, b: &Object) -> bool {
    let (ab, at) = (a.position[1] - a.size[1] / 2.0, a.position[1] + a.size[1] / 2.0);
    let (bb, bt) = (b.position[1] - b.size[1] / 2.0, b.position[1] + b.size[1] / 2.0);
    at.min(bt) - ab.max(bb) > TOL && overlap_depth(&footprint(a), &footprint(b)) > TOL
}

fn inside_polygon(p: [f32; 2], poly: &[[f32; 2]]) -> bool {
    let mut inside = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    inside
}

fn near_outline(p: [f32; 2], poly: &[[f32; 2]]) -> bool {
    (0..poly.len()).any(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let ab = [b[0] - a[0], b[1] - a[1]];
        let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1]).max(1e-12)).clamp(0.0, 1.0);
        let d = [p[0] - a[0] - t * ab[0], p[1] - a[1] - t * ab[1]];
        (d[0] * d[0] + d[1] * d[1]).sqrt() <= TOL
    })
}

/// Within the floor and below the wall height, every footprint corner in the floor polygon (or
/// within 1 mm of its outline) and no floor corner inside the footprint.
pub fn inside_room(scene: &Scene, o: &Object) -> bool {
    let floor = scene.room.floor_polygon();
    let corners = footprint(o);
    let (bottom, top) = (o.position[1] - o.size[1] / 2.0, o.position[1] + o.size[1] / 2.0);
    let poking = floor.iter().any(|c| inside_polygon(*c, &corners) && !near_outline(*c, &corners));
    bottom >= -TOL && top <= scene.room.height() + TOL && corners.iter().all(|c| inside_polygon(*c, &floor) || near_outline(*c, &floor)) && !poking
}

/// No collision with any other piece, and inside the room.
pub fn stands_free(scene: &Scene, o: &Object) -> bool {
    inside_room(scene, o) && scene.objects.iter().filter(|b| b.id != o.id).all(|b| !collide(o, b))
}

/// "a REL b" by the documented rule, as the relation's name ("closely left of"), or `None`.
pub fn relation(a: &Object, b: &Object) -> Option<&'static str> {
    let lamp = |o: &Object| matches!(o.category.name(), "ceiling_lamp" | "pendant_lamp");
    let over = |o: &Object, p: &Object| inside_polygon([p.position[0], p.position[2]], &footprint(o)) && !near_outline([p.position[0], p.position[2]], &footprint(o));
    if over(b, a) || over(a, b) {
        let (delta, h) = (a.position[1] - b.position[1], (a.size[1] + b.size[1]) / 2.0);
        if delta >= h || lamp(a) {
            return Some("above");
        }
        if -delta >= h || lamp(b) {
            return Some("below");
        }
    }
    let (dx, dz) = (a.position[0] - b.position[0], a.position[2] - b.position[2]);
    let dist = (dx * dx + dz * dz).sqrt();
    if dist > 3.0 {
        return None;
    }
    let theta = dz.atan2(dx).to_degrees();
    let side = if (-45.0..45.0).contains(&theta) {
        "right of"
    } else if (45.0..135.0).contains(&theta) {
        "in front of"
    } else if (-135.0..-45.0).contains(&theta) {
        "behind"
    } else {
        "left of"
    };
    Some(match (dist < 1.0, side) {
        (false, s) => s,
        (true, "right of") => "closely right of",
        (true, "in front of") => "closely in front of",
        (true, "behind") => "closely behind",
        (true, _) => "closely left of",
    })
}

/// The box a free numeric op must give, from the op table in docs/FORMATS.md: a translate
/// moves the centre by the distance along its room-frame direction (left −x, right +x, front
/// +z, back −z), a rotate adds the angle to the yaw, a scale multiplies all three extents and
/// keeps the bottom on the floor (or the top at the ceiling for a hung piece). `None` for the
/// other ops.
pub fn expected_box(scene: &Scene, op: &editroom::ops::EditOp) -> Option<Object> {
    use editroom::ops::{Direction, EditOp};
    let mut o = scene.get(op.target()?)?.clone();
    match op {
        EditOp::Translate { direction, distance, .. } => {
            let [dx, dz] = match direction {
                Direction::Left => [-1.0, 0.0],
                Direction::Right => [1.0, 0.0],
                Direction::Front => [0.0, 1.0],
                Direction::Back => [0.0, -1.0],
            };
            o.position[0] += dx * distance;
            o.position[2] += dz * distance;
        }
        EditOp::Rotate { angle, .. } => o.yaw += angle,
        EditOp::Scale { factor, .. } => {
            let (bottom, top) = (o.position[1] - o.size[1] / 2.0, o.position[1] + o.size[1] / 2.0);
            let hung = (top - scene.room.height()).abs() <= TOL && bottom > TOL;
            o.size = o.size.map(|s| s * factor);
            o.position[1] = if hung { top - o.size[1] / 2.0 } else { bottom + o.size[1] / 2.0 };
        }
        _ => return None,
    }
    Some(o)
}

/// Two boxes alike within the documented tolerance of a free numeric op: centre within 2 cm,
/// yaw within 2° (modulo a full turn), every extent within 2 %.
pub fn alike(a: &Object, b: &Object) -> bool {
    let centre = (0..3).map(|k| (a.position[k] - b.position[k]).powi(2)).sum::<f32>().sqrt();
    let yaw = (a.yaw - b.yaw).rem_euclid(360.0);
    let extents = (0..3).all(|k| (a.size[k] / b.size[k] - 1.0).abs() <= 0.02);
    centre <= 0.02 && yaw.min(360.0 - yaw) <= 2.0 && extents
}

/// The distance to the nearest spot where `o` (turned as it is) stands free in `scene`, searched
/// on a 2 cm grid in rings out to `reach` metres; `None` when there is none that near.
pub fn nearest_free_distance(scene: &Scene, o: &Object, reach: f32) -> Option<f32> {
    let step = 0.02;
    let rings = (reach / step).ceil() as i32;
    let mut best: Option<f32> = None;
    for r in 0..=rings {
        // A ring's cells are all at least `(r - 1) * step` away: past the best, stop.
        if best.is_some_and(|b| b < (r as f32 - 1.0) * step) {
            break;
        }
        for i in -r..=r {
            for j in -r..=r {
                if i.abs().max(j.abs()) != r {
                    continue;
                }
                let (dx, dz) = (i as f32 * step, j as f32 * step);
                let mut at = o.clone();
                at.position[0] += dx;
                at.position[2] += dz;
                let d = (dx * dx + dz * dz).sqrt();
                if best.is_none_or(|b| d < b) && stands_free(scene, &at) {
                    best = Some(d);
                }
            }
        }
    }
    best
}
