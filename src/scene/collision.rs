//! Collision and containment (docs/FORMATS.md, "Collisions"): boxes turn only about y, so two objects collide iff
//! their yaw-rotated footprints overlap (separating axis theorem) and their height intervals
//! overlap. Touching is not colliding: overlaps up to `EPS` are ignored.

use super::{Object, Room, Scene};

/// Tolerance in metres: contact, rounding and furniture flush against a wall are not faults.
pub const EPS: f32 = 1e-3;

/// Shoelace signed area of an `[x, z]` polygon (positive for the floor's winding).
pub fn signed_area(p: &[[f32; 2]]) -> f32 {
    let n = p.len();
    (0..n).map(|i| cross(p[i], p[(i + 1) % n])).sum::<f32>() / 2.0
}

fn cross(a: [f32; 2], b: [f32; 2]) -> f32 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub(a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f32; 2], b: [f32; 2]) -> f32 {
    a[0] * b[0] + a[1] * b[1]
}

/// How far two convex polygons overlap along their least-overlapping edge normal; ≤ 0 means
/// separated (a separating axis exists).
pub fn polygon_overlap_depth(a: &[[f32; 2]], b: &[[f32; 2]]) -> f32 {
    let mut depth = f32::INFINITY;
    for poly in [a, b] {
        let n = poly.len();
        for i in 0..n {
            let e = sub(poly[(i + 1) % n], poly[i]);
            let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
            if len <= f32::EPSILON {
                continue;
            }
            let axis = [-e[1] / len, e[0] / len];
            let (amin, amax) = project(a, axis);
            let (bmin, bmax) = project(b, axis);
            depth = depth.min(amax.min(bmax) - amin.max(bmin));
        }
    }
    depth
}

fn project(p: &[[f32; 2]], axis: [f32; 2]) -> (f32, f32) {
    p.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), q| {
        let d = dot(*q, axis);
        (lo.min(d), hi.max(d))
    })
}

/// Whether the footprints of `a` and `b` overlap by more than `EPS`.
pub fn footprints_overlap(a: &Object, b: &Object) -> bool {
    polygon_overlap_depth(&a.footprint(), &b.footprint()) > EPS
}

/// Whether the height intervals of `a` and `b` overlap by more than `EPS`.
pub fn heights_overlap(a: &Object, b: &Object) -> bool {
    a.top().min(b.top()) - a.bottom().max(b.bottom()) > EPS
}

/// Whether two objects' boxes intersect.
pub fn collides(a: &Object, b: &Object) -> bool {
    heights_overlap(a, b) && footprints_overlap(a, b)
}

/// All colliding index pairs `(i, j)`, `i < j`.
pub fn collisions(scene: &Scene) -> Vec<(usize, usize)> {
    let o = &scene.objects;
    let mut out = Vec::new();
    for i in 0..o.len() {
        for j in i + 1..o.len() {
            if collides(&o[i], &o[j]) {
                out.push((i, j));
            }
        }
    }
    out
}

/// Indices of objects that collide with `scene.objects[i]`.
pub fn colliders_of(scene: &Scene, i: usize) -> Vec<usize> {
    let o = &scene.objects;
    (0..o.len()).filter(|&j| j != i && collides(&o[i], &o[j])).collect()
}

