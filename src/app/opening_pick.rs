//! Doors and windows under the pointer, and where a drag along a wall is. Each opening is
//! picked as a box across its wall's whole thickness (`crate::scene::shell::WALL_THICKNESS`),
//! a little proud of both faces, so a click on the hole, its leaf or its frame selects it
//! from inside the room or through a faded wall.

use crate::render::pick::{Ray, ray_box};
use crate::scene::shell::WALL_THICKNESS;
use crate::scene::{Object, Opening, Scene};

/// How far the pick box stands out of each face of the wall (m).
const PROUD: f32 = 0.03;

/// The box a click on opening `o` must hit (`None` if its wall is not a floor edge).
pub fn pick_box(o: &Opening, floor: &[[f32; 2]]) -> Option<Object> {
    let mut b = o.reference_box(floor)?;
    let s = o.span(floor)?;
    let c = s.centre();
    // From PROUD inside the room to PROUD outside the wall's outer face.
    let depth = WALL_THICKNESS + 2.0 * PROUD;
    let into = PROUD - depth / 2.0;
    b.position[0] = c[0] + s.inward[0] * into;
    b.position[2] = c[1] + s.inward[1] * into;
    b.size[2] = depth;
    Some(b)
}

/// The nearest opening the ray hits: its index in `room.openings` and the distance.
pub fn pick(scene: &Scene, ray: &Ray) -> Option<(usize, f32)> {
    let floor = scene.room.floor_polygon();
    scene
        .room
        .openings
        .iter()
        .enumerate()
        .filter_map(|(k, o)| pick_box(o, &floor).and_then(|b| ray_box(ray, &b)).map(|t| (k, t)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Where the ray meets the vertical plane of floor edge `wall`: metres along the wall from
/// its start (the opening's offset at that point).
pub fn along_wall(floor: &[[f32; 2]], wall: usize, ray: &Ray) -> Option<f32> {
    let n = floor.len();
    if wall >= n {
        return None;
    }
    let (a, b) = (floor[wall], floor[(wall + 1) % n]);
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    if len <= f32::EPSILON {
        return None;
    }
    let u = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
    let normal = [-u[1], u[0]];
    let towards = ray.dir.x * normal[0] + ray.dir.z * normal[1];
    if towards.abs() < 1e-6 {
        return None;
    }
    let t = ((a[0] - ray.origin.x) * normal[0] + (a[1] - ray.origin.z) * normal[1]) / towards;
    let p = (t > 0.0).then(|| ray.at(t))?;
    Some((p.x - a[0]) * u[0] + (p.z - a[1]) * u[1])
}

/// The four corners of opening `o` on its wall's inner face (for drawing its outline).
pub fn outline(o: &Opening, floor: &[[f32; 2]]) -> Option<[[f32; 3]; 4]> {
    let s = o.span(floor)?;
    let (lo, hi) = (o.sill, o.top());
    Some([[s.start[0], lo, s.start[1]], [s.end[0], lo, s.end[1]], [s.end[0], hi, s.end[1]], [s.start[0], hi, s.start[1]]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn bedroom() -> Scene {
        crate::scene::from_json_str(include_str!("../../assets/scenes/bedroom.room.json")).unwrap()
    }

    #[test]
    fn a_ray_into_the_door_picks_it_and_one_beside_it_does_not() {
        // door-1: wall 3 is x = −2.2 from z = 1.8 to z = −1.8; the door spans z −1.3 … −0.5.
        let s = bedroom();
        let toward = |z: f32| Ray { origin: Vec3::new(0.0, 1.0, z), dir: Vec3::NEG_X };
        let (k, t) = pick(&s, &toward(-0.9)).unwrap();
        assert_eq!(s.room.openings[k].id, "door-1");
        assert!((t - (2.2 - PROUD)).abs() < 1e-4, "{t}");
        assert!(pick(&s, &toward(0.0)).is_none());
        // From outside, through the wall: hit on its outer face.
        let from_outside = Ray { origin: Vec3::new(-5.0, 1.0, -0.9), dir: Vec3::X };
        let (_, t) = pick(&s, &from_outside).unwrap();
        assert!((t - (5.0 - 2.2 - WALL_THICKNESS - PROUD)).abs() < 1e-4, "{t}");
    }

    #[test]
    fn along_wall_is_the_offset_under_the_ray() {
        let s = bedroom();
        let floor = s.room.floor_polygon();
        let down = Ray { origin: Vec3::new(0.0, 1.0, -0.9), dir: Vec3::new(-1.0, -0.2, 0.0).normalize() };
        assert!((along_wall(&floor, 3, &down).unwrap() - 2.7).abs() < 1e-4);
        assert!(along_wall(&floor, 1, &down).is_none(), "wall 1 is behind the ray");
        assert!(along_wall(&floor, 9, &down).is_none());
    }
}
