//! The renderer inside egui: an `egui_wgpu::CallbackTrait` whose `prepare` records the scene
//! passes into egui's encoder and whose `paint` blits the result into egui's render pass.

use std::sync::Arc;

use eframe::egui_wgpu;
use eframe::wgpu;

use super::FrameInput;
use super::gpu::Renderer;
use crate::catalog::Catalog;

/// Lives in egui-wgpu's callback resources for the app's lifetime.
pub struct ViewportResources {
    pub renderer: Renderer,
    blit_pipe: wgpu::RenderPipeline,
    blit_bgl: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    blit_bg: Option<(wgpu::BindGroup, [u32; 2])>,
    /// The blit copies the image's encoded bytes (a target that is not sRGB).
    copy_encoded: bool,
    /// Stats of the last frame, for the status bar.
    pub last_stats: super::gpu::FrameStats,
    /// What the target holds now: egui repaints for UI reasons often; the 3D view is only
    /// re-rendered when its input or size changed.
    last: Option<(FrameInput, [u32; 2])>,
    /// Frames actually rendered (for tests and the status bar).
    pub rendered_frames: u64,
}

impl ViewportResources {
    /// Creates the renderer for a window whose egui pass draws into `target_format`.
    pub fn install(render_state: &egui_wgpu::RenderState, msaa: u32) {
        let device = &render_state.device;
        let flags = render_state.adapter.get_texture_format_features(super::gpu::COLOR_FORMAT).flags;
        let samples = if msaa > 1 && flags.sample_count_supported(msaa) { msaa } else { 1 };
        let renderer = Renderer::new(device, &render_state.queue, samples);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
        });
        let blit_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry { binding: 1, visibility: wgpu::ShaderStages::FRAGMENT, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("blit"), bind_group_layouts: &[Some(&blit_bgl)], immediate_size: 0 });
        let blit_pipe = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&layout),
            vertex: wgpu::VertexState { module: &shader, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: &[] },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                // The renderer's image is sRGB: an sRGB target samples it as linear colour and
                // encodes it again in hardware; a target that is not (egui's surface, usually)
                // gets its encoded bytes copied 1:1 (see `Renderer::output_encoded`).
                entry_point: Some(if render_state.target_format.is_srgb() { "fs_main" } else { "fs_copy" }),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format: render_state.target_format, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor { label: Some("blit"), mag_filter: wgpu::FilterMode::Linear, min_filter: wgpu::FilterMode::Linear, ..Default::default() });
        render_state.renderer.write().callback_resources.insert(ViewportResources {
            renderer,
            blit_pipe,
            blit_bgl,
            sampler,
            blit_bg: None,
            copy_encoded: !render_state.target_format.is_srgb(),
            last_stats: Default::default(),
            last: None,
            rendered_frames: 0,
        });
    }
}

/// One frame of the 3D view, as a paint callback.
pub struct SceneCallback {
    pub input: FrameInput,
    pub catalog: Arc<Catalog>,
    /// The viewport's size in physical pixels.
    pub size: [u32; 2],
}

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        _queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<ViewportResources>() else { return Vec::new() };
        let size = [self.size[0].max(1), self.size[1].max(1)];
        if res.last.as_ref().is_none_or(|(i, s)| *s != size || *i != self.input) {
            res.renderer.render(encoder, &self.input, &self.catalog, size);
            res.last_stats = res.renderer.stats;
            res.last = Some((self.input.clone(), size));
            res.rendered_frames += 1;
        }
        if res.blit_bg.as_ref().is_none_or(|(_, s)| *s != size) {
            let view = if res.copy_encoded { res.renderer.output_encoded() } else { res.renderer.output().map(|(_, v)| v) };
            let view = view.expect("rendered");
            let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit"),
                layout: &res.blit_bgl,
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(view) }, wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&res.sampler) }],
            });
            res.blit_bg = Some((bg, size));
        }
        Vec::new()
    }

    fn paint(&self, _info: egui::PaintCallbackInfo, pass: &mut wgpu::RenderPass<'static>, resources: &egui_wgpu::CallbackResources) {
        let Some(res) = resources.get::<ViewportResources>() else { return };
        let Some((bg, _)) = &res.blit_bg else { return };
        pass.set_pipeline(&res.blit_pipe);
        pass.set_bind_group(0, bg, &[]);
        pass.draw(0..3, 0..1);
    }
}
