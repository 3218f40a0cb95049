//! CPU meshes: vertices, materials and textures the renderer uploads and the picker tests rays
//! against. Catalog meshes are normalised to the unit box `[-0.5, 0.5]³` centred at the origin,
//! y up, front toward +z, so an object's model matrix is `T(position) · R_y(yaw) · S(size)`.

use std::sync::Arc;

use super::limits::{ImportError, Limits};

/// One vertex as the GPU reads it; defined with the scene (the room shell is made of it too),
/// named here as before.
pub use crate::scene::vertex::Vertex;

/// A decoded RGBA8 texture. `key` is unique per image content source (for GPU caching).
#[derive(Debug, Clone, PartialEq)]
pub struct TextureImage {
    pub key: String,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl TextureImage {
    /// The mean colour (linear-ish average of sRGB bytes), used for flat and thumbnail looks.
    pub fn mean_color(&self) -> [f32; 4] {
        let mut acc = [0f64; 4];
        let n = (self.rgba.len() / 4).max(1) as f64;
        for px in self.rgba.chunks_exact(4) {
            for k in 0..4 {
                acc[k] += px[k] as f64;
            }
        }
        acc.map(|v| (v / n / 255.0) as f32)
    }
}

/// A surface look: diffuse colour (sRGB, with alpha), specular colour and exponent, texture.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    pub diffuse: [f32; 4],
    pub specular: [f32; 3],
    pub shininess: f32,
    pub texture: Option<Arc<TextureImage>>,
}

impl Material {
    pub fn color(name: &str, rgb: [f32; 3]) -> Material {
        Material { name: name.to_string(), diffuse: [rgb[0], rgb[1], rgb[2], 1.0], specular: [0.08; 3], shininess: 24.0, texture: None }
    }

    pub fn glossy(mut self, specular: f32, shininess: f32) -> Material {
        self.specular = [specular; 3];
        self.shininess = shininess;
        self
    }

    /// The colour this material shows on average (texture mean times diffuse).
    pub fn mean_color(&self) -> [f32; 4] {
        match &self.texture {
            Some(t) => {
                let m = t.mean_color();
                [m[0] * self.diffuse[0], m[1] * self.diffuse[1], m[2] * self.diffuse[2], self.diffuse[3]]
            }
            None => self.diffuse,
        }
    }
}

impl Default for Material {
    fn default() -> Self {
        Material::color("default", [0.7, 0.7, 0.7])
    }
}

/// A run of triangles (`first..first+count` in the index buffer) with one material.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub material: Material,
    pub first: u32,
    pub count: u32,
}

