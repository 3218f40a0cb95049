//! The wgpu renderer: GPU meshes and textures (cached by key), a shadow-map pass, then one main
//! pass into its own multisampled colour + depth target, resolved into a texture that the CLI
//! reads back and the app blits into egui's pass. Its fixed state is built in `pipelines`, each
//! frame's uploads are described in `frame`, and the passes are recorded in `passes`.

mod frame;
mod passes;
mod pipelines;

use std::collections::HashMap;
use std::sync::Arc;

use eframe::wgpu;
use glam::Mat4;
use wgpu::util::DeviceExt;

use frame::{FrameUniform, ObjUniform};
use passes::FrameDraw;
use pipelines::{Layouts, Pipelines, ShadowMap};

use super::geometry::{self, LineVertex};
use super::pick::object_matrix;
use super::openings;
use super::walkway_map::WalkwayMap;
use super::{FrameInput, GhostBox, Style, srgb_to_linear};
use crate::catalog::{Catalog, Mesh, TextureImage, Vertex};
use crate::scene::Scene;

pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// [`COLOR_FORMAT`] without the sRGB decode: the same bytes, read as they are stored.
pub const ENCODED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Shadow-map side: ~6 mm texels over a 6 m room, affordable on software rasterizers.
pub const SHADOW_SIZE: u32 = 1024;
const MAX_AO: usize = 48;
/// sRGB colours: the door arcs, the walkway tint, the outline of unreachable pieces.
const ARC_COLOR: [f32; 4] = [0.16, 0.36, 0.78, 0.9];
const WALKWAY_COLOR: [f32; 4] = [0.2, 0.85, 0.4, 0.38];
const UNREACHABLE_COLOR: [f32; 4] = [0.95, 0.2, 0.85, 1.0];
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct MatUniform {
    diffuse: [f32; 4],
    specular: [f32; 4],
    flags: [f32; 4],
}

struct GpuPart {
    first: u32,
    count: u32,
    bind_group: wgpu::BindGroup,
    blend: bool,
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    parts: Vec<GpuPart>,
}

/// The render target: multisampled colour and depth, and the single-sample resolve texture.
struct Target {
    size: [u32; 2],
    msaa_color: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
    /// `resolve` seen as [`ENCODED_FORMAT`].
    encoded_view: wgpu::TextureView,
}

/// A growable vertex buffer rewritten every frame.
struct DynBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl DynBuffer {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages, capacity: u64) -> DynBuffer {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size: capacity, usage: usage | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        DynBuffer { buffer, capacity, usage, label }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        if bytes.len() as u64 > self.capacity {
            let cap = (bytes.len() as u64).next_power_of_two();
            *self = DynBuffer::new(device, self.label, self.usage, cap);
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// Timing and counts of the last frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct FrameStats {
    pub objects: usize,
    pub triangles: usize,
    pub draw_calls: usize,
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    sample_count: u32,
    layouts: Layouts,
    pipes: Pipelines,
    shadow: ShadowMap,
    frame_buf: wgpu::Buffer,
    frame_bg: wgpu::BindGroup,
    obj_buf: wgpu::Buffer,
    obj_bg: wgpu::BindGroup,
    obj_capacity: usize,
    obj_stride: u64,
    sampler: wgpu::Sampler,
    white: wgpu::TextureView,
    plain_material: wgpu::BindGroup,
    meshes: HashMap<String, GpuMesh>,
    textures: HashMap<String, wgpu::TextureView>,
    cube: GpuMesh,
    ground: wgpu::Buffer,
    floor: DynBuffer,
    walls: DynBuffer,
    lines: DynBuffer,
    overlay_lines: DynBuffer,
    floor_marks: DynBuffer,
    /// The walkway map of the last scene it was asked for (the judge is not re-run while
    /// only the camera moves).
    walkway_cache: Option<(Scene, WalkwayMap)>,
    target: Option<Target>,
    /// What the shadow map holds (a hash of room, placements and meshes): it does not depend
    /// on the camera, so orbiting re-uses it.
    shadow_key: Option<u64>,
    pub stats: FrameStats,
}

fn mat4(m: Mat4) -> [[f32; 4]; 4] {
    m.to_cols_array_2d()
}

fn linear(c: [f32; 4]) -> [f32; 4] {
    [srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]), c[3]]
}

