//! The wgpu renderer: GPU meshes and textures (cached by key), a shadow-map pass, then one main
//! pass into its own multisampled colour + depth target, resolved into a texture that the CLI
//! reads back and the app blits into egui's pass.

use std::collections::HashMap;
use std::sync::Arc;

use eframe::wgpu;
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

use super::geometry::{self, LineVertex};
use super::pick::object_matrix;
use super::openings::{self, OpeningDraw};
use super::walkway_map::WalkwayMap;
use super::{FrameInput, Style, srgb_to_linear};
use crate::catalog::{Catalog, Mesh, TextureImage, Vertex};
use crate::scene::Scene;

pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// [`COLOR_FORMAT`] without the sRGB decode: the same bytes, read as they are stored.
pub const ENCODED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Shadow-map side: ~6 mm texels over a 6 m room, affordable on software rasterizers.
pub const SHADOW_SIZE: u32 = 1024;
const MAX_AO: usize = 48;
const BACKGROUND: wgpu::Color = wgpu::Color { r: 0.055, g: 0.06, b: 0.07, a: 1.0 };
/// sRGB colours: the door arcs, the walkway tint, the outline of unreachable pieces.
const ARC_COLOR: [f32; 4] = [0.16, 0.36, 0.78, 0.9];
const WALKWAY_COLOR: [f32; 4] = [0.2, 0.85, 0.4, 0.38];
const UNREACHABLE_COLOR: [f32; 4] = [0.95, 0.2, 0.85, 1.0];
/// How opaque a door or window is in a cut-away wall (the wall itself: 0.13).
const FADED_OPENING_ALPHA: f32 = 0.25;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    light_view_proj: [[f32; 4]; 4],
    camera_pos: [f32; 4],
    light_dir: [f32; 4],
    style: [f32; 4],
    ao: [[f32; 4]; 2 * MAX_AO],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ObjUniform {
    model: [[f32; 4]; 4],
    normal_m: [[f32; 4]; 4],
    tint: [f32; 4],
    flat_color: [f32; 4],
    params: [f32; 4],
}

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
    frame_buf: wgpu::Buffer,
    frame_bg: wgpu::BindGroup,
    obj_bgl: wgpu::BindGroupLayout,
    obj_buf: wgpu::Buffer,
    obj_bg: wgpu::BindGroup,
    obj_capacity: usize,
    obj_stride: u64,
    mat_bgl: wgpu::BindGroupLayout,
    shadow_bg: wgpu::BindGroup,
    shadow_view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    white: wgpu::TextureView,
    plain_material: wgpu::BindGroup,
    mesh_pipe: wgpu::RenderPipeline,
    mesh_blend_pipe: wgpu::RenderPipeline,
    shadow_pipe: wgpu::RenderPipeline,
    floor_pipe: wgpu::RenderPipeline,
    ground_pipe: wgpu::RenderPipeline,
    wall_pipe: wgpu::RenderPipeline,
    wall_faded_pipe: wgpu::RenderPipeline,
    ghost_pipe: wgpu::RenderPipeline,
    line_pipe: wgpu::RenderPipeline,
    overlay_line_pipe: wgpu::RenderPipeline,
    /// Flat coloured triangles on the floor (door arcs, the walkway tint), depth-tested.
    floor_mark_pipe: wgpu::RenderPipeline,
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

