//! glTF 2.0 / GLB import (`gltf` crate, validated), with buffers and images resolved by hand so
//! every external reference stays inside the model's folder: the BIN chunk, `data:` URIs, or
//! relative files.

use std::collections::HashMap;
use std::sync::Arc;

use base64::Engine;

use super::archive::FileSource;
use super::limits::{ImportError, Limits, confine, parent_of};
use super::mesh::{Material, Mesh, MeshBuilder, TextureImage, Vertex, normalize};
use super::texture;

/// Deepest node hierarchy followed, and most node visits (guards against hostile graphs).
const MAX_NODE_DEPTH: usize = 64;
const MAX_NODE_VISITS: usize = 100_000;

/// Loads the glTF or GLB at confined path `path` in `src`. The mesh is in the file's metres.
pub fn load(src: &dyn FileSource, path: &str, limits: &Limits) -> Result<Mesh, ImportError> {
    let bytes = src.read(path)?;
    // Last line of defence: the gltf reader must never take the app down.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| load_bytes(src, path, &bytes, limits))) {
        Ok(r) => r,
        Err(_) => Err(ImportError::format(format!("{path}: malformed glTF (reader panicked)"))),
    }
}

fn fmt_err(path: &str, e: impl std::fmt::Display) -> ImportError {
    ImportError::format(format!("{path}: {e}"))
}

fn read_uri(src: &dyn FileSource, folder: &str, uri: &str, limits: &Limits) -> Result<Vec<u8>, ImportError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest.split_once(";base64,").ok_or_else(|| ImportError::format("only base64 data: URIs are supported"))?;
        if data.len() as u64 / 4 * 3 > limits.max_entry_bytes {
            return Err(ImportError::TooLarge { what: "data: URI".into(), size: data.len() as u64 / 4 * 3, limit: limits.max_entry_bytes });
        }
        return base64::engine::general_purpose::STANDARD.decode(data).map_err(|e| ImportError::format(format!("bad base64 data URI: {e}")));
    }
    if uri.contains("://") {
        return Err(ImportError::UnsafePath(uri.to_string()));
    }
    let decoded = percent_decode(uri);
    src.read(&confine(folder, &decoded)?)
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && i + 2 < b.len()
            && let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2]))
        {
            out.push(h * 16 + l);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn srgb_from_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

fn load_bytes(src: &dyn FileSource, path: &str, bytes: &[u8], limits: &Limits) -> Result<Mesh, ImportError> {
    let folder = parent_of(path).to_string();
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| fmt_err(path, format!("not a valid glTF/GLB file: {e}")))?;
    let buffers = read_buffers(&gltf, src, path, &folder, limits)?;
    let mut im = Importer {
        src,
        path,
        folder: &folder,
        limits,
        doc: &gltf.document,
        buffers,
        images: HashMap::new(),
        b: MeshBuilder::new(),
        materials: HashMap::new(),
        tri_count: 0,
    };
    im.walk_nodes()?;
    let mut mesh = im.b.build();
    mesh.fill_missing_normals();
    mesh.check(limits, path)?;
    Ok(mesh)
}

/// Every buffer's bytes, from the BIN chunk or its URI (confined to the model's folder), each at
/// least as long as it declares.
fn read_buffers(gltf: &gltf::Gltf, src: &dyn FileSource, path: &str, folder: &str, limits: &Limits) -> Result<Vec<Vec<u8>>, ImportError> {
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in gltf.document.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| fmt_err(path, "buffer refers to a missing BIN chunk"))?,
            gltf::buffer::Source::Uri(uri) => read_uri(src, folder, uri, limits)?,
        };
        if data.len() < b.length() {
            return Err(fmt_err(path, format!("buffer {} has {} bytes, declares {}", b.index(), data.len(), b.length())));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// One import under way: the file's document and buffers, the textures and materials made so
/// far (each once), and the mesh being built with its triangle count against the limits.
struct Importer<'a> {
    src: &'a dyn FileSource,
    path: &'a str,
    folder: &'a str,
    limits: &'a Limits,
    doc: &'a gltf::Document,
    buffers: Vec<Vec<u8>>,
    images: HashMap<usize, Option<Arc<TextureImage>>>,
    b: MeshBuilder,
    materials: HashMap<Option<usize>, usize>,
    tri_count: usize,
}

