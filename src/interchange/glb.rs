//! A room as one binary glTF 2.0 file (`.glb`) for Blender, game engines and web viewers: the
//! floor and walls (holed for the doors and windows), every object's mesh (catalog, imported or
//! stand-in) placed by a node named by its id, each door and window's frame in its hole by a
//! node named by the opening's id, materials with their textures, y up, metres. Each object
//! node's `extras` hold its category, description, asset and scene-graph relations, each
//! opening node's the opening; the scene's `extras` hold the room (docs/FORMATS.md, "glTF
//! scenes").
//! [`read_boxes`] reads the object boxes back (the round trip the tests check).

use std::collections::HashMap;
use std::path::Path;

use serde_json::{Value, json};

use crate::catalog::{Catalog, Material, Mesh, Vertex};
use crate::scene::{Object, Opening, OpeningKind, Scene};

/// What the export wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GlbReport {
    pub objects: usize,
    /// Door and window nodes.
    pub openings: usize,
    pub meshes: usize,
    pub textures: usize,
    pub bytes: usize,
}

impl std::fmt::Display for GlbReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} objects, {} doors and windows, {} meshes, {} textures, {} KB", self.objects, self.openings, self.meshes, self.textures, self.bytes.div_ceil(1024))
    }
}

/// Relations kept in each object's `extras`: those to its nearest objects (a room of a
/// thousand objects has a million relations, which would make the file hundreds of MB).
pub const MAX_RELATIONS_PER_OBJECT: usize = 8;

/// Writes `scene` as a `.glb`, atomically, after reading the bytes back: every object must
/// come back as a box with its id, class, centre and size (else an error, and nothing is
/// written).
pub fn export(scene: &Scene, catalog: &Catalog, out: &Path) -> std::io::Result<GlbReport> {
    let (bytes, report) = to_glb(scene, catalog)?;
    verify(&bytes, scene).map_err(|m| std::io::Error::other(format!("the glTF export does not read back as the scene, so nothing was written: {m}")))?;
    crate::atomic_file::write_atomic(out, &bytes).map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", out.display())))?;
    Ok(report)
}