impl Renderer {
    /// Builds pipelines for `sample_count` (1 or 4) samples.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, sample_count: u32) -> Renderer {
        let (device, queue) = (device.clone(), queue.clone());
        let frame_size = std::mem::size_of::<FrameUniform>() as u64;
        let obj_size = std::mem::size_of::<ObjUniform>() as u64;
        let align = device.limits().min_uniform_buffer_offset_alignment as u64;
        let obj_stride = obj_size.div_ceil(align) * align;
        let layouts = Layouts::new(&device, frame_size, obj_size, std::mem::size_of::<MatUniform>() as u64);
        let frame_buf = device.create_buffer(&wgpu::BufferDescriptor { label: Some("frame"), size: frame_size, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        let frame_bg = device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("frame"), layout: &layouts.frame, entries: &[wgpu::BindGroupEntry { binding: 0, resource: frame_buf.as_entire_binding() }] });
        let obj_capacity = 64;
        let (obj_buf, obj_bg) = Self::make_obj_buffer(&device, &layouts.obj, obj_capacity, obj_stride, obj_size);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("material"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let white = Self::upload_texture_raw(&device, &queue, "white", 1, 1, &[255, 255, 255, 255]);
        let plain_material = Self::material_bind_group(&device, &layouts.mat, &white, &sampler, MatUniform { diffuse: [0.7, 0.7, 0.7, 1.0], specular: [0.05, 0.05, 0.05, 16.0], flags: [0.0; 4] });
        let mut cube_b = crate::catalog::mesh::MeshBuilder::new();
        let m = cube_b.material(crate::catalog::Material::default());
        cube_b.cuboid(m, [-0.5; 3], [0.5; 3]);
        let cube = Self::upload_mesh_with(&device, &queue, &layouts.mat, &sampler, &white, &mut HashMap::new(), &cube_b.build());
        let ground = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("ground"),
            contents: bytemuck::cast_slice(&geometry::ground_vertices(40.0)),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let vb = wgpu::BufferUsages::VERTEX;
        Renderer {
            floor: DynBuffer::new(&device, "floor", vb, 4096),
            walls: DynBuffer::new(&device, "walls", vb, 16384),
            lines: DynBuffer::new(&device, "lines", vb, 16384),
            overlay_lines: DynBuffer::new(&device, "overlay lines", vb, 4096),
            floor_marks: DynBuffer::new(&device, "floor marks", vb, 16384),
            walkway_cache: None,
            pipes: Pipelines::new(&device, &layouts, sample_count),
            shadow: ShadowMap::new(&device, &layouts.shadow),
            layouts,
            device,
            queue,
            sample_count,
            frame_buf,
            frame_bg,
            obj_buf,
            obj_bg,
            obj_capacity,
            obj_stride,
            sampler,
            white,
            plain_material,
            meshes: HashMap::new(),
            textures: HashMap::new(),
            cube,
            ground,
            target: None,
            shadow_key: None,
            stats: FrameStats::default(),
        }
    }

    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    fn make_obj_buffer(device: &wgpu::Device, bgl: &wgpu::BindGroupLayout, capacity: usize, stride: u64, size: u64) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("objects"),
            size: capacity as u64 * stride,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("objects"),
            layout: bgl,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding { buffer: &buf, offset: 0, size: wgpu::BufferSize::new(size) }) }],
        });
        (buf, bg)
    }

    fn upload_texture_raw(device: &wgpu::Device, queue: &wgpu::Queue, label: &str, w: u32, h: u32, rgba: &[u8]) -> wgpu::TextureView {
        // CPU mip chain (box filter): textures are small, and minified furniture stays calm.
        let mut levels: Vec<(u32, u32, Vec<u8>)> = vec![(w, h, rgba.to_vec())];
        while let Some((lw, lh, data)) = levels.last() {
            if *lw == 1 && *lh == 1 {
                break;
            }
            let (nw, nh) = ((*lw / 2).max(1), (*lh / 2).max(1));
            let mut next = vec![0u8; (nw * nh * 4) as usize];
            for y in 0..nh {
                for x in 0..nw {
                    for c in 0..4 {
                        let mut acc = 0u32;
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let sx = (2 * x + dx).min(lw - 1);
                            let sy = (2 * y + dy).min(lh - 1);
                            acc += data[((sy * lw + sx) * 4 + c) as usize] as u32;
                        }
                        next[((y * nw + x) * 4 + c) as usize] = (acc / 4) as u8;
                    }
                }
            }
            levels.push((nw, nh, next));
        }
        let tex = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: levels.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        for (i, (lw, lh, data)) in levels.iter().enumerate() {
            queue.write_texture(
                wgpu::TexelCopyTextureInfo { texture: &tex, mip_level: i as u32, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
                data,
                wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(4 * lw), rows_per_image: Some(*lh) },
                wgpu::Extent3d { width: *lw, height: *lh, depth_or_array_layers: 1 },
            );
        }
        tex.create_view(&wgpu::TextureViewDescriptor::default())
    }

    fn material_bind_group(device: &wgpu::Device, bgl: &wgpu::BindGroupLayout, view: &wgpu::TextureView, sampler: &wgpu::Sampler, u: MatUniform) -> wgpu::BindGroup {
        let buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("material"), contents: bytemuck::bytes_of(&u), usage: wgpu::BufferUsages::UNIFORM });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("material"),
            layout: bgl,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: buf.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(view) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(sampler) },
            ],
        })
    }

    fn upload_mesh_with(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mat_bgl: &wgpu::BindGroupLayout,
        sampler: &wgpu::Sampler,
        white: &wgpu::TextureView,
        textures: &mut HashMap<String, wgpu::TextureView>,
        mesh: &Mesh,
    ) -> GpuMesh {
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("mesh vertices"), contents: bytemuck::cast_slice(&mesh.vertices), usage: wgpu::BufferUsages::VERTEX });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("mesh indices"), contents: bytemuck::cast_slice(&mesh.indices), usage: wgpu::BufferUsages::INDEX });
        let mut parts = Vec::new();
        for p in &mesh.parts {
            let m = &p.material;
            let view = m.texture.as_ref().map(|t| textures.entry(t.key.clone()).or_insert_with(|| upload_texture_image(device, queue, t)).clone());
            let u = MatUniform {
                diffuse: linear(m.diffuse),
                specular: [m.specular[0].clamp(0.0, 1.0) * 0.6, m.specular[1].clamp(0.0, 1.0) * 0.6, m.specular[2].clamp(0.0, 1.0) * 0.6, m.shininess.clamp(2.0, 256.0)],
                flags: [view.is_some() as u32 as f32, 0.0, 0.0, 0.0],
            };
            let bind_group = Self::material_bind_group(device, mat_bgl, view.as_ref().unwrap_or(white), sampler, u);
            let textured_alpha = m.texture.as_ref().is_some_and(|t| t.rgba.chunks_exact(4).any(|px| px[3] < 250));
            parts.push(GpuPart { first: p.first, count: p.count, bind_group, blend: m.diffuse[3] < 0.99 || textured_alpha });
        }
        GpuMesh { vertices, indices, parts }
    }

    fn ensure_mesh(&mut self, key: &str, mesh: &Arc<Mesh>) {
        if !self.meshes.contains_key(key) {
            let g = Self::upload_mesh_with(&self.device, &self.queue, &self.layouts.mat, &self.sampler, &self.white, &mut self.textures, mesh);
            self.meshes.insert(key.to_string(), g);
        }
    }

    /// Uploads the door or window mesh once (`catalog::standin::opening_mesh`).
    fn ensure_opening_mesh(&mut self, kind: crate::scene::OpeningKind) -> String {
        let key = openings::mesh_key(kind);
        if !self.meshes.contains_key(&key) {
            self.ensure_mesh(&key, &Arc::new(crate::catalog::standin::opening_mesh(kind)));
        }
        key
    }

    /// The walkway map of `scene`, computed again only when the scene changed.
    fn walkway_map(&mut self, scene: &Scene) -> &WalkwayMap {
        if !self.walkway_cache.as_ref().is_some_and(|(s, _)| s == scene) {
            self.walkway_cache = Some((scene.clone(), WalkwayMap::of(scene)));
        }
        &self.walkway_cache.as_ref().expect("filled above").1
    }

    fn ensure_target(&mut self, size: [u32; 2]) {
        if self.target.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d { width: size[0].max(1), height: size[1].max(1), depth_or_array_layers: 1 };
        let tex = |label: &str, format, samples, usage, view_formats: &[wgpu::TextureFormat]| {
            self.device.create_texture(&wgpu::TextureDescriptor { label: Some(label), size: extent, mip_level_count: 1, sample_count: samples, dimension: wgpu::TextureDimension::D2, format, usage, view_formats })
        };
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        let resolve = tex("scene colour", COLOR_FORMAT, 1, usage, &[ENCODED_FORMAT]);
        let msaa_color = (self.sample_count > 1).then(|| tex("scene colour msaa", COLOR_FORMAT, self.sample_count, wgpu::TextureUsages::RENDER_ATTACHMENT, &[]).create_view(&Default::default()));
        let depth = tex("scene depth", DEPTH_FORMAT, self.sample_count, wgpu::TextureUsages::RENDER_ATTACHMENT, &[]).create_view(&Default::default());
        let resolve_view = resolve.create_view(&Default::default());
        let encoded_view = resolve.create_view(&wgpu::TextureViewDescriptor { format: Some(ENCODED_FORMAT), ..Default::default() });
        self.target = Some(Target { size, msaa_color, depth, resolve, resolve_view, encoded_view });
    }

    /// The last frame's colour as its sRGB-encoded bytes (read as they are, not decoded): what
    /// a window whose surface is not sRGB shows 1:1, with no transfer function per pixel.
    pub fn output_encoded(&self) -> Option<&wgpu::TextureView> {
        self.target.as_ref().map(|t| &t.encoded_view)
    }

    /// The resolved colour of the last frame.
    pub fn output(&self) -> Option<(&wgpu::Texture, &wgpu::TextureView)> {
        self.target.as_ref().map(|t| (&t.resolve, &t.resolve_view))
    }

    /// Records one frame of `input` at `size` pixels into `encoder`.
    pub fn render(&mut self, encoder: &mut wgpu::CommandEncoder, input: &FrameInput, catalog: &Catalog, size: [u32; 2]) {
        let size = [size[0].max(1), size[1].max(1)];
        self.ensure_target(size);
        let eye = input.camera.eye();
        let object_meshes = self.object_meshes(input, catalog);
        let opening_draws = openings::opening_draws(&input.scene.room, eye);
        let opening_keys: Vec<String> = opening_draws.iter().map(|d| self.ensure_opening_mesh(d.kind)).collect();
        let ghosts = frame::sorted_ghosts(input, eye);
        let (slots, index) = frame::object_slots(input, &ghosts, &opening_draws);
        self.upload_slots(&slots);
        self.queue.write_buffer(&self.frame_buf, 0, bytemuck::bytes_of(&frame::frame_uniform(input, size)));
        let mut draw = FrameDraw { object_meshes, opening_keys, opening_faded: opening_draws.iter().map(|d| d.faded).collect(), slots: index, ghosts: ghosts.len(), floor: 0, solid_walls: 0, faded_walls: 0, marks: 0, lines: 0, overlay: 0 };
        self.upload_geometry(input, &ghosts, &mut draw);
        let mut stats = FrameStats { objects: input.scene.objects.len(), ..Default::default() };
        // The shadow pass is skipped when shadows are off (nothing samples the map), and when
        // the map already holds this room and these placements.
        let shadow_key = frame::shadow_key(&input.scene, &draw.object_meshes);
        if input.options.shadows && input.options.style == Style::Shaded && self.shadow_key != Some(shadow_key) {
            self.shadow_key = Some(shadow_key);
            self.shadow_pass(encoder, &draw, &mut stats);
        }
        self.main_pass(encoder, &draw, &mut stats);
        self.stats = stats;
    }

    /// The catalog mesh of every object, uploaded once each (none in the boxes style).
    fn object_meshes(&mut self, input: &FrameInput, catalog: &Catalog) -> Vec<String> {
        if input.options.style == Style::Boxes {
            return Vec::new();
        }
        let mut keys = Vec::with_capacity(input.scene.objects.len());
        for o in &input.scene.objects {
            let r = catalog.resolve_object(o);
            self.ensure_mesh(&r.key, &r.mesh);
            keys.push(r.key);
        }
        keys
    }

    /// Writes the object slots at the uniform stride, growing the buffer when they outgrow it.
    fn upload_slots(&mut self, slots: &[ObjUniform]) {
        if slots.len() > self.obj_capacity {
            self.obj_capacity = slots.len().next_power_of_two();
            let (b, g) = Self::make_obj_buffer(&self.device, &self.layouts.obj, self.obj_capacity, self.obj_stride, std::mem::size_of::<ObjUniform>() as u64);
            self.obj_buf = b;
            self.obj_bg = g;
        }
        let mut bytes = vec![0u8; slots.len() * self.obj_stride as usize];
        for (i, s) in slots.iter().enumerate() {
            let at = i * self.obj_stride as usize;
            bytes[at..at + std::mem::size_of::<ObjUniform>()].copy_from_slice(bytemuck::bytes_of(s));
        }
        self.queue.write_buffer(&self.obj_buf, 0, &bytes);
    }

    /// The frame's dynamic geometry (floor, walls, lines, floor marks), uploaded, with its
    /// vertex counts written into `draw`.
    fn upload_geometry(&mut self, input: &FrameInput, ghosts: &[GhostBox], draw: &mut FrameDraw) {
        let (scene, eye) = (&input.scene, input.camera.eye());
        let floor = geometry::floor_vertices(&scene.room);
        self.floor.write(&self.device, &self.queue, bytemuck::cast_slice(&floor));
        let (solid, faded) = geometry::wall_vertices(&scene.room, eye);
        let mut wall_bytes: Vec<Vertex> = solid.clone();
        wall_bytes.extend_from_slice(&faded);
        self.walls.write(&self.device, &self.queue, bytemuck::cast_slice(&wall_bytes));
        let (mut lines, mut overlay) = object_lines(input, ghosts);
        let mut marks: Vec<LineVertex> = Vec::new();
        if input.options.walkways {
            let map = self.walkway_map(scene);
            map.tint_triangles(WALKWAY_COLOR, &mut marks);
            for o in map.unreachable.iter().filter_map(|id| scene.get(id)) {
                geometry::box_edges(&object_matrix(o), UNREACHABLE_COLOR, &mut lines);
            }
        }
        if input.options.door_arcs {
            openings::door_arc_triangles(&scene.room, ARC_COLOR, &mut marks);
        }
        for l in lines.iter_mut().chain(overlay.iter_mut()).chain(marks.iter_mut()) {
            l.color = linear(l.color);
        }
        self.floor_marks.write(&self.device, &self.queue, bytemuck::cast_slice(&marks));
        self.lines.write(&self.device, &self.queue, bytemuck::cast_slice(&lines));
        self.overlay_lines.write(&self.device, &self.queue, bytemuck::cast_slice(&overlay));
        let n = |v: usize| v as u32;
        (draw.floor, draw.solid_walls, draw.faded_walls) = (n(floor.len()), n(solid.len()), n(faded.len()));
        (draw.marks, draw.lines, draw.overlay) = (n(marks.len()), n(lines.len()), n(overlay.len()));
    }

    /// Forces the next frame to redraw the shadow map (benchmarks of a changing scene).
    pub fn invalidate_shadows(&mut self) {
        self.shadow_key = None;
    }

    /// Drops cached GPU meshes (after the catalog changed).
    pub fn clear_cache(&mut self) {
        self.meshes.clear();
        self.textures.clear();
    }
}