fn uniform_entry(binding: u32, dynamic: bool, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: dynamic, min_binding_size: wgpu::BufferSize::new(size) },
        count: None,
    }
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
        let device = device.clone();
        let queue = queue.clone();
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("editroom scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let frame_size = std::mem::size_of::<FrameUniform>() as u64;
        let obj_size = std::mem::size_of::<ObjUniform>() as u64;
        let align = device.limits().min_uniform_buffer_offset_alignment as u64;
        let obj_stride = obj_size.div_ceil(align) * align;

        let frame_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("frame"), entries: &[uniform_entry(0, false, frame_size)] });
        let obj_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("object"), entries: &[uniform_entry(0, true, obj_size)] });
        let mat_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material"),
            entries: &[
                uniform_entry(0, false, std::mem::size_of::<MatUniform>() as u64),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry { binding: 2, visibility: wgpu::ShaderStages::FRAGMENT, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
            ],
        });
        let shadow_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry { binding: 1, visibility: wgpu::ShaderStages::FRAGMENT, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison), count: None },
            ],
        });

        let frame_buf = device.create_buffer(&wgpu::BufferDescriptor { label: Some("frame"), size: frame_size, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        let frame_bg = device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("frame"), layout: &frame_bgl, entries: &[wgpu::BindGroupEntry { binding: 0, resource: frame_buf.as_entire_binding() }] });
        let obj_capacity = 64;
        let (obj_buf, obj_bg) = Self::make_obj_buffer(&device, &obj_bgl, obj_capacity, obj_stride, obj_size);

        let shadow_tex = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d { width: SHADOW_SIZE, height: SHADOW_SIZE, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let shadow_view = shadow_tex.create_view(&wgpu::TextureViewDescriptor::default());
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let shadow_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout: &shadow_bgl,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&shadow_view) }, wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&shadow_sampler) }],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("material"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });

        let main_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("main"),
            bind_group_layouts: &[Some(&frame_bgl), Some(&obj_bgl), Some(&mat_bgl), Some(&shadow_bgl)],
            immediate_size: 0,
        });
        let shadow_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("shadow"), bind_group_layouts: &[Some(&frame_bgl), Some(&obj_bgl)], immediate_size: 0 });
        let line_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("lines"), bind_group_layouts: &[Some(&frame_bgl)], immediate_size: 0 });

        let vertex_layout = Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2],
        });
        let line_layout_v = Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
        });
        let ms = wgpu::MultisampleState { count: sample_count, mask: !0, alpha_to_coverage_enabled: false };
        let depth = |write: bool, compare: wgpu::CompareFunction| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let pipe = |label: &str, fs: &str, blend: bool, write: bool, cull: Option<wgpu::Face>, compare: wgpu::CompareFunction| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&main_layout),
                vertex: wgpu::VertexState { module: &shader, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: std::slice::from_ref(&vertex_layout) },
                primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, cull_mode: cull, ..Default::default() },
                depth_stencil: Some(depth(write, compare)),
                multisample: ms,
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING), write_mask: wgpu::ColorWrites::ALL })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let less = wgpu::CompareFunction::Less;
        let mesh_pipe = pipe("mesh", "fs_mesh", false, true, None, less);
        let mesh_blend_pipe = pipe("mesh blend", "fs_mesh", true, false, None, less);
        let floor_pipe = pipe("floor", "fs_floor", false, true, None, less);
        let ground_pipe = pipe("ground", "fs_ground", false, true, None, less);
        let wall_pipe = pipe("wall", "fs_wall", false, true, None, less);
        let wall_faded_pipe = pipe("wall faded", "fs_wall", true, false, None, less);
        let ghost_pipe = pipe("ghost", "fs_ghost", true, false, Some(wgpu::Face::Back), less);
        let shadow_pipe = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&shadow_layout),
            vertex: wgpu::VertexState { module: &shader, entry_point: Some("vs_shadow"), compilation_options: Default::default(), buffers: std::slice::from_ref(&vertex_layout) },
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                bias: wgpu::DepthBiasState { constant: 2, slope_scale: 2.0, clamp: 0.0 },
                ..depth(true, wgpu::CompareFunction::LessEqual)
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        let line_pipe_of = |label: &str, compare: wgpu::CompareFunction, topology: wgpu::PrimitiveTopology| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&line_layout),
                vertex: wgpu::VertexState { module: &shader, entry_point: Some("vs_line"), compilation_options: Default::default(), buffers: std::slice::from_ref(&line_layout_v) },
                primitive: wgpu::PrimitiveState { topology, ..Default::default() },
                depth_stencil: Some(depth(false, compare)),
                multisample: ms,
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_line"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend: Some(wgpu::BlendState::ALPHA_BLENDING), write_mask: wgpu::ColorWrites::ALL })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let lines = wgpu::PrimitiveTopology::LineList;
        let line_pipe = line_pipe_of("lines", wgpu::CompareFunction::LessEqual, lines);
        let overlay_line_pipe = line_pipe_of("overlay lines", wgpu::CompareFunction::Always, lines);
        let floor_mark_pipe = line_pipe_of("floor marks", wgpu::CompareFunction::LessEqual, wgpu::PrimitiveTopology::TriangleList);

        let white = Self::upload_texture_raw(&device, &queue, "white", 1, 1, &[255, 255, 255, 255]);
        let plain_material = Self::material_bind_group(&device, &mat_bgl, &white, &sampler, MatUniform { diffuse: [0.7, 0.7, 0.7, 1.0], specular: [0.05, 0.05, 0.05, 16.0], flags: [0.0; 4] });

        let mut cube_b = crate::catalog::mesh::MeshBuilder::new();
        let m = cube_b.material(crate::catalog::Material::default());
        cube_b.cuboid(m, [-0.5; 3], [0.5; 3]);
        let cube_mesh = cube_b.build();
        let cube = Self::upload_mesh_with(&device, &queue, &mat_bgl, &sampler, &white, &mut HashMap::new(), &cube_mesh);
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
            device,
            queue,
            sample_count,
            frame_buf,
            frame_bg,
            obj_bgl,
            obj_buf,
            obj_bg,
            obj_capacity,
            obj_stride,
            mat_bgl,
            shadow_bg,
            shadow_view,
            sampler,
            white,
            plain_material,
            mesh_pipe,
            mesh_blend_pipe,
            shadow_pipe,
            floor_pipe,
            ground_pipe,
            wall_pipe,
            wall_faded_pipe,
            ghost_pipe,
            line_pipe,
            overlay_line_pipe,
            floor_mark_pipe,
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
            let g = Self::upload_mesh_with(&self.device, &self.queue, &self.mat_bgl, &self.sampler, &self.white, &mut self.textures, mesh);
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

    /// Draws the parts of mesh `key` that `keep` selects with the object slot at `offset`.
    fn draw_parts(&self, pass: &mut wgpu::RenderPass<'_>, key: &str, offset: u32, keep: impl Fn(&GpuPart) -> bool, stats: &mut FrameStats) {
        let g = &self.meshes[key];
        if !g.parts.iter().any(&keep) {
            return;
        }
        pass.set_bind_group(1, &self.obj_bg, &[offset]);
        pass.set_vertex_buffer(0, g.vertices.slice(..));
        pass.set_index_buffer(g.indices.slice(..), wgpu::IndexFormat::Uint32);
        for p in g.parts.iter().filter(|p| keep(p)) {
            pass.set_bind_group(2, &p.bind_group, &[]);
            pass.draw_indexed(p.first..p.first + p.count, 0, 0..1);
            stats.draw_calls += 1;
            stats.triangles += p.count as usize / 3;
        }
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
        let scene = &input.scene;
        let style = input.options.style;
        let cam = &input.camera;
        let eye = cam.eye();

        // Resolve and upload meshes.
        let mut object_meshes: Vec<String> = Vec::with_capacity(scene.objects.len());
        if style != Style::Boxes {
            for o in &scene.objects {
                let r = catalog.resolve_object(o);
                self.ensure_mesh(&r.key, &r.mesh);
                object_meshes.push(r.key);
            }
        }
        let opening_draws = openings::opening_draws(&scene.room, eye);
        let opening_keys: Vec<String> = opening_draws.iter().map(|d| self.ensure_opening_mesh(d.kind)).collect();

        // Object slots: objects, floor, ground, solid walls, faded walls, ghosts, openings.
        let mut slots: Vec<ObjUniform> = Vec::new();
        let ident = ObjUniform { model: mat4(Mat4::IDENTITY), normal_m: mat4(Mat4::IDENTITY), tint: [0.0; 4], flat_color: [1.0; 4], params: [0.0, 0.0, 1.0, 0.0] };
        for o in &scene.objects {
            let m = object_matrix(o);
            let nm = m.inverse().transpose();
            let flagged = input.flagged.iter().any(|f| f == &o.id);
            let selected = input.selected.as_deref() == Some(o.id.as_str());
            let c = super::category_color(o.category);
            slots.push(ObjUniform {
                model: mat4(m),
                normal_m: mat4(nm),
                tint: if flagged { [0.85, 0.08, 0.05, 0.45] } else { [0.0; 4] },
                flat_color: linear([c[0], c[1], c[2], 1.0]),
                params: [selected as u32 as f32, 0.0, 1.0, 0.0],
            });
        }
        let floor_slot = slots.len();
        slots.push(ObjUniform { params: [0.0, 1.0, 1.0, 0.0], ..ident });
        let ground_slot = slots.len();
        slots.push(ObjUniform { params: [0.0, 2.0, 1.0, 0.0], ..ident });
        let wall_slot = slots.len();
        slots.push(ident);
        let faded_slot = slots.len();
        slots.push(ObjUniform { params: [0.0, 0.0, 0.13, 0.0], ..ident });
        let ghost_base = slots.len();
        let mut ghosts: Vec<super::GhostBox> = input.ghosts.clone();
        if style == Style::Boxes {
            ghosts.extend(scene.objects.iter().map(|o| super::GhostBox::of(o, 0.55)));
        }
        // Back to front, so overlapping translucent boxes blend in order.
        ghosts.sort_by(|a, b| {
            let da = (Vec3::from(a.position) - eye).length_squared();
            let db = (Vec3::from(b.position) - eye).length_squared();
            db.partial_cmp(&da).unwrap_or(std::cmp::Ordering::Equal)
        });
        for g in &ghosts {
            let o = crate::scene::Object {
                id: String::new(),
                category: crate::scene::Category::Cabinet,
                description: String::new(),
                asset: None,
                position: g.position,
                size: g.size.map(|s| s.max(1e-3)),
                yaw: g.yaw,
            };
            let m = object_matrix(&o);
            slots.push(ObjUniform { model: mat4(m), normal_m: mat4(m.inverse().transpose()), tint: [0.0; 4], flat_color: linear(g.color), params: [0.0; 4] });
        }
        let opening_base = slots.len();
        slots.extend(opening_draws.iter().map(opening_slot));
        if slots.len() > self.obj_capacity {
            self.obj_capacity = slots.len().next_power_of_two();
            let (b, g) = Self::make_obj_buffer(&self.device, &self.obj_bgl, self.obj_capacity, self.obj_stride, std::mem::size_of::<ObjUniform>() as u64);
            self.obj_buf = b;
            self.obj_bg = g;
        }
        let mut bytes = vec![0u8; slots.len() * self.obj_stride as usize];
        for (i, s) in slots.iter().enumerate() {
            let at = i * self.obj_stride as usize;
            bytes[at..at + std::mem::size_of::<ObjUniform>()].copy_from_slice(bytemuck::bytes_of(s));
        }
        self.queue.write_buffer(&self.obj_buf, 0, &bytes);

        // Frame uniform: camera, sun, style, contact-shadow footprints.
        let view_proj = cam.view_proj(size[0] as f32, size[1] as f32);
        let light_dir = Vec3::new(-0.5, 1.0, 0.4).normalize();
        let poly = scene.room.floor_polygon();
        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
        for p in &poly {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let h = scene.room.height();
        let centre = Vec3::new((lo[0] + hi[0]) / 2.0, h / 2.0, (lo[1] + hi[1]) / 2.0);
        let radius = (Vec3::new(hi[0] - lo[0], h, hi[1] - lo[1]).length() / 2.0 + 0.3).max(1.0);
        let light_view = Mat4::look_at_rh(centre + light_dir * radius * 2.0, centre, Vec3::Y);
        let light_proj = Mat4::orthographic_rh(-radius, radius, -radius, radius, 0.05, radius * 4.0);
        let light_view_proj = light_proj * light_view;
        let mut ao = [[0f32; 4]; 2 * MAX_AO];
        let mut n_ao = 0;
        if style == Style::Shaded {
            for o in scene.objects.iter().filter(|o| o.bottom() < 0.05) {
                if n_ao == MAX_AO {
                    break;
                }
                let r = o.yaw.to_radians();
                ao[2 * n_ao] = [o.position[0], o.position[2], o.size[0] / 2.0, o.size[2] / 2.0];
                ao[2 * n_ao + 1] = [r.cos(), r.sin(), 0.0, 0.0];
                n_ao += 1;
            }
        }
        let shadows = input.options.shadows && style == Style::Shaded;
        let fu = FrameUniform {
            view_proj: mat4(view_proj),
            light_view_proj: mat4(light_view_proj),
            camera_pos: [eye.x, eye.y, eye.z, 1.0],
            light_dir: [light_dir.x, light_dir.y, light_dir.z, shadows as u32 as f32],
            style: [if style == Style::Flat { 1.0 } else { 0.0 }, input.options.grid as u32 as f32, n_ao as f32, 0.0],
            ao,
        };
        self.queue.write_buffer(&self.frame_buf, 0, bytemuck::bytes_of(&fu));

        // Dynamic geometry: floor, walls, lines.
        let floor = geometry::floor_vertices(&scene.room);
        self.floor.write(&self.device, &self.queue, bytemuck::cast_slice(&floor));
        let (solid, faded) = geometry::wall_vertices(&scene.room, eye);
        let mut wall_bytes: Vec<Vertex> = solid.clone();
        wall_bytes.extend_from_slice(&faded);
        self.walls.write(&self.device, &self.queue, bytemuck::cast_slice(&wall_bytes));
        let mut lines: Vec<LineVertex> = Vec::new();
        let mut overlay: Vec<LineVertex> = Vec::new();
        for o in &scene.objects {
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
        for g in &ghosts {
            let o = crate::scene::Object { id: String::new(), category: crate::scene::Category::Cabinet, description: String::new(), asset: None, position: g.position, size: g.size, yaw: g.yaw };
            let c = [g.color[0], g.color[1], g.color[2], (g.color[3] + 0.35).min(1.0)];
            geometry::box_edges(&object_matrix(&o), linear(c), &mut lines);
        }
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

        let off = |slot: usize| (slot as u64 * self.obj_stride) as u32;
        let mut stats = FrameStats { objects: scene.objects.len(), ..Default::default() };

        // Shadow pass: skipped when shadows are off (nothing samples the map), and when the map
        // already holds this room and these placements.
        let shadow_key = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            for o in &scene.objects {
                for v in o.position.iter().chain(&o.size).chain(std::iter::once(&o.yaw)) {
                    v.to_bits().hash(&mut h);
                }
            }
            object_meshes.hash(&mut h);
            for p in &poly {
                p[0].to_bits().hash(&mut h);
                p[1].to_bits().hash(&mut h);
            }
            h.finish()
        };
        if shadows && self.shadow_key != Some(shadow_key) {
            self.shadow_key = Some(shadow_key);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.shadow_pipe);
            pass.set_bind_group(0, &self.frame_bg, &[]);
            for (i, key) in object_meshes.iter().enumerate() {
                let g = &self.meshes[key];
                pass.set_bind_group(1, &self.obj_bg, &[off(i)]);
                pass.set_vertex_buffer(0, g.vertices.slice(..));
                pass.set_index_buffer(g.indices.slice(..), wgpu::IndexFormat::Uint32);
                for p in g.parts.iter().filter(|p| !p.blend) {
                    pass.draw_indexed(p.first..p.first + p.count, 0, 0..1);
                    stats.draw_calls += 1;
                }
            }
        }

        let target = self.target.as_ref().expect("target ensured above");
        let (view, resolve) = match &target.msaa_color {
            Some(ms) => (ms, Some(&target.resolve_view)),
            None => (&target.resolve_view, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(BACKGROUND), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.frame_bg, &[]);
        pass.set_bind_group(2, &self.plain_material, &[]);
        pass.set_bind_group(3, &self.shadow_bg, &[]);

        // Opaque furniture.
        pass.set_pipeline(&self.mesh_pipe);
        for (i, key) in object_meshes.iter().enumerate() {
            let g = &self.meshes[key];
            pass.set_bind_group(1, &self.obj_bg, &[off(i)]);
            pass.set_vertex_buffer(0, g.vertices.slice(..));
            pass.set_index_buffer(g.indices.slice(..), wgpu::IndexFormat::Uint32);
            for p in g.parts.iter().filter(|p| !p.blend) {
                pass.set_bind_group(2, &p.bind_group, &[]);
                pass.draw_indexed(p.first..p.first + p.count, 0, 0..1);
                stats.draw_calls += 1;
                stats.triangles += p.count as usize / 3;
            }
        }
        // Doors and windows in standing walls (the glass comes with the translucent parts).
        for (i, key) in opening_keys.iter().enumerate().filter(|&(i, _)| !opening_draws[i].faded) {
            self.draw_parts(&mut pass, key, off(opening_base + i), |p| !p.blend, &mut stats);
        }

        // Walls: solid ones now, the faded ones between eye and room after everything opaque.
        pass.set_bind_group(2, &self.plain_material, &[]);
        pass.set_vertex_buffer(0, self.walls.buffer.slice(..));
        pass.set_pipeline(&self.wall_pipe);
        pass.set_bind_group(1, &self.obj_bg, &[off(wall_slot)]);
        pass.draw(0..solid.len() as u32, 0..1);

        // Floor, then the ground around it: drawn after furniture and walls, front to back, so
        // hidden floor is never shaded (early depth test).
        pass.set_pipeline(&self.floor_pipe);
        pass.set_bind_group(1, &self.obj_bg, &[off(floor_slot)]);
        pass.set_vertex_buffer(0, self.floor.buffer.slice(..));
        pass.draw(0..floor.len() as u32, 0..1);
        pass.set_pipeline(&self.ground_pipe);
        pass.set_bind_group(1, &self.obj_bg, &[off(ground_slot)]);
        pass.set_vertex_buffer(0, self.ground.slice(..));
        pass.draw(0..6, 0..1);
        stats.draw_calls += 2;

        // On the floor: the walkway tint, then the door arcs.
        if !marks.is_empty() {
            pass.set_pipeline(&self.floor_mark_pipe);
            pass.set_vertex_buffer(0, self.floor_marks.buffer.slice(..));
            pass.draw(0..marks.len() as u32, 0..1);
            stats.draw_calls += 1;
        }


        // Translucent furniture parts (glass).
        pass.set_pipeline(&self.mesh_blend_pipe);
        for (i, key) in object_meshes.iter().enumerate() {
            let g = &self.meshes[key];
            if !g.parts.iter().any(|p| p.blend) {
                continue;
            }
            pass.set_bind_group(1, &self.obj_bg, &[off(i)]);
            pass.set_vertex_buffer(0, g.vertices.slice(..));
            pass.set_index_buffer(g.indices.slice(..), wgpu::IndexFormat::Uint32);
            for p in g.parts.iter().filter(|p| p.blend) {
                pass.set_bind_group(2, &p.bind_group, &[]);
                pass.draw_indexed(p.first..p.first + p.count, 0, 0..1);
                stats.draw_calls += 1;
            }
        }
        // Window glass, and the whole of each door and window in a cut-away wall.
        for (i, key) in opening_keys.iter().enumerate() {
            let faded = opening_draws[i].faded;
            self.draw_parts(&mut pass, key, off(opening_base + i), |p| faded || p.blend, &mut stats);
        }
        pass.set_bind_group(2, &self.plain_material, &[]);

        if !faded.is_empty() {
            pass.set_pipeline(&self.wall_faded_pipe);
            pass.set_vertex_buffer(0, self.walls.buffer.slice(..));
            pass.set_bind_group(1, &self.obj_bg, &[off(faded_slot)]);
            pass.draw(solid.len() as u32..(solid.len() + faded.len()) as u32, 0..1);
        }

        // Translucent category boxes.
        if !ghosts.is_empty() {
            pass.set_pipeline(&self.ghost_pipe);
            pass.set_vertex_buffer(0, self.cube.vertices.slice(..));
            pass.set_index_buffer(self.cube.indices.slice(..), wgpu::IndexFormat::Uint32);
            for i in 0..ghosts.len() {
                pass.set_bind_group(1, &self.obj_bg, &[off(ghost_base + i)]);
                pass.draw_indexed(0..36, 0, 0..1);
                stats.draw_calls += 1;
            }
        }

        // Lines: flagged and ghost edges depth-tested, the selection always on top.
        if !lines.is_empty() {
            pass.set_pipeline(&self.line_pipe);
            pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
            pass.draw(0..lines.len() as u32, 0..1);
        }
        if !overlay.is_empty() {
            pass.set_pipeline(&self.overlay_line_pipe);
            pass.set_vertex_buffer(0, self.overlay_lines.buffer.slice(..));
            pass.draw(0..overlay.len() as u32, 0..1);
        }
        drop(pass);
        self.stats = stats;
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

/// The object slot of a door or window: its placement, its flat colour, and in a cut-away wall
/// the alpha that fades it with the wall.
fn opening_slot(d: &OpeningDraw) -> ObjUniform {
    let c = openings::flat_color(d.kind);
    let alpha = if d.faded { FADED_OPENING_ALPHA } else { 1.0 };
    ObjUniform { model: mat4(d.matrix), normal_m: mat4(d.matrix.inverse().transpose()), tint: [0.0; 4], flat_color: linear([c[0], c[1], c[2], alpha]), params: [0.0, 0.0, 1.0, 0.0] }
}

fn upload_texture_image(device: &wgpu::Device, queue: &wgpu::Queue, t: &TextureImage) -> wgpu::TextureView {
    Renderer::upload_texture_raw(device, queue, &t.key, t.width, t.height, &t.rgba)
}