impl Importer<'_> {
    /// Walks the default scene (or every scene) with accumulated transforms, bounded in depth
    /// and visits against hostile graphs.
    fn walk_nodes(&mut self) -> Result<(), ImportError> {
        let doc = self.doc;
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) => s.nodes().collect(),
            None => doc.nodes().collect(),
        };
        let mut stack: Vec<(gltf::Node, glam::Mat4, usize)> = roots.into_iter().map(|n| (n, glam::Mat4::IDENTITY, 0)).collect();
        let mut visits = 0usize;
        while let Some((node, parent, depth)) = stack.pop() {
            visits += 1;
            if visits > MAX_NODE_VISITS || depth > MAX_NODE_DEPTH {
                return Err(fmt_err(self.path, "node hierarchy too deep or too large"));
            }
            let world = parent * glam::Mat4::from_cols_array_2d(&node.transform().matrix());
            if let Some(mesh) = node.mesh() {
                let normal_m = glam::Mat3::from_mat4(world).inverse().transpose();
                let flip = glam::Mat3::from_mat4(world).determinant() < 0.0;
                for prim in mesh.primitives() {
                    if prim.mode() != gltf::mesh::Mode::Triangles {
                        continue;
                    }
                    self.primitive(&prim, world, normal_m, flip)?;
                }
            }
            for child in node.children() {
                stack.push((child, world, depth + 1));
            }
        }
        Ok(())
    }

    /// Adds one triangle primitive in world space (normals by the inverse transpose, winding
    /// flipped under a mirroring transform), within the vertex and triangle limits.
    fn primitive(&mut self, prim: &gltf::Primitive, world: glam::Mat4, normal_m: glam::Mat3, flip: bool) -> Result<(), ImportError> {
        let (path, limits) = (self.path, self.limits);
        let buffers = &self.buffers;
        let reader = prim.reader(|buf| buffers.get(buf.index()).map(|d| d.as_slice()));
        let Some(pos) = reader.read_positions() else { return Ok(()) };
        let positions: Vec<[f32; 3]> = pos.collect();
        if self.b.vertex_count() + positions.len() > limits.max_vertices {
            return Err(ImportError::TooMany { what: format!("{path}: vertices"), count: (self.b.vertex_count() + positions.len()) as u64, limit: limits.max_vertices as u64 });
        }
        let normals: Vec<[f32; 3]> = reader.read_normals().map(|n| n.collect()).unwrap_or_default();
        let uvs: Vec<[f32; 2]> = reader.read_tex_coords(0).map(|t| t.into_f32().collect()).unwrap_or_default();
        let indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..positions.len() as u32).collect(),
        };
        self.tri_count += indices.len() / 3;
        if self.tri_count > limits.max_triangles {
            return Err(ImportError::TooMany { what: format!("{path}: triangles"), count: self.tri_count as u64, limit: limits.max_triangles as u64 });
        }
        let handle = self.material(prim)?;
        let b = &mut self.b;
        let base = b.vertex_count() as u32;
        for (i, p) in positions.iter().enumerate() {
            let wp = world.transform_point3(glam::Vec3::from(*p));
            let n = normals.get(i).map(|n| normalize((normal_m * glam::Vec3::from(*n)).to_array())).unwrap_or([0.0; 3]);
            let uv = uvs.get(i).copied().unwrap_or([0.0; 2]);
            b.vertex(Vertex { position: wp.to_array(), normal: n, uv });
        }
        let n = positions.len() as u32;
        for t in indices.chunks_exact(3) {
            if t.iter().any(|&i| i >= n) {
                return Err(fmt_err(path, "index out of range"));
            }
            if flip {
                b.triangle(handle, base + t[0], base + t[2], base + t[1]);
            } else {
                b.triangle(handle, base + t[0], base + t[1], base + t[2]);
            }
        }
        Ok(())
    }

    /// The builder's material for the primitive's glTF material, made on first use: base colour
    /// (to sRGB) and texture, specular and shininess from the roughness.
    fn material(&mut self, prim: &gltf::Primitive) -> Result<usize, ImportError> {
        let mat_index = prim.material().index();
        if let Some(&h) = self.materials.get(&mat_index) {
            return Ok(h);
        }
        let m = prim.material();
        let pbr = m.pbr_metallic_roughness();
        let f = pbr.base_color_factor();
        let texture = match pbr.base_color_texture() {
            Some(info) => self.image(info.texture().source().index())?,
            None => None,
        };
        let rough = pbr.roughness_factor().clamp(0.0, 1.0);
        let spec = 0.04 + 0.3 * (1.0 - rough) * (1.0 - rough);
        let mat = Material {
            name: format!("material{}", mat_index.map(|i| i as i64).unwrap_or(-1)),
            diffuse: [srgb_from_linear(f[0]), srgb_from_linear(f[1]), srgb_from_linear(f[2]), f[3].clamp(0.0, 1.0)],
            specular: [spec; 3],
            shininess: 4.0 + 200.0 * (1.0 - rough).powi(2),
            texture,
        };
        let h = self.b.material(mat);
        self.materials.insert(mat_index, h);
        Ok(h)
    }

    /// Image `index` decoded once (from a buffer view or a confined URI; a missing file or
    /// `skip_textures` gives none), within the textures-per-model limit.
    fn image(&mut self, index: usize) -> Result<Option<Arc<TextureImage>>, ImportError> {
        let (src, path, limits) = (self.src, self.path, self.limits);
        let images = &mut self.images;
        if let Some(t) = images.get(&index) {
            return Ok(t.clone());
        }
        if images.len() >= limits.max_textures_per_model {
            return Err(ImportError::TooMany { what: "textures in one model".into(), count: images.len() as u64 + 1, limit: limits.max_textures_per_model as u64 });
        }
        let img = self.doc.images().nth(index).ok_or_else(|| fmt_err(path, "bad image index"))?;
        if limits.skip_textures {
            images.insert(index, None);
            return Ok(None);
        }
        let data = match img.source() {
            gltf::image::Source::View { view, .. } => {
                let buf = &self.buffers[view.buffer().index()];
                let (o, l) = (view.offset(), view.length());
                buf.get(o..o + l).ok_or_else(|| fmt_err(path, "image view out of range"))?.to_vec()
            }
            gltf::image::Source::Uri { uri, .. } => match read_uri(src, self.folder, uri, limits) {
                Ok(d) => d,
                Err(ImportError::Missing(m)) => {
                    tracing::warn!("{path}: texture {m} missing");
                    images.insert(index, None);
                    return Ok(None);
                }
                Err(e) => return Err(e),
            },
        };
        let key = format!("{}!{path}#image{index}", src.describe());
        let t = Some(Arc::new(texture::decode(&format!("{path}#image{index}"), &key, &data, limits)?));
        images.insert(index, t.clone());
        Ok(t)
    }
}