/// Whether a point lies inside the polygon or within `EPS` of its boundary.
pub fn point_in_polygon(p: [f32; 2], poly: &[[f32; 2]]) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if segment_distance(p, a, b) <= EPS {
            return true;
        }
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the segment `a`–`b`.
pub fn segment_distance(p: [f32; 2], a: [f32; 2], b: [f32; 2]) -> f32 {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 { (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
    let d = sub(p, q);
    dot(d, d).sqrt()
}

/// The gap between two convex outlines (0 when they overlap); an outline of two points is a
/// segment (a stretch of wall).
pub fn polygon_distance(a: &[[f32; 2]], b: &[[f32; 2]]) -> f32 {
    if a.len() > 2 && b.len() > 2 && polygon_overlap_depth(a, b) > 0.0 {
        return 0.0;
    }
    let edges = |p: &[[f32; 2]]| -> Vec<([f32; 2], [f32; 2])> {
        if p.len() == 2 { vec![(p[0], p[1])] } else { (0..p.len()).map(|i| (p[i], p[(i + 1) % p.len()])).collect() }
    };
    let one_way = |from: &[[f32; 2]], to: &[[f32; 2]]| {
        let e = edges(to);
        from.iter().flat_map(|&p| e.iter().map(move |&(s, t)| segment_distance(p, s, t))).fold(f32::INFINITY, f32::min)
    };
    one_way(a, b).min(one_way(b, a))
}

/// Whether segments `ab` and `cd` cross properly (each strictly separates the other's ends).
fn segments_cross(a: [f32; 2], b: [f32; 2], c: [f32; 2], d: [f32; 2]) -> bool {
    let d1 = cross(sub(b, a), sub(c, a));
    let d2 = cross(sub(b, a), sub(d, a));
    let d3 = cross(sub(d, c), sub(a, c));
    let d4 = cross(sub(d, c), sub(b, c));
    let tol = 1e-9;
    ((d1 > tol && d2 < -tol) || (d1 < -tol && d2 > tol)) && ((d3 > tol && d4 < -tol) || (d3 < -tol && d4 > tol))
}

fn segments_touch(a: [f32; 2], b: [f32; 2], c: [f32; 2], d: [f32; 2]) -> bool {
    segments_cross(a, b, c, d)
        || segment_distance(c, a, b) <= 1e-6
        || segment_distance(d, a, b) <= 1e-6
        || segment_distance(a, c, d) <= 1e-6
        || segment_distance(b, c, d) <= 1e-6
}

/// The first pair of non-adjacent edges `(i, j)` that touch or cross, if the polygon is not simple.
pub fn first_self_intersection(poly: &[[f32; 2]]) -> Option<(usize, usize)> {
    let n = poly.len();
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (a, b, c, d) = (poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n]);
            if adjacent {
                // Adjacent edges share one point; they must not fold back onto each other.
                let (shared, p, q) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let (u, v) = (sub(p, shared), sub(q, shared));
                if cross(u, v).abs() <= 1e-9 && dot(u, v) > 0.0 {
                    return Some((i, j));
                }
                continue;
            }
            if segments_touch(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Whether the object stands within the room: its footprint inside the floor polygon (touching
/// a wall allowed) and its box between the floor and the ceiling.
pub fn inside_room(room: &Room, o: &Object) -> bool {
    if o.bottom() < -EPS || o.top() > room.height() + EPS {
        return false;
    }
    let poly = room.floor_polygon();
    let fp = o.footprint();
    if !fp.iter().all(|&c| point_in_polygon(c, &poly)) {
        return false;
    }
    // For a non-convex floor, a wall corner can poke into the footprint with all corners outside it.
    let inner = shrink(&fp, EPS);
    !poly.iter().any(|&v| convex_contains(&inner, v))
}

/// The object moved by the smallest shift that brings its box inside the room (floor to
/// ceiling, and its footprint within the floor's bounding rectangle), when that shift lands it
/// inside the room and is at most `max_shift` metres; `None` when it is already inside or no
/// such shift works (e.g. it is larger than the room, or an L-shaped floor is in the way).
pub fn nudged_inside(room: &Room, o: &Object, max_shift: f32) -> Option<Object> {
    if inside_room(room, o) {
        return None;
    }
    let poly = room.floor_polygon();
    let fp = o.footprint();
    let span = |pts: &mut dyn Iterator<Item = f32>| pts.fold((f32::MAX, f32::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let fix = |(lo, hi): (f32, f32), (rlo, rhi): (f32, f32)| -> f32 {
        // Just inside, not on the wall: the containment test allows touching within EPS.
        let m = EPS / 2.0;
        if lo < rlo { rlo + m - lo } else if hi > rhi { rhi - m - hi } else { 0.0 }
    };
    let dx = fix(span(&mut fp.iter().map(|p| p[0])), span(&mut poly.iter().map(|p| p[0])));
    let dz = fix(span(&mut fp.iter().map(|p| p[1])), span(&mut poly.iter().map(|p| p[1])));
    let dy = fix((o.bottom(), o.top()), (0.0, room.height()));
    if (dx * dx + dy * dy + dz * dz).sqrt() > max_shift {
        return None;
    }
    let mut moved = o.clone();
    moved.position = [o.position[0] + dx, o.position[1] + dy, o.position[2] + dz];
    inside_room(room, &moved).then_some(moved)
}

/// Object `i` of the scene moved by the smallest horizontal shift (2 cm rings over 8
/// directions after `nudged_inside`, at most `max_shift` in all) that leaves it inside the
/// room and clear of every other object; `None` when it is fine already or no such shift
/// exists.
pub fn settled(scene: &Scene, i: usize, max_shift: f32) -> Option<Object> {
    let o = scene.objects.get(i)?;
    let clear = |c: &Object| inside_room(&scene.room, c) && (0..scene.objects.len()).all(|j| j == i || !collides(c, &scene.objects[j]));
    if clear(o) {
        return None;
    }
    let base = nudged_inside(&scene.room, o, max_shift).unwrap_or_else(|| o.clone());
    if clear(&base) {
        return Some(base);
    }
    const STEP: f32 = 0.02;
    let rings = (max_shift / STEP).floor() as usize;
    (1..=rings).find_map(|k| {
        let r = k as f32 * STEP;
        (0..8).find_map(|d| {
            let a = d as f32 * std::f32::consts::FRAC_PI_4;
            let mut c = base.clone();
            c.position[0] += r * a.cos();
            c.position[2] += r * a.sin();
            let moved = ((c.position[0] - o.position[0]).powi(2) + (c.position[2] - o.position[2]).powi(2)).sqrt();
            (moved <= max_shift && clear(&c)).then_some(c)
        })
    })
}

fn shrink(fp: &[[f32; 2]; 4], by: f32) -> [[f32; 2]; 4] {
    let c = [(fp[0][0] + fp[2][0]) / 2.0, (fp[0][1] + fp[2][1]) / 2.0];
    fp.map(|p| {
        let d = sub(p, c);
        let len = dot(d, d).sqrt().max(f32::EPSILON);
        let k = ((len - by) / len).max(0.0);
        [c[0] + d[0] * k, c[1] + d[1] * k]
    })
}

fn convex_contains(poly: &[[f32; 2]; 4], p: [f32; 2]) -> bool {
    (0..4).all(|i| cross(sub(poly[(i + 1) % 4], poly[i]), sub(p, poly[i])) > 0.0)
}

/// Indices of objects not inside the room.
pub fn out_of_room(scene: &Scene) -> Vec<usize> {
    (0..scene.objects.len()).filter(|&i| !inside_room(&scene.room, &scene.objects[i])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Category, RoomType};

    fn boxy(x: f32, y: f32, z: f32, size: [f32; 3], yaw: f32) -> Object {
        Object {
            id: "o".into(),
            category: Category::Cabinet,
            description: String::new(),
            asset: None,
            position: [x, y, z],
            size,
            yaw,
        }
    }

    const UNIT: [f32; 3] = [1.0, 1.0, 1.0];

    #[test]
    fn nudging_brings_a_poking_object_inside_by_the_smallest_shift() {
        let room = Room { room_type: RoomType::Bedroom, size: [4.0, 2.8, 3.0], floor: None, openings: Vec::new() };
        // 1 m cube 5 cm through the +x wall, turned 10°.
        let o = boxy(1.55, 0.5, 0.0, UNIT, 10.0);
        assert!(!inside_room(&room, &o));
        let n = nudged_inside(&room, &o, 0.3).expect("a small shift fixes it");
        assert!(inside_room(&room, &n));
        let half = 0.5 * (10f32.to_radians().cos() + 10f32.to_radians().sin());
        assert!((n.position[0] - (2.0 - half)).abs() < 2e-3, "{:?}", n.position);
        assert_eq!((n.position[1], n.position[2], n.yaw), (0.5, 0.0, 10.0));
        assert!(nudged_inside(&room, &n, 0.3).is_none(), "inside already");
        assert!(nudged_inside(&room, &boxy(2.9, 0.5, 0.0, UNIT, 0.0), 0.3).is_none(), "too far out");
        assert!(nudged_inside(&room, &boxy(0.0, 0.5, 0.0, [4.5, 1.0, 1.0], 0.0), 1.0).is_none(), "wider than the room");
    }

    #[test]
    fn settling_clears_a_small_overlap_with_the_smallest_shift() {
        let room = Room { room_type: RoomType::Bedroom, size: [4.0, 2.8, 3.0], floor: None, openings: Vec::new() };
        let mut a = boxy(0.0, 0.5, 0.0, UNIT, 0.0);
        a.id = "a".into();
        let b = boxy(0.9, 0.5, 0.0, UNIT, 0.0); // 10 cm into `a` along x
        let scene = Scene { room, objects: vec![a, b] };
        let s = settled(&scene, 1, 0.25).expect("a 10 cm shift clears it");
        assert!(s.position[0] >= 1.0 - 1e-4 && s.position[0] <= 1.0 + 0.02 + 1e-4, "{:?}", s.position);
        assert_eq!(s.position[2], 0.0, "straight out along +x, the shortest way");
        let mut fine = scene.clone();
        fine.objects[1] = s;
        assert!(settled(&fine, 1, 0.25).is_none(), "nothing to do");
        assert!(settled(&scene, 1, 0.05).is_none(), "the overlap is larger than the allowed shift");
    }

    #[test]
    fn axis_aligned_touching_is_not_colliding() {
        let a = boxy(0.0, 0.5, 0.0, UNIT, 0.0);
        assert!(!collides(&a, &boxy(1.0, 0.5, 0.0, UNIT, 0.0)));
        assert!(collides(&a, &boxy(0.9, 0.5, 0.0, UNIT, 0.0)));
        assert!(!collides(&a, &boxy(0.0, 0.5, 1.0005, UNIT, 0.0)));
    }

    #[test]
    fn rotated_corner_against_face() {
        // A unit square turned 45° reaches √2/2 ≈ 0.7071 from its centre along x.
        let a = boxy(0.0, 0.5, 0.0, UNIT, 0.0);
        let reach = 0.5 + std::f32::consts::FRAC_1_SQRT_2;
        assert!(!collides(&a, &boxy(reach + 0.0005, 0.5, 0.0, UNIT, 45.0)));
        assert!(collides(&a, &boxy(reach - 0.05, 0.5, 0.0, UNIT, 45.0)));
    }

    #[test]
    fn rotated_faces_touching_where_bounding_boxes_overlap() {
        // Two squares turned 45°, one unit apart along their shared face normal (1, 1)/√2: they
        // touch, though their axis-aligned bounding boxes overlap by a lot.
        let d = std::f32::consts::FRAC_1_SQRT_2;
        let a = boxy(0.0, 0.5, 0.0, UNIT, 45.0);
        assert!(!collides(&a, &boxy(d * 1.0005, 0.5, d * 1.0005, UNIT, 45.0)));
        assert!(collides(&a, &boxy(d * 0.95, 0.5, d * 0.95, UNIT, 45.0)));
        assert!(polygon_overlap_depth(&a.footprint(), &boxy(d, 0.5, d, UNIT, 45.0).footprint()).abs() < 1e-4);
    }

    #[test]
    fn nested_and_stacked() {
        let big = boxy(0.0, 1.0, 0.0, [2.0, 2.0, 2.0], 30.0);
        assert!(collides(&big, &boxy(0.1, 0.5, 0.1, [0.2, 0.2, 0.2], 0.0)));
        assert!(collides(&boxy(0.1, 0.5, 0.1, [0.2, 0.2, 0.2], 0.0), &big));
        // Resting on top (bottom = top) is contact, sinking 5 cm is a collision.
        let low = boxy(0.0, 0.25, 0.0, [0.6, 0.5, 0.6], 0.0);
        assert!(!collides(&low, &boxy(0.0, 0.65, 0.0, [0.3, 0.3, 0.3], 10.0)));
        assert!(collides(&low, &boxy(0.0, 0.60, 0.0, [0.3, 0.3, 0.3], 10.0)));
        // A lamp over a bed: footprints overlap, heights do not.
        let bed = boxy(0.0, 0.55, 0.0, [1.9, 1.1, 2.1], 0.0);
        let lamp = boxy(0.0, 2.55, 0.0, [0.6, 0.5, 0.6], 0.0);
        assert!(footprints_overlap(&bed, &lamp) && !heights_overlap(&bed, &lamp));
        assert!(!collides(&bed, &lamp));
    }

    #[test]
    fn inside_rectangular_room() {
        let room = Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 3.0);
        assert!(inside_room(&room, &boxy(-1.5, 0.5, 0.0, UNIT, 0.0))); // flush with the left wall
        assert!(!inside_room(&room, &boxy(-1.55, 0.5, 0.0, UNIT, 0.0)));
        assert!(!inside_room(&room, &boxy(-1.5, 0.5, 0.0, UNIT, 45.0))); // corner pokes out
        assert!(!inside_room(&room, &boxy(0.0, 2.5, 0.0, UNIT, 0.0))); // through the ceiling
        assert!(inside_room(&room, &boxy(0.0, 2.3, 0.0, UNIT, 0.0))); // touching the ceiling
        assert!(!inside_room(&room, &boxy(0.0, 0.4, 0.0, UNIT, 0.0))); // below the floor
    }

    #[test]
    fn inside_l_shaped_room() {
        // An L: the square (2..4, 2..4) is cut away; (2, 2) is the reflex corner.
        let floor = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [2.0, 2.0], [2.0, 4.0], [0.0, 4.0]];
        assert!(signed_area(&floor) > 0.0);
        assert_eq!(first_self_intersection(&floor), None);
        let room = Room { room_type: RoomType::LivingRoom, size: [4.0, 2.8, 4.0], floor: Some(floor), openings: Vec::new() };
        assert!(inside_room(&room, &boxy(1.0, 0.5, 1.0, UNIT, 0.0)));
        assert!(!inside_room(&room, &boxy(3.0, 0.5, 3.0, UNIT, 0.0))); // in the cut-away square
        // A long thin diagonal plank with all four corners on the floor but spanning the reflex
        // corner: the wall corner pokes into it.
        let plank = boxy(2.05, 0.5, 2.05, [0.2, 1.0, 4.0], -45.0);
        assert!(plank.footprint().iter().all(|&c| point_in_polygon(c, &room.floor_polygon())));
        assert!(!inside_room(&room, &plank));
    }

    #[test]
    fn polygon_checks() {
        let bowtie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(first_self_intersection(&bowtie).is_some());
        let clockwise = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        assert!(signed_area(&clockwise) < 0.0);
        let spike = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(first_self_intersection(&spike).is_some());
    }

    #[test]
    fn scene_lists() {
        let mut s = Scene::new(Room::rectangle(RoomType::Bedroom, 4.0, 2.8, 4.0));
        s.objects.push(boxy(0.0, 0.5, 0.0, UNIT, 0.0));
        s.objects.push(boxy(0.5, 0.5, 0.0, UNIT, 0.0));
        s.objects.push(boxy(1.8, 0.5, 1.8, UNIT, 0.0));
        assert_eq!(collisions(&s), vec![(0, 1)]);
        assert_eq!(colliders_of(&s, 1), vec![0]);
        assert_eq!(out_of_room(&s), vec![2]);
    }
}