/// An indexed triangle mesh split into material parts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub parts: Vec<Part>,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds `(min, max)`; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let mut it = self.vertices.iter();
        let first = it.next()?.position;
        let (mut lo, mut hi) = (first, first);
        for v in it {
            for k in 0..3 {
                lo[k] = lo[k].min(v.position[k]);
                hi[k] = hi[k].max(v.position[k]);
            }
        }
        Some((lo, hi))
    }

    /// Checks counts against the limits and every index against the vertex count.
    pub fn check(&self, limits: &Limits, what: &str) -> Result<(), ImportError> {
        if self.vertices.len() > limits.max_vertices {
            return Err(ImportError::TooMany { what: format!("{what}: vertices"), count: self.vertices.len() as u64, limit: limits.max_vertices as u64 });
        }
        if self.triangle_count() > limits.max_triangles {
            return Err(ImportError::TooMany { what: format!("{what}: triangles"), count: self.triangle_count() as u64, limit: limits.max_triangles as u64 });
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(ImportError::format(format!("{what}: index count is not a multiple of 3")));
        }
        let n = self.vertices.len() as u32;
        if let Some(bad) = self.indices.iter().find(|&&i| i >= n) {
            return Err(ImportError::format(format!("{what}: index {bad} out of range ({n} vertices)")));
        }
        for p in &self.parts {
            if p.first as usize + p.count as usize > self.indices.len() {
                return Err(ImportError::format(format!("{what}: material part out of range")));
            }
        }
        if self.vertices.iter().any(|v| !v.position.iter().chain(&v.normal).chain(&v.uv).all(|x| x.is_finite())) {
            return Err(ImportError::format(format!("{what}: non-finite vertex data")));
        }
        if self.triangle_count() == 0 {
            return Err(ImportError::format(format!("{what}: no triangles")));
        }
        Ok(())
    }

    /// Applies a row-major 3×3 linear map to positions (and its inverse transpose to normals).
    pub fn transform(&mut self, m: [[f32; 3]; 3]) {
        let apply = |m: &[[f32; 3]; 3], v: [f32; 3]| {
            [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
        };
        let nm = inverse_transpose(m).unwrap_or(m);
        for v in &mut self.vertices {
            v.position = apply(&m, v.position);
            v.normal = normalize(apply(&nm, v.normal));
        }
        if det(m) < 0.0 {
            for t in self.indices.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
    }

    /// Moves and scales the mesh so its bounds become the unit box centred at the origin (each
    /// axis independently; a flat axis stays flat). Returns the original extents.
    pub fn normalize_to_unit_box(&mut self) -> [f32; 3] {
        let Some((lo, hi)) = self.bounds() else { return [0.0; 3] };
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, (lo[2] + hi[2]) / 2.0];
        let s = ext.map(|e| if e > 1e-9 { 1.0 / e } else { 1.0 });
        for v in &mut self.vertices {
            for k in 0..3 {
                v.position[k] = (v.position[k] - c[k]) * s[k];
            }
            // Normals transform by the inverse transpose of the scale: multiply by 1/s = ext.
            v.normal = normalize([v.normal[0] * ext[0].max(1e-9), v.normal[1] * ext[1].max(1e-9), v.normal[2] * ext[2].max(1e-9)]);
        }
        ext
    }

    /// Replaces missing (zero) normals, as Sweet Home 3D does for OBJ files without `vn`: the
    /// triangles around a vertex are smoothed together (area-weighted) only where their faces
    /// meet at under 44°, so a box keeps its hard edges and a cylinder stays round. A vertex
    /// whose corners fall on different sides of a crease is split (one copy per distinct
    /// normal), up to `Limits::default().max_vertices` vertices in all.
    pub fn fill_missing_normals(&mut self) {
        let missing: Vec<bool> = self.vertices.iter().map(|v| v.normal == [0.0; 3]).collect();
        if !missing.contains(&true) {
            return;
        }
        let crease_cos = 44f32.to_radians().cos();
        let max_vertices = Limits::default().max_vertices.max(self.vertices.len());
        let pos = |m: &Mesh, i: u32| m.vertices[i as usize].position;
        // Area-weighted face normals and, per vertex, the triangles that use it.
        // A sliver (area tiny against its edges, as at a UV sphere's poles) counts as zero: its
        // rounding-noise direction must not pick sides.
        let faces: Vec<[f32; 3]> = self
            .indices
            .chunks_exact(3)
            .map(|t| {
                let (e1, e2) = (sub(pos(self, t[1]), pos(self, t[0])), sub(pos(self, t[2]), pos(self, t[0])));
                let n = cross(e1, e2);
                if dot(n, n) <= 1e-12 * dot(e1, e1) * dot(e2, e2) { [0.0; 3] } else { n }
            })
            .collect();
        let mut start = vec![0u32; self.vertices.len() + 1];
        for &i in &self.indices {
            start[i as usize + 1] += 1;
        }
        for k in 1..start.len() {
            start[k] += start[k - 1];
        }
        let mut fill = start.clone();
        let mut around = vec![0u32; self.indices.len()];
        for (c, &i) in self.indices.iter().enumerate() {
            around[fill[i as usize] as usize] = (c / 3) as u32;
            fill[i as usize] += 1;
        }
        // The normals given to each original vertex so far, with the vertex that carries each.
        let mut given: Vec<Vec<([f32; 3], u32)>> = vec![Vec::new(); self.vertices.len()];
        for c in 0..self.indices.len() {
            let v = self.indices[c] as usize;
            if !missing[v] {
                continue;
            }
            // A degenerate triangle has no direction of its own: it takes the plain average.
            let own = unit(faces[c / 3]);
            let mut n = [0f32; 3];
            for &t in &around[start[v] as usize..start[v + 1] as usize] {
                let f = faces[t as usize];
                if own.is_none_or(|own| unit(f).is_some_and(|u| dot(u, own) >= crease_cos)) {
                    n = add(n, f);
                }
            }
            let n = unit(n).or(own).unwrap_or([0.0, 1.0, 0.0]);
            let target = match given[v].iter().find(|(g, _)| dot(*g, n) > 0.9995) {
                Some(&(_, at)) => at,
                None if given[v].is_empty() => {
                    self.vertices[v].normal = n;
                    given[v].push((n, v as u32));
                    v as u32
                }
                None if self.vertices.len() < max_vertices => {
                    let at = self.vertices.len() as u32;
                    self.vertices.push(Vertex { normal: n, ..self.vertices[v] });
                    given[v].push((n, at));
                    at
                }
                None => given[v][0].1,
            };
            self.indices[c] = target;
        }
    }

    /// Simplifies by vertex clustering: vertices that share a cell of a `cells³` grid over the
    /// bounds, a coarse normal direction, a coarse texture coordinate and a material merge into
    /// one (their average); triangles that collapse are dropped. Hard edges, UV seams and
    /// materials survive; fine detail below a cell does not. Returns the new triangle count.
    pub fn simplify(&mut self, cells: u32) -> usize {
        use std::collections::HashMap;
        let Some((lo, hi)) = self.bounds() else { return 0 };
        let ext = [0, 1, 2].map(|k| (hi[k] - lo[k]).max(1e-6));
        let n = cells.max(2) as f32;
        let q = |v: f32, k: usize| (((v - lo[k]) / ext[k]) * n).floor().min(n - 1.0) as i32;
        let mut part_of = vec![0usize; self.vertices.len()];
        for (pi, p) in self.parts.iter().enumerate() {
            for &i in &self.indices[p.first as usize..(p.first + p.count) as usize] {
                part_of[i as usize] = pi;
            }
        }
        /// Material, grid cell, coarse normal, coarse texture coordinate.
        type Key = (usize, [i32; 3], [i8; 3], [i16; 2]);
        /// Position sum, normal sum, first texture coordinate, count.
        type Sum = ([f32; 3], [f32; 3], [f32; 2], f32);
        let mut map: HashMap<Key, u32> = HashMap::new();
        let mut sums: Vec<Sum> = Vec::new();
        let mut remap = vec![0u32; self.vertices.len()];
        for (i, v) in self.vertices.iter().enumerate() {
            let p = v.position;
            let nk = v.normal.map(|c| (c * 1.5).round() as i8);
            let textured = self.parts.get(part_of[i]).is_some_and(|p| p.material.texture.is_some());
            let uk = if textured { v.uv.map(|c| (c * 16.0).floor() as i16) } else { [0, 0] };
            let key = (part_of[i], [q(p[0], 0), q(p[1], 1), q(p[2], 2)], nk, uk);
            let id = *map.entry(key).or_insert_with(|| {
                sums.push(([0.0; 3], [0.0; 3], v.uv, 0.0));
                (sums.len() - 1) as u32
            });
            let s = &mut sums[id as usize];
            for (k, &x) in p.iter().enumerate() {
                s.0[k] += x;
                s.1[k] += v.normal[k];
            }
            s.3 += 1.0;
            remap[i] = id;
        }
        let vertices: Vec<Vertex> = sums.iter().map(|(p, nn, uv, c)| Vertex { position: p.map(|x| x / c), normal: normalize(*nn), uv: *uv }).collect();
        let mut indices = Vec::with_capacity(self.indices.len());
        let mut parts = Vec::with_capacity(self.parts.len());
        for p in &self.parts {
            let first = indices.len() as u32;
            for t in self.indices[p.first as usize..(p.first + p.count) as usize].chunks_exact(3) {
                let (a, b, c) = (remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]);
                if a != b && b != c && a != c {
                    indices.extend_from_slice(&[a, b, c]);
                }
            }
            let count = indices.len() as u32 - first;
            if count > 0 {
                parts.push(Part { material: p.material.clone(), first, count });
            }
        }
        // Keep the exact bounds: the box the mesh is fitted to must not shrink.
        *self = Mesh { vertices, indices, parts };
        if let Some((nlo, nhi)) = self.bounds() {
            for v in &mut self.vertices {
                for k in 0..3 {
                    let span = (nhi[k] - nlo[k]).max(1e-9);
                    v.position[k] = lo[k] + (v.position[k] - nlo[k]) / span * (hi[k] - lo[k]);
                }
            }
        }
        self.triangle_count()
    }

    /// The area-weighted mean colour of the mesh (for thumbnails and flat styles).
    pub fn mean_color(&self) -> [f32; 4] {
        let mut acc = [0f32; 4];
        let mut total = 0f32;
        for p in &self.parts {
            let w = p.count as f32;
            let c = p.material.mean_color();
            for k in 0..4 {
                acc[k] += c[k] * w;
            }
            total += w;
        }
        if total == 0.0 { [0.7, 0.7, 0.7, 1.0] } else { acc.map(|a| a / total) }
    }
}

