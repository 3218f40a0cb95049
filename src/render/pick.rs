//! Ray picking: rays against an object's oriented box and against its mesh (in the mesh's unit
//! box, so non-uniform scaling is exact), and the floor-plane intersection used for dragging.

use glam::{Mat4, Quat, Vec3};

use crate::catalog::Mesh;
use crate::scene::{Object, Scene};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// `T(position) · R_y(yaw) · S(size)`: maps the unit box `[-0.5, 0.5]³` onto the object's box.
pub fn object_matrix(o: &Object) -> Mat4 {
    Mat4::from_scale_rotation_translation(Vec3::from(o.size), Quat::from_rotation_y(o.yaw.to_radians()), Vec3::from(o.position))
}

/// Distance along the ray to the unit box `[-0.5, 0.5]³` (slab test), for a ray in that space.
fn ray_unit_box(origin: Vec3, dir: Vec3) -> Option<f32> {
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for k in 0..3 {
        let (o, d) = (origin[k], dir[k]);
        if d.abs() < 1e-12 {
            if !(-0.5..=0.5).contains(&o) {
                return None;
            }
            continue;
        }
        let (mut a, mut b) = ((-0.5 - o) / d, (0.5 - o) / d);
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        t0 = t0.max(a);
        t1 = t1.min(b);
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}

/// The ray in an object's unit-box space. Its direction is not renormalised, so a parameter t
/// there is the same world distance t.
fn to_unit(ray: &Ray, o: &Object) -> (Vec3, Vec3) {
    let inv = object_matrix(o).inverse();
    (inv.transform_point3(ray.origin), inv.transform_vector3(ray.dir))
}

/// World distance to the object's box, if hit (0 when the origin is inside).
pub fn ray_box(ray: &Ray, o: &Object) -> Option<f32> {
    if o.size.iter().any(|&s| s <= 0.0) {
        return None;
    }
    let (ro, rd) = to_unit(ray, o);
    ray_unit_box(ro, rd)
}

/// World distance to the nearest triangle of `mesh` (a unit-box mesh) placed as `o`.
pub fn ray_mesh(ray: &Ray, o: &Object, mesh: &Mesh) -> Option<f32> {
    let (ro, rd) = to_unit(ray, o);
    ray_unit_box(ro, rd)?;
    let mut best: Option<f32> = None;
    for t in mesh.indices.chunks_exact(3) {
        let p = |i: u32| Vec3::from(mesh.vertices[i as usize].position);
        if let Some(d) = ray_triangle(ro, rd, p(t[0]), p(t[1]), p(t[2]))
            && best.is_none_or(|b| d < b)
        {
            best = Some(d);
        }
    }
    best
}

/// Möller–Trumbore, two-sided.
pub fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 1e-6).then_some(t)
}

/// What a click hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub index: usize,
    pub distance: f32,
    pub point: Vec3,
    /// Whether the mesh itself was hit (else only its box).
    pub on_mesh: bool,
}

/// The object under the ray: the nearest mesh hit; if the ray touches no mesh, the nearest
/// box (thin lamps and chair legs stay clickable).
pub fn pick(scene: &Scene, ray: &Ray, mesh_of: &dyn Fn(&Object) -> Option<std::sync::Arc<Mesh>>) -> Option<Hit> {
    let mut best_mesh: Option<Hit> = None;
    let mut best_box: Option<Hit> = None;
    for (i, o) in scene.objects.iter().enumerate() {
        let Some(tb) = ray_box(ray, o) else { continue };
        if best_box.is_none_or(|b| tb < b.distance) {
            best_box = Some(Hit { index: i, distance: tb, point: ray.at(tb), on_mesh: false });
        }
        if let Some(mesh) = mesh_of(o)
            && let Some(tm) = ray_mesh(ray, o, &mesh)
            && best_mesh.is_none_or(|b| tm < b.distance)
        {
            best_mesh = Some(Hit { index: i, distance: tm, point: ray.at(tm), on_mesh: true });
        }
    }
    best_mesh.or(best_box)
}

/// Where the ray meets the horizontal plane at height `y` (in front of the origin).
pub fn ray_plane_y(ray: &Ray, y: f32) -> Option<Vec3> {
    if ray.dir.y.abs() < 1e-9 {
        return None;
    }
    let t = (y - ray.origin.y) / ray.dir.y;
    (t > 0.0).then(|| ray.at(t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::standin::standin;
    use crate::scene::Category;

    fn obj(id: &str, pos: [f32; 3], size: [f32; 3], yaw: f32) -> Object {
        Object { id: id.into(), category: Category::Cabinet, description: String::new(), asset: None, position: pos, size, yaw }
    }

    #[test]
    fn box_hit_respects_yaw() {
        // A long thin box along local x, turned 90°: it now runs along z.
        let o = obj("a", [0.0, 0.5, 0.0], [4.0, 1.0, 0.2], 90.0);
        let down = |x: f32, z: f32| Ray { origin: Vec3::new(x, 10.0, z), dir: Vec3::NEG_Y };
        assert!((ray_box(&down(0.0, 1.5), &o).unwrap() - 9.0).abs() < 1e-4);
        assert!(ray_box(&down(1.5, 0.0), &o).is_none());
    }

    #[test]
    fn mesh_hit_misses_the_empty_part_of_a_chair_box() {
        let chair = Object { category: Category::Chair, ..obj("c", [0.0, 0.45, 0.0], [0.5, 0.9, 0.5], 0.0) };
        let mesh = standin(Category::Chair);
        // Through the seat from above: hits the seat top at y = 0.9·0.53 ≈ 0.477.
        let r = Ray { origin: Vec3::new(0.0, 5.0, 0.05), dir: Vec3::NEG_Y };
        let t = ray_mesh(&r, &chair, &mesh).unwrap();
        assert!((r.at(t).y - 0.9 * 0.53).abs() < 0.01, "{}", r.at(t).y);
        // Horizontally under the seat between the legs: the box is hit, the mesh is not.
        let r = Ray { origin: Vec3::new(-5.0, 0.2, 0.0), dir: Vec3::X };
        assert!(ray_box(&r, &chair).is_some());
        assert!(ray_mesh(&r, &chair, &mesh).is_none());
    }
}
