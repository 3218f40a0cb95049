//! `.erm`, the compact mesh format of the bundled starter catalog: a unit-box mesh with
//! 16-bit positions, 8-bit normals, optional f32 texture coordinates, 16- or 32-bit indices
//! and material parts whose textures are files beside it. Little-endian throughout:
//!
//! ```text
//! "ERMESH01"  u32 vertices  u32 indices  u32 parts  u32 flags (bit 0: has uv)
//! vertices × [u16; 3] position (q / 65535 − 0.5)      vertices × [i8; 3] normal (n / 127)
//! (flags & 1) vertices × [f32; 2] uv                  indices × u16 (vertices ≤ 65536) or u32
//! parts × { u32 first, u32 count, f32 diffuse[4], f32 specular[3], f32 shininess,
//!           u16 len, name, u16 len, texture file (relative, "" for none) }
//! ```

use super::limits::{ImportError, Limits};
use super::mesh::{Material, Mesh, Part, TextureImage, Vertex, normalize};
use std::sync::Arc;

const MAGIC: &[u8; 8] = b"ERMESH01";

/// Encodes a unit-box mesh. `texture_name` maps a part's texture to the file it is stored in.
pub fn encode(mesh: &Mesh, texture_name: &dyn Fn(&TextureImage) -> String) -> Vec<u8> {
    let mut out = Vec::new();
    let has_uv = mesh.parts.iter().any(|p| p.material.texture.is_some());
    out.extend_from_slice(MAGIC);
    for v in [mesh.vertices.len() as u32, mesh.indices.len() as u32, mesh.parts.len() as u32, has_uv as u32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in &mesh.vertices {
        for k in 0..3 {
            let q = ((v.position[k] + 0.5).clamp(0.0, 1.0) * 65535.0).round() as u16;
            out.extend_from_slice(&q.to_le_bytes());
        }
    }
    for v in &mesh.vertices {
        for c in normalize(v.normal) {
            out.push(((c * 127.0).round().clamp(-127.0, 127.0) as i8) as u8);
        }
    }
    if has_uv {
        for v in &mesh.vertices {
            out.extend_from_slice(&v.uv[0].to_le_bytes());
            out.extend_from_slice(&v.uv[1].to_le_bytes());
        }
    }
    let short = mesh.vertices.len() <= 65536;
    for &i in &mesh.indices {
        if short {
            out.extend_from_slice(&(i as u16).to_le_bytes());
        } else {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    for p in &mesh.parts {
        out.extend_from_slice(&p.first.to_le_bytes());
        out.extend_from_slice(&p.count.to_le_bytes());
        let m = &p.material;
        for f in m.diffuse.iter().chain(&m.specular).chain(std::iter::once(&m.shininess)) {
            out.extend_from_slice(&f.to_le_bytes());
        }
        for s in [m.name.clone(), m.texture.as_deref().map(texture_name).unwrap_or_default()] {
            let b = &s.as_bytes()[..s.len().min(u16::MAX as usize)];
            out.extend_from_slice(&(b.len() as u16).to_le_bytes());
            out.extend_from_slice(b);
        }
    }
    out
}

struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], ImportError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len()).ok_or_else(|| ImportError::format("truncated .erm mesh"))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u16(&mut self) -> Result<u16, ImportError> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().unwrap()))
    }
    fn u32(&mut self) -> Result<u32, ImportError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn f32(&mut self) -> Result<f32, ImportError> {
        Ok(f32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn string(&mut self) -> Result<String, ImportError> {
        let n = self.u16()? as usize;
        Ok(String::from_utf8_lossy(self.take(n)?).into_owned())
    }
}

/// Resolves a part's texture file name to the image (or `None` when it is missing).
pub type TextureLoader<'a> = dyn FnMut(&str) -> Result<Option<Arc<TextureImage>>, ImportError> + 'a;

/// Decodes an `.erm` mesh; `load_texture` resolves a part's texture file name.
pub fn decode(bytes: &[u8], limits: &Limits, load_texture: &mut TextureLoader<'_>) -> Result<Mesh, ImportError> {
    let mut c = Cursor { b: bytes, at: 0 };
    if c.take(8)? != MAGIC {
        return Err(ImportError::format("not an .erm mesh (bad magic)"));
    }
    let (nv, ni, np, flags) = (c.u32()? as usize, c.u32()? as usize, c.u32()? as usize, c.u32()?);
    if nv > limits.max_vertices {
        return Err(ImportError::TooMany { what: "vertices".into(), count: nv as u64, limit: limits.max_vertices as u64 });
    }
    if ni / 3 > limits.max_triangles {
        return Err(ImportError::TooMany { what: "triangles".into(), count: ni as u64 / 3, limit: limits.max_triangles as u64 });
    }
    if np > 4096 {
        return Err(ImportError::TooMany { what: "material parts".into(), count: np as u64, limit: 4096 });
    }
    let has_uv = flags & 1 == 1;
    let short = nv <= 65536;
    // Check the size before allocating anything.
    let need = nv * 6 + nv * 3 + if has_uv { nv * 8 } else { 0 } + ni * if short { 2 } else { 4 };
    if bytes.len() < 24 + need {
        return Err(ImportError::format("truncated .erm mesh"));
    }
    let mut vertices = vec![Vertex::default(); nv];
    for v in vertices.iter_mut() {
        for k in 0..3 {
            v.position[k] = c.u16()? as f32 / 65535.0 - 0.5;
        }
    }
    for v in vertices.iter_mut() {
        let n = c.take(3)?;
        v.normal = normalize([n[0] as i8 as f32 / 127.0, n[1] as i8 as f32 / 127.0, n[2] as i8 as f32 / 127.0]);
    }
    if has_uv {
        for v in vertices.iter_mut() {
            v.uv = [c.f32()?, c.f32()?];
        }
    }
    let mut indices = Vec::with_capacity(ni);
    for _ in 0..ni {
        indices.push(if short { c.u16()? as u32 } else { c.u32()? });
    }
    let mut parts = Vec::with_capacity(np);
    for _ in 0..np {
        let (first, count) = (c.u32()?, c.u32()?);
        let mut f = [0f32; 8];
        for x in f.iter_mut() {
            *x = c.f32()?;
        }
        let name = c.string()?;
        let tex = c.string()?;
        let texture = if tex.is_empty() { None } else { load_texture(&tex)? };
        parts.push(Part {
            material: Material { name, diffuse: [f[0], f[1], f[2], f[3]], specular: [f[4], f[5], f[6]], shininess: f[7], texture },
            first,
            count,
        });
    }
    let mesh = Mesh { vertices, indices, parts };
    mesh.check(limits, ".erm mesh")?;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::mesh::MeshBuilder;

    #[test]
    fn round_trips_and_rejects_truncation() {
        let mut b = MeshBuilder::new();
        let m = b.material(Material::color("wood", [0.5, 0.3, 0.1]));
        b.cuboid(m, [-0.5; 3], [0.5; 3]);
        let mesh = b.build();
        let bytes = encode(&mesh, &|_| String::new());
        let back = decode(&bytes, &Limits::default(), &mut |_| Ok(None)).unwrap();
        assert_eq!(back.indices, mesh.indices);
        assert_eq!(back.parts.len(), 1);
        for (a, b) in back.vertices.iter().zip(&mesh.vertices) {
            for k in 0..3 {
                assert!((a.position[k] - b.position[k]).abs() < 1e-4);
                assert!((a.normal[k] - b.normal[k]).abs() < 1e-2);
            }
        }
        assert!(decode(&bytes[..bytes.len() - 5], &Limits::default(), &mut |_| Ok(None)).is_err());
        let mut lying = bytes.clone();
        lying[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode(&lying, &Limits::default(), &mut |_| Ok(None)).is_err());
    }
}
