//! Geometry the renderer draws besides furniture: the room's shell (from the core's
//! `scene::shell`), the outside ground, box edges.

use glam::Vec3;

pub use crate::scene::shell::{SKIRTING, WALL_THICKNESS, floor_vertices, triangulate, wall_vertices};
use crate::catalog::Vertex;
use crate::scene::shell::v;

/// A coloured line vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineVertex {
    pub position: [f32; 3],
    pub color: [f32; 4],
}

/// A large ground plane just under the floor (for the outside grid).
pub fn ground_vertices(half: f32) -> Vec<Vertex> {
    let y = -0.004;
    let q = [[-half, y, -half], [half, y, -half], [half, y, half], [-half, y, half]];
    [0, 2, 1, 0, 3, 2].iter().map(|&i| v(q[i], [0.0, 1.0, 0.0])).collect()
}

/// The 12 edges of an object's box (unit box mapped by `m`), as line-list vertices.
pub fn box_edges(m: &glam::Mat4, color: [f32; 4], out: &mut Vec<LineVertex>) {
    let c = |x: f32, y: f32, z: f32| m.transform_point3(Vec3::new(x, y, z)).to_array();
    let corners = [
        c(-0.5, -0.5, -0.5), c(0.5, -0.5, -0.5), c(0.5, -0.5, 0.5), c(-0.5, -0.5, 0.5),
        c(-0.5, 0.5, -0.5), c(0.5, 0.5, -0.5), c(0.5, 0.5, 0.5), c(-0.5, 0.5, 0.5),
    ];
    const E: [(usize, usize); 12] = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)];
    for (a, b) in E {
        out.push(LineVertex { position: corners[a], color });
        out.push(LineVertex { position: corners[b], color });
    }
}

/// An arrow on the floor from the box centre toward its front (+z local), so yaw reads at a glance.
pub fn front_arrow(m: &glam::Mat4, color: [f32; 4], out: &mut Vec<LineVertex>) {
    let c = |x: f32, z: f32| {
        let mut p = m.transform_point3(Vec3::new(x, -0.5, z));
        p.y += 0.01;
        p.to_array()
    };
    let seg = [(c(0.0, 0.0), c(0.0, 0.5)), (c(0.0, 0.5), c(-0.12, 0.36)), (c(0.0, 0.5), c(0.12, 0.36))];
    for (a, b) in seg {
        out.push(LineVertex { position: a, color });
        out.push(LineVertex { position: b, color });
    }
}

/// A flat band on the floor plane at height `y` from `a` to `b`, `half` metres each side of
/// the segment, as two triangles (triangle-list vertices).
pub fn band(a: [f32; 2], b: [f32; 2], half: f32, y: f32, color: [f32; 4], out: &mut Vec<LineVertex>) {
    let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dz);
    if len < 1e-6 {
        return;
    }
    let (nx, nz) = (-dz / len * half, dx / len * half);
    let q = [[a[0] - nx, y, a[1] - nz], [b[0] - nx, y, b[1] - nz], [b[0] + nx, y, b[1] + nz], [a[0] + nx, y, a[1] + nz]];
    out.extend([0, 1, 2, 0, 2, 3].map(|i| LineVertex { position: q[i], color }));
}

/// The axis-aligned rectangle `lo..hi` on the floor plane at height `y`, as two triangles.
pub fn floor_rect(lo: [f32; 2], hi: [f32; 2], y: f32, color: [f32; 4], out: &mut Vec<LineVertex>) {
    let q = [[lo[0], y, lo[1]], [hi[0], y, lo[1]], [hi[0], y, hi[1]], [lo[0], y, hi[1]]];
    out.extend([0, 1, 2, 0, 2, 3].map(|i| LineVertex { position: q[i], color }));
}