/// The edges drawn on objects: flagged pieces and ghost boxes (depth-tested), and the
/// selection with its front arrow (on top), in sRGB colours.
fn object_lines(input: &FrameInput, ghosts: &[GhostBox]) -> (Vec<LineVertex>, Vec<LineVertex>) {
    let (mut lines, mut overlay) = (Vec::new(), Vec::new());
    for o in &input.scene.objects {
        let m = object_matrix(o);
        if input.flagged.iter().any(|f| f == &o.id) {
            geometry::box_edges(&m, [1.0, 0.12, 0.08, 0.9], &mut lines);
        }
        if input.selected.as_deref() == Some(o.id.as_str()) {
            geometry::box_edges(&m, [1.0, 0.62, 0.1, 1.0], &mut overlay);
            if input.options.arrows {
                geometry::front_arrow(&m, [1.0, 0.62, 0.1, 1.0], &mut overlay);
            }
        }
    }
    for g in ghosts {
        let c = [g.color[0], g.color[1], g.color[2], (g.color[3] + 0.35).min(1.0)];
        geometry::box_edges(&object_matrix(&frame::ghost_object(g, false)), linear(c), &mut lines);
    }
    (lines, overlay)
}

fn upload_texture_image(device: &wgpu::Device, queue: &wgpu::Queue, t: &TextureImage) -> wgpu::TextureView {
    Renderer::upload_texture_raw(device, queue, &t.key, t.width, t.height, &t.rgba)
}