pub(crate) fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `v` scaled to length 1, or `None` for a (near) zero or non-finite vector.
fn unit(v: [f32; 3]) -> Option<[f32; 3]> {
    let l = dot(v, v).sqrt();
    (l > 1e-20 && l.is_finite()).then(|| [v[0] / l, v[1] / l, v[2] / l])
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(crate) fn normalize(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l > 1e-20 && l.is_finite() { [v[0] / l, v[1] / l, v[2] / l] } else { [0.0, 1.0, 0.0] }
}

fn det(m: [[f32; 3]; 3]) -> f32 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn inverse_transpose(m: [[f32; 3]; 3]) -> Option<[[f32; 3]; 3]> {
    let d = det(m);
    if d.abs() < 1e-12 {
        return None;
    }
    // The cofactor matrix divided by the determinant is the inverse transpose.
    let c = |r0: usize, c0: usize, r1: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    Some([
        [c(1, 1, 2, 2) / d, -c(1, 0, 2, 2) / d, c(1, 0, 2, 1) / d],
        [-c(0, 1, 2, 2) / d, c(0, 0, 2, 2) / d, -c(0, 0, 2, 1) / d],
        [c(0, 1, 1, 2) / d, -c(0, 0, 1, 2) / d, c(0, 0, 1, 1) / d],
    ])
}

/// Builds meshes part by part: procedural stand-ins and importers push triangles with a material.
#[derive(Default)]
pub struct MeshBuilder {
    vertices: Vec<Vertex>,
    /// Per material (by index into `materials`): its triangle indices.
    groups: Vec<Vec<u32>>,
    materials: Vec<Material>,
}

impl MeshBuilder {
    pub fn new() -> MeshBuilder {
        MeshBuilder::default()
    }

    /// Registers a material and returns its handle.
    pub fn material(&mut self, m: Material) -> usize {
        self.materials.push(m);
        self.groups.push(Vec::new());
        self.materials.len() - 1
    }

    pub fn vertex(&mut self, v: Vertex) -> u32 {
        self.vertices.push(v);
        (self.vertices.len() - 1) as u32
    }

    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    pub fn triangle(&mut self, mat: usize, a: u32, b: u32, c: u32) {
        self.groups[mat].extend_from_slice(&[a, b, c]);
    }

    /// A flat quad `a b c d` (counter-clockwise seen from its front) with normal `n`.
    pub fn quad(&mut self, mat: usize, p: [[f32; 3]; 4], n: [f32; 3]) {
        let uv = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
        let i: Vec<u32> = (0..4).map(|k| self.vertex(Vertex { position: p[k], normal: n, uv: uv[k] })).collect();
        self.triangle(mat, i[0], i[1], i[2]);
        self.triangle(mat, i[0], i[2], i[3]);
    }

    /// An axis-aligned box from `lo` to `hi` with outward normals.
    pub fn cuboid(&mut self, mat: usize, lo: [f32; 3], hi: [f32; 3]) {
        let [x0, y0, z0] = lo;
        let [x1, y1, z1] = hi;
        self.quad(mat, [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], [0.0, 0.0, 1.0]);
        self.quad(mat, [[x1, y0, z0], [x0, y0, z0], [x0, y1, z0], [x1, y1, z0]], [0.0, 0.0, -1.0]);
        self.quad(mat, [[x1, y0, z1], [x1, y0, z0], [x1, y1, z0], [x1, y1, z1]], [1.0, 0.0, 0.0]);
        self.quad(mat, [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], [-1.0, 0.0, 0.0]);
        self.quad(mat, [[x0, y1, z1], [x1, y1, z1], [x1, y1, z0], [x0, y1, z0]], [0.0, 1.0, 0.0]);
        self.quad(mat, [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0.0, -1.0, 0.0]);
    }

    /// A vertical cylinder (or cone frustum) around `(cx, cz)` from `y0` (radius `r0`) to `y1`
    /// (radius `r1`), capped at both ends.
    #[allow(clippy::too_many_arguments)]
    pub fn frustum(&mut self, mat: usize, cx: f32, cz: f32, y0: f32, y1: f32, r0: [f32; 2], r1: [f32; 2], segments: usize) {
        let seg = segments.max(3);
        let ring = |k: usize| {
            let a = k as f32 / seg as f32 * std::f32::consts::TAU;
            (a.sin(), a.cos())
        };
        let slope_y = (r0[0] - r1[0]) / (y1 - y0).abs().max(1e-6);
        for k in 0..seg {
            let (s0, c0) = ring(k);
            let (s1, c1) = ring(k + 1);
            let p = |s: f32, c: f32, y: f32, r: [f32; 2]| [cx + s * r[0], y, cz + c * r[1]];
            let n = |s: f32, c: f32| normalize([s, slope_y, c]);
            let a = self.vertex(Vertex { position: p(s0, c0, y0, r0), normal: n(s0, c0), uv: [k as f32 / seg as f32, 1.0] });
            let b = self.vertex(Vertex { position: p(s1, c1, y0, r0), normal: n(s1, c1), uv: [(k + 1) as f32 / seg as f32, 1.0] });
            let c = self.vertex(Vertex { position: p(s1, c1, y1, r1), normal: n(s1, c1), uv: [(k + 1) as f32 / seg as f32, 0.0] });
            let d = self.vertex(Vertex { position: p(s0, c0, y1, r1), normal: n(s0, c0), uv: [k as f32 / seg as f32, 0.0] });
            self.triangle(mat, a, b, c);
            self.triangle(mat, a, c, d);
            // Caps.
            for (y, r, up) in [(y1, r1, 1.0f32), (y0, r0, -1.0)] {
                if r[0] <= 0.0 {
                    continue;
                }
                let nn = [0.0, up, 0.0];
                let ctr = self.vertex(Vertex { position: [cx, y, cz], normal: nn, uv: [0.5, 0.5] });
                let e0 = self.vertex(Vertex { position: p(s0, c0, y, r), normal: nn, uv: [0.5 + s0 / 2.0, 0.5 + c0 / 2.0] });
                let e1 = self.vertex(Vertex { position: p(s1, c1, y, r), normal: nn, uv: [0.5 + s1 / 2.0, 0.5 + c1 / 2.0] });
                if up > 0.0 { self.triangle(mat, ctr, e0, e1) } else { self.triangle(mat, ctr, e1, e0) }
            }
        }
    }

    /// An axis-aligned ellipsoid centred at `c` with radii `r`.
    pub fn ellipsoid(&mut self, mat: usize, c: [f32; 3], r: [f32; 3], rings: usize, segments: usize) {
        let base = self.vertices.len() as u32;
        for i in 0..=rings {
            let v = i as f32 / rings as f32;
            let phi = v * std::f32::consts::PI;
            for j in 0..=segments {
                let u = j as f32 / segments as f32;
                let th = u * std::f32::consts::TAU;
                let d = [phi.sin() * th.sin(), phi.cos(), phi.sin() * th.cos()];
                let n = normalize([d[0] / r[0].max(1e-6), d[1] / r[1].max(1e-6), d[2] / r[2].max(1e-6)]);
                self.vertex(Vertex { position: [c[0] + d[0] * r[0], c[1] + d[1] * r[1], c[2] + d[2] * r[2]], normal: n, uv: [u, v] });
            }
        }
        let w = segments as u32 + 1;
        for i in 0..rings as u32 {
            for j in 0..segments as u32 {
                let a = base + i * w + j;
                let b = a + w;
                self.triangle(mat, a, b, b + 1);
                self.triangle(mat, a, b + 1, a + 1);
            }
        }
    }

    /// Finishes: one part per material that has triangles.
    pub fn build(self) -> Mesh {
        let mut indices = Vec::new();
        let mut parts = Vec::new();
        for (m, g) in self.materials.into_iter().zip(self.groups) {
            if g.is_empty() {
                continue;
            }
            parts.push(Part { material: m, first: indices.len() as u32, count: g.len() as u32 });
            indices.extend(g);
        }
        Mesh { vertices: self.vertices, indices, parts }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_maps_bounds_to_unit_box() {
        let mut b = MeshBuilder::new();
        let m = b.material(Material::default());
        b.cuboid(m, [1.0, 0.0, -2.0], [3.0, 0.5, 2.0]);
        let mut mesh = b.build();
        let ext = mesh.normalize_to_unit_box();
        assert_eq!(ext, [2.0, 0.5, 4.0]);
        let (lo, hi) = mesh.bounds().unwrap();
        for k in 0..3 {
            assert!((lo[k] + 0.5).abs() < 1e-6 && (hi[k] - 0.5).abs() < 1e-6);
        }
        assert_eq!(mesh.triangle_count(), 12);
        mesh.check(&Limits::default(), "box").unwrap();
    }

    #[test]
    fn missing_normals_keep_hard_edges_and_smooth_curves() {
        // A cube whose 8 corners are shared by its 12 triangles and have no normals (an OBJ
        // without `vn`): every face must come out flat, not shaded across the corners.
        let mut b = MeshBuilder::new();
        let m = b.material(Material::default());
        for i in 0..8u32 {
            let p = [(i & 1) as f32 - 0.5, ((i >> 1) & 1) as f32 - 0.5, ((i >> 2) & 1) as f32 - 0.5];
            b.vertex(Vertex { position: p, normal: [0.0; 3], uv: [0.0; 2] });
        }
        for [a, bb, c, d] in [[0u32, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]] {
            b.triangle(m, a, bb, c);
            b.triangle(m, a, c, d);
        }
        let mut cube = b.build();
        cube.fill_missing_normals();
        cube.check(&Limits::default(), "cube").unwrap();
        assert_eq!(cube.vertices.len(), 24, "each corner split into one vertex per face");
        for t in cube.indices.chunks_exact(3) {
            let p = |i: u32| cube.vertices[i as usize].position;
            let face = normalize(cross(sub(p(t[1]), p(t[0])), sub(p(t[2]), p(t[0]))));
            for &i in t {
                assert!(dot(cube.vertices[i as usize].normal, face) > 0.9999, "corner normal {:?} vs face {face:?}", cube.vertices[i as usize].normal);
            }
        }
        // A finely tessellated sphere stays smooth: no vertex is split.
        let mut b = MeshBuilder::new();
        let m = b.material(Material::default());
        b.ellipsoid(m, [0.0; 3], [0.5; 3], 16, 32);
        let mut sphere = b.build();
        let n = sphere.vertices.len();
        for v in &mut sphere.vertices {
            v.normal = [0.0; 3];
        }
        sphere.fill_missing_normals();
        assert!(sphere.vertices.len() <= n + 64, "{n} → {}", sphere.vertices.len());
        // (Pole vertices touch only zero-area triangles; their normal does not matter.)
        for v in sphere.vertices.iter().filter(|v| v.position[1].abs() < 0.49) {
            if let Some(radial) = unit(v.position) {
                assert!(dot(v.normal, radial) > 0.95, "{:?} at {:?}", v.normal, v.position);
            }
        }
    }

    #[test]
    fn simplify_reduces_a_dense_sphere_and_keeps_bounds() {
        let mut b = MeshBuilder::new();
        let m = b.material(Material::default());
        b.ellipsoid(m, [0.0; 3], [0.5; 3], 64, 96);
        let mut mesh = b.build();
        let before = mesh.triangle_count();
        let after = mesh.simplify(24);
        assert!(after * 2 < before, "{before} → {after}");
        assert!(after > 200);
        let (lo, hi) = mesh.bounds().unwrap();
        for k in 0..3 {
            assert!((lo[k] + 0.5).abs() < 1e-4 && (hi[k] - 0.5).abs() < 1e-4);
        }
        mesh.check(&Limits::default(), "sphere").unwrap();
    }

    #[test]
    fn transform_rotates_and_keeps_winding() {
        let mut b = MeshBuilder::new();
        let m = b.material(Material::default());
        b.cuboid(m, [0.0; 3], [1.0, 2.0, 3.0]);
        let mut mesh = b.build();
        // Swap y and z (a reflection): winding must flip so faces stay outward.
        mesh.transform([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
        let (_, hi) = mesh.bounds().unwrap();
        assert_eq!(hi, [1.0, 3.0, 2.0]);
        for t in mesh.indices.chunks_exact(3) {
            let v = |i: u32| mesh.vertices[i as usize];
            let n = cross(sub(v(t[1]).position, v(t[0]).position), sub(v(t[2]).position, v(t[0]).position));
            let vn = v(t[0]).normal;
            assert!(n[0] * vn[0] + n[1] * vn[1] + n[2] * vn[2] > 0.0);
        }
    }
}