/// The `.glb` bytes of a scene.
pub fn to_glb(scene: &Scene, catalog: &Catalog) -> std::io::Result<(Vec<u8>, GlbReport)> {
    let mut b = Builder::default();
    let mut nodes = Vec::new();
    if let Some(floor) = b.mesh("floor", &shell_mesh(crate::scene::shell::floor_vertices(&scene.room), [0.78, 0.72, 0.62, 1.0]))? {
        nodes.push(json!({"name": "floor", "mesh": floor}));
    }
    let eye = glam::Vec3::new(0.0, scene.room.height() / 2.0, 0.0);
    let (solid, faded) = crate::scene::shell::wall_vertices(&scene.room, eye);
    if let Some(walls) = b.mesh("walls", &shell_mesh([solid, faded].concat(), [0.93, 0.92, 0.9, 1.0]))? {
        nodes.push(json!({"name": "walls", "mesh": walls}));
    }
    let relations = nearest_relations(scene);
    let mut by_key: HashMap<String, Option<usize>> = HashMap::new();
    for (i, o) in scene.objects.iter().enumerate() {
        let resolved = catalog.resolve_object(o);
        let mesh = match by_key.get(&resolved.key) {
            Some(&m) => m,
            None => {
                let m = b.mesh(&resolved.key, &resolved.mesh)?;
                by_key.insert(resolved.key.clone(), m);
                m
            }
        };
        nodes.push(object_node(o, mesh, relations[i].clone()));
    }
    let openings = opening_nodes(&mut b, scene)?;
    let opening_count = openings.len();
    nodes.extend(openings);
    let room = json!({"type": scene.room.room_type, "size": scene.room.size, "floor": scene.room.floor_polygon(), "openings": scene.room.openings});
    let doc = json!({
        "asset": {"version": "2.0", "generator": concat!("EditRoom ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"name": "room", "nodes": (0..nodes.len()).collect::<Vec<_>>(), "extras": {"format": "editroom-scene", "version": 1, "room": room}}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": b.materials,
        "textures": b.textures,
        "images": b.images,
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    let bytes = container(&doc, &b.bin);
    let report = GlbReport { objects: scene.objects.len(), openings: opening_count, meshes: doc["meshes"].as_array().map_or(0, Vec::len), textures: doc["images"].as_array().map_or(0, Vec::len), bytes: bytes.len() };
    Ok((bytes, report))
}

/// Each object's scene-graph relations to its [`MAX_RELATIONS_PER_OBJECT`] nearest objects.
fn nearest_relations(scene: &Scene) -> Vec<Vec<Value>> {
    let graph = crate::scene::graph::SceneGraph::build(scene);
    let mut by_subject: Vec<Vec<(f32, Value)>> = vec![Vec::new(); scene.objects.len()];
    for e in graph.edges() {
        let (a, b) = (&scene.objects[e.subject], &scene.objects[e.object]);
        let d = (a.position[0] - b.position[0]).hypot(a.position[2] - b.position[2]);
        by_subject[e.subject].push((d, json!({"relation": e.relation, "object": b.id})));
    }
    by_subject
        .into_iter()
        .map(|mut r| {
            r.sort_by(|x, y| x.0.total_cmp(&y.0));
            r.into_iter().take(MAX_RELATIONS_PER_OBJECT).map(|(_, v)| v).collect()
        })
        .collect()
}

/// The written file read back with [`read_boxes`]: every object, in order, with its id,
/// class, centre and size within a millimetre.
fn verify(bytes: &[u8], scene: &Scene) -> Result<(), String> {
    let boxes = read_boxes(bytes)?;
    if boxes.len() != scene.objects.len() {
        return Err(format!("{} object boxes read back for {} objects", boxes.len(), scene.objects.len()));
    }
    let close = |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-3);
    for b in &boxes {
        let o = scene.get(&b.id).ok_or_else(|| format!("a box reads back with the id \"{}\", which the scene does not have", crate::scene::io::printable(&b.id)))?;
        if b.category != o.category.name() || !close(b.position, o.position) || !close(b.size, o.size) {
            return Err(format!("{} reads back as a {} at {:?} m, {:?} m large", o.id, b.category, b.position, b.size));
        }
    }
    Ok(())
}

/// One node per door or window on an edge of the floor, named by its id: the kind's mesh
/// (written once, shared) in its hole (`scene::shell::opening_placement`), the opening itself
/// in its `extras` (no `category`, so [`read_boxes`] passes it by).
fn opening_nodes(b: &mut Builder, scene: &Scene) -> std::io::Result<Vec<Value>> {
    let floor = scene.room.floor_polygon();
    let mut mesh_of: HashMap<OpeningKind, Option<usize>> = HashMap::new();
    let mut nodes = Vec::new();
    for o in &scene.room.openings {
        let Some(p) = crate::scene::shell::opening_placement(o, &floor) else { continue };
        let mesh = match mesh_of.get(&o.kind) {
            Some(&m) => m,
            None => {
                let m = b.mesh(&format!("opening-{}", o.kind.name()), &crate::catalog::standin::opening_mesh(o.kind))?;
                *mesh_of.entry(o.kind).or_insert(m)
            }
        };
        nodes.push(opening_node(o, &p, mesh));
    }
    Ok(nodes)
}

fn opening_node(o: &Opening, p: &crate::scene::shell::Placement, mesh: Option<usize>) -> Value {
    let mut node = json!({
        "name": o.id,
        "translation": p.translation,
        "rotation": p.rotation().to_array(),
        "scale": p.scale,
        "extras": {"opening": o},
    });
    if let Some(m) = mesh {
        node["mesh"] = json!(m);
    }
    node
}

fn object_node(o: &Object, mesh: Option<usize>, relations: Vec<Value>) -> Value {
    let half = o.yaw.to_radians() / 2.0;
    let mut node = json!({
        "name": o.id,
        "translation": o.position,
        "rotation": [0.0, half.sin(), 0.0, half.cos()],
        "scale": o.size,
        "extras": {"id": o.id, "category": o.category, "description": o.description, "asset": o.asset, "yaw": o.yaw, "relations": relations},
    });
    if let Some(m) = mesh {
        node["mesh"] = json!(m);
    }
    node
}

/// Floor or wall triangles (unindexed) as a one-material mesh.
fn shell_mesh(vertices: Vec<Vertex>, color: [f32; 4]) -> Mesh {
    let count = vertices.len() as u32;
    Mesh { vertices, indices: (0..count).collect(), parts: vec![crate::catalog::mesh::Part { material: Material::color("shell", [color[0], color[1], color[2]]), first: 0, count }] }
}

/// The GLB container: header, JSON chunk (space-padded), BIN chunk (zero-padded).
fn container(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).expect("a JSON value serializes");
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// The binary buffer and the glTF arrays that point into it.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    textures: Vec<Value>,
    images: Vec<Value>,
    /// Texture key → texture index (a texture shared by parts is stored once).
    texture_of: HashMap<String, usize>,
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

impl Builder {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    fn floats<const N: usize>(&mut self, data: &[[f32; N]], kind: &str, bounds: bool) -> usize {
        let bytes: Vec<u8> = data.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(ARRAY_BUFFER));
        let mut a = json!({"bufferView": view, "componentType": FLOAT, "count": data.len(), "type": kind});
        if bounds {
            let (mut lo, mut hi) = ([f32::MAX; N], [f32::MIN; N]);
            for p in data {
                for k in 0..N {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            a["min"] = json!(lo.to_vec());
            a["max"] = json!(hi.to_vec());
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn indices(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        self.accessors.push(json!({"bufferView": view, "componentType": UNSIGNED_INT, "count": data.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }

    /// One glTF mesh: shared vertex attributes, one primitive per part; none for a mesh
    /// without a triangle (glTF allows no empty accessors or meshes without primitives).
    fn mesh(&mut self, name: &str, mesh: &Mesh) -> std::io::Result<Option<usize>> {
        if mesh.vertices.is_empty() || !mesh.parts.iter().any(|p| p.count >= 3) {
            return Ok(None);
        }
        let positions: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.position).collect();
        let normals: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| unit_normal(v.normal)).collect();
        let uvs: Vec<[f32; 2]> = mesh.vertices.iter().map(|v| v.uv).collect();
        let textured = mesh.parts.iter().any(|p| p.material.texture.is_some());
        let pos = self.floats(&positions, "VEC3", true);
        let nor = self.floats(&normals, "VEC3", false);
        let uv = textured.then(|| self.floats(&uvs, "VEC2", false));
        let mut primitives = Vec::new();
        for part in mesh.parts.iter().filter(|p| p.count >= 3) {
            let idx = self.indices(&mesh.indices[part.first as usize..(part.first + part.count) as usize]);
            let material = self.material(&part.material)?;
            let mut attributes = json!({"POSITION": pos, "NORMAL": nor});
            if let Some(uv) = uv.filter(|_| part.material.texture.is_some()) {
                attributes["TEXCOORD_0"] = json!(uv);
            }
            primitives.push(json!({"attributes": attributes, "indices": idx, "material": material, "mode": 4}));
        }
        self.meshes.push(json!({"name": name, "primitives": primitives}));
        Ok(Some(self.meshes.len() - 1))
    }

    fn material(&mut self, m: &Material) -> std::io::Result<usize> {
        // Our colours are sRGB (as Sweet Home 3D and OBJ files give them); glTF's are linear.
        let d = m.diffuse;
        let mut pbr = json!({"baseColorFactor": [linear(d[0]), linear(d[1]), linear(d[2]), d[3].clamp(0.0, 1.0)], "metallicFactor": 0.0, "roughnessFactor": 0.8});
        if let Some(t) = &m.texture {
            pbr["baseColorTexture"] = json!({"index": self.texture(t)?});
            pbr["baseColorFactor"] = json!([1.0, 1.0, 1.0, d[3].clamp(0.0, 1.0)]);
        }
        let mut mat = json!({"name": m.name, "pbrMetallicRoughness": pbr, "doubleSided": true});
        if d[3] < 0.999 {
            mat["alphaMode"] = json!("BLEND");
        }
        self.materials.push(mat);
        Ok(self.materials.len() - 1)
    }

    fn texture(&mut self, t: &crate::catalog::mesh::TextureImage) -> std::io::Result<usize> {
        if let Some(&i) = self.texture_of.get(&t.key) {
            return Ok(i);
        }
        let mut png = Vec::new();
        image::RgbaImage::from_raw(t.width, t.height, t.rgba.clone())
            .ok_or_else(|| std::io::Error::other(format!("texture {}: {} bytes for {}×{}", t.key, t.rgba.len(), t.width, t.height)))?
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(std::io::Error::other)?;
        let view = self.view(&png, None);
        self.images.push(json!({"bufferView": view, "mimeType": "image/png"}));
        self.textures.push(json!({"sampler": 0, "source": self.images.len() - 1}));
        self.texture_of.insert(t.key.clone(), self.textures.len() - 1);
        Ok(self.textures.len() - 1)
    }
}

fn linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.040_45 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// glTF normals must be unit length; a missing (zero) normal points up.
fn unit_normal(n: [f32; 3]) -> [f32; 3] {
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l.is_finite() && l > 1e-6 { [n[0] / l, n[1] / l, n[2] / l] } else { [0.0, 1.0, 0.0] }
}

/// An object box read back from a `.glb` written by [`to_glb`]: from the node's transform
/// applied to its mesh's bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct GlbBox {
    pub id: String,
    pub category: String,
    pub position: [f32; 3],
    pub size: [f32; 3],
    pub yaw: f32,
}

/// The object boxes of a `.glb` (nodes whose extras name a category).
pub fn read_boxes(bytes: &[u8]) -> Result<Vec<GlbBox>, String> {
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| e.to_string())?;
    // Names and extras from the JSON chunk itself (the gltf crate is built without them).
    let glb = gltf::Glb::from_slice(bytes).map_err(|e| e.to_string())?;
    let raw: Value = serde_json::from_slice(&glb.json).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for node in gltf.document.nodes() {
        let json = &raw["nodes"][node.index()];
        let (Some(category), Some(mesh)) = (json["extras"]["category"].as_str(), node.mesh()) else { continue };
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in mesh.primitives() {
            let b = p.bounding_box();
            for k in 0..3 {
                lo[k] = lo[k].min(b.min[k]);
                hi[k] = hi[k].max(b.max[k]);
            }
        }
        let (t, r, s) = node.transform().decomposed();
        let yaw = 2.0 * r[1].atan2(r[3]);
        out.push(GlbBox {
            id: json["name"].as_str().unwrap_or("").to_string(),
            category: category.to_string(),
            position: [t[0] + s[0] * (lo[0] + hi[0]) / 2.0 * yaw.cos() + s[2] * (lo[2] + hi[2]) / 2.0 * yaw.sin(), t[1] + s[1] * (lo[1] + hi[1]) / 2.0, t[2] - s[0] * (lo[0] + hi[0]) / 2.0 * yaw.sin() + s[2] * (lo[2] + hi[2]) / 2.0 * yaw.cos()],
            size: [s[0] * (hi[0] - lo[0]), s[1] * (hi[1] - lo[1]), s[2] * (hi[2] - lo[2])],
            yaw: yaw.to_degrees(),
        });
    }
    Ok(out)
}
