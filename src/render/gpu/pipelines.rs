//! The renderer's fixed GPU state: bind group layouts, the shadow map, and one pipeline per
//! kind of draw (furniture, walls, floor, ghosts, lines, floor marks), built once.

use eframe::wgpu;

use super::{DEPTH_FORMAT, COLOR_FORMAT, SHADOW_SIZE};
use crate::catalog::Vertex;
use crate::render::geometry::LineVertex;

/// The four bind group layouts: the frame, an object slot (dynamic offset), a material, the
/// shadow map.
pub(super) struct Layouts {
    pub frame: wgpu::BindGroupLayout,
    pub obj: wgpu::BindGroupLayout,
    pub mat: wgpu::BindGroupLayout,
    pub shadow: wgpu::BindGroupLayout,
}

pub(super) fn uniform_entry(binding: u32, dynamic: bool, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: dynamic, min_binding_size: wgpu::BufferSize::new(size) },
        count: None,
    }
}

impl Layouts {
    pub fn new(device: &wgpu::Device, frame_size: u64, obj_size: u64, mat_size: u64) -> Layouts {
        let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("frame"), entries: &[uniform_entry(0, false, frame_size)] });
        let obj = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("object"), entries: &[uniform_entry(0, true, obj_size)] });
        let mat = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material"),
            entries: &[
                uniform_entry(0, false, mat_size),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry { binding: 2, visibility: wgpu::ShaderStages::FRAGMENT, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
            ],
        });
        let shadow = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        Layouts { frame, obj, mat, shadow }
    }
}

/// The shadow map the sun's pass draws into and the main pass samples.
pub(super) struct ShadowMap {
    pub view: wgpu::TextureView,
    pub bind_group: wgpu::BindGroup,
}

impl ShadowMap {
    pub fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> ShadowMap {
        let tex = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d { width: SHADOW_SIZE, height: SHADOW_SIZE, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) }, wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&sampler) }],
        });
        ShadowMap { view, bind_group }
    }
}

/// One pipeline per kind of draw.
pub(super) struct Pipelines {
    pub mesh: wgpu::RenderPipeline,
    pub mesh_blend: wgpu::RenderPipeline,
    pub shadow: wgpu::RenderPipeline,
    pub floor: wgpu::RenderPipeline,
    pub ground: wgpu::RenderPipeline,
    pub wall: wgpu::RenderPipeline,
    pub wall_faded: wgpu::RenderPipeline,
    pub ghost: wgpu::RenderPipeline,
    pub line: wgpu::RenderPipeline,
    pub overlay_line: wgpu::RenderPipeline,
    /// Flat coloured triangles on the floor (door arcs, the walkway tint), depth-tested.
    pub floor_mark: wgpu::RenderPipeline,
}

fn depth(write: bool, compare: wgpu::CompareFunction) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState { format: DEPTH_FORMAT, depth_write_enabled: Some(write), depth_compare: Some(compare), stencil: wgpu::StencilState::default(), bias: wgpu::DepthBiasState::default() }
}

/// What every pipeline of the scene shader shares.
struct Builder<'a> {
    device: &'a wgpu::Device,
    shader: wgpu::ShaderModule,
    main_layout: wgpu::PipelineLayout,
    line_layout: wgpu::PipelineLayout,
    ms: wgpu::MultisampleState,
}

const MESH_VERTEX: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: std::mem::size_of::<Vertex>() as u64,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2],
};

const LINE_VERTEX: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: std::mem::size_of::<LineVertex>() as u64,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
};

impl Builder<'_> {
    /// A triangle pipeline of the main pass with fragment entry `fs`.
    fn mesh(&self, label: &str, fs: &str, blend: bool, write: bool, cull: Option<wgpu::Face>) -> wgpu::RenderPipeline {
        self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&self.main_layout),
            vertex: wgpu::VertexState { module: &self.shader, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: &[Some(MESH_VERTEX)] },
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, cull_mode: cull, ..Default::default() },
            depth_stencil: Some(depth(write, wgpu::CompareFunction::Less)),
            multisample: self.ms,
            fragment: Some(wgpu::FragmentState {
                module: &self.shader,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING), write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        })
    }

    /// A pipeline of coloured vertices (lines or flat triangles), blended, not writing depth.
    fn lines(&self, label: &str, compare: wgpu::CompareFunction, topology: wgpu::PrimitiveTopology) -> wgpu::RenderPipeline {
        self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&self.line_layout),
            vertex: wgpu::VertexState { module: &self.shader, entry_point: Some("vs_line"), compilation_options: Default::default(), buffers: &[Some(LINE_VERTEX)] },
            primitive: wgpu::PrimitiveState { topology, ..Default::default() },
            depth_stencil: Some(depth(false, compare)),
            multisample: self.ms,
            fragment: Some(wgpu::FragmentState {
                module: &self.shader,
                entry_point: Some("fs_line"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend: Some(wgpu::BlendState::ALPHA_BLENDING), write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        })
    }

    /// The sun's depth-only pass, biased against shadow acne.
    fn shadow(&self, layouts: &Layouts) -> wgpu::RenderPipeline {
        let layout = self.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("shadow"), bind_group_layouts: &[Some(&layouts.frame), Some(&layouts.obj)], immediate_size: 0 });
        self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&layout),
            vertex: wgpu::VertexState { module: &self.shader, entry_point: Some("vs_shadow"), compilation_options: Default::default(), buffers: &[Some(MESH_VERTEX)] },
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState { bias: wgpu::DepthBiasState { constant: 2, slope_scale: 2.0, clamp: 0.0 }, ..depth(true, wgpu::CompareFunction::LessEqual) }),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        })
    }
}

impl Pipelines {
    /// Builds every pipeline for `sample_count` samples.
    pub fn new(device: &wgpu::Device, layouts: &Layouts, sample_count: u32) -> Pipelines {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("editroom scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/scene.wgsl").into()),
        });
        let main_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("main"),
            bind_group_layouts: &[Some(&layouts.frame), Some(&layouts.obj), Some(&layouts.mat), Some(&layouts.shadow)],
            immediate_size: 0,
        });
        let line_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("lines"), bind_group_layouts: &[Some(&layouts.frame)], immediate_size: 0 });
        let ms = wgpu::MultisampleState { count: sample_count, mask: !0, alpha_to_coverage_enabled: false };
        let b = Builder { device, shader, main_layout, line_layout, ms };
        let (lines, less_equal) = (wgpu::PrimitiveTopology::LineList, wgpu::CompareFunction::LessEqual);
        Pipelines {
            mesh: b.mesh("mesh", "fs_mesh", false, true, None),
            mesh_blend: b.mesh("mesh blend", "fs_mesh", true, false, None),
            floor: b.mesh("floor", "fs_floor", false, true, None),
            ground: b.mesh("ground", "fs_ground", false, true, None),
            wall: b.mesh("wall", "fs_wall", false, true, None),
            wall_faded: b.mesh("wall faded", "fs_wall", true, false, None),
            ghost: b.mesh("ghost", "fs_ghost", true, false, Some(wgpu::Face::Back)),
            shadow: b.shadow(layouts),
            line: b.lines("lines", less_equal, lines),
            overlay_line: b.lines("overlay lines", wgpu::CompareFunction::Always, lines),
            floor_mark: b.lines("floor marks", less_equal, wgpu::PrimitiveTopology::TriangleList),
        }
    }
}
