//! Rendering without a window: a headless wgpu device (Vulkan/lavapipe by default, any backend
//! `WGPU_BACKEND` names), one frame into the renderer's target, read back as an RGBA image.
//! `editroom render` and `editroom bench render` use it.

use std::time::{Duration, Instant};

use eframe::wgpu;

use super::FrameInput;
use super::gpu::Renderer;
use crate::catalog::Catalog;

/// A headless device with a renderer.
pub struct Offscreen {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    pub renderer: Renderer,
}

#[derive(Debug, thiserror::Error)]
pub enum OffscreenError {
    #[error("no GPU adapter (install mesa-vulkan-drivers for lavapipe, or set WGPU_BACKEND): {0}")]
    NoAdapter(String),
    #[error("could not open the GPU device: {0}")]
    Device(String),
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}

/// The process's one instance for offscreen work, made on first use and never dropped: opening
/// the drivers once is cheaper, and a Vulkan driver that is never unloaded cannot leave an exit
/// handler behind in unmapped code (lavapipe registers one; unloaded and loaded again as the last
/// instance goes and a new one comes, the process crashes on exit).
pub fn shared_instance() -> &'static wgpu::Instance {
    static INSTANCE: std::sync::OnceLock<wgpu::Instance> = std::sync::OnceLock::new();
    INSTANCE.get_or_init(|| {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::GL | wgpu::Backends::METAL | wgpu::Backends::DX12;
        }
        wgpu::Instance::new(desc)
    })
}

impl Offscreen {
    /// Opens a device; `msaa` is 1 or 4 (falls back to 1 when the adapter cannot).
    pub fn new(msaa: u32) -> Result<Offscreen, OffscreenError> {
        let instance = shared_instance();
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance),
            force_fallback_adapter: false,
            compatible_surface: None,
            ..Default::default()
        }))
        .map_err(|e| OffscreenError::NoAdapter(e.to_string()))?;
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("editroom offscreen"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| OffscreenError::Device(e.to_string()))?;
        let flags = adapter.get_texture_format_features(super::gpu::COLOR_FORMAT).flags;
        let samples = if msaa > 1 && flags.sample_count_supported(msaa) { msaa } else { 1 };
        let renderer = Renderer::new(&device, &queue, samples);
        Ok(Offscreen { device, queue, adapter_info, renderer })
    }

    /// Renders one frame and waits for the GPU.
    pub fn draw(&mut self, input: &FrameInput, catalog: &Catalog, width: u32, height: u32) -> Result<(), OffscreenError> {
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        self.renderer.render(&mut encoder, input, catalog, [width, height]);
        self.queue.submit([encoder.finish()]);
        self.device
            .poll(wgpu::PollType::Wait { submission_index: None, timeout: Some(Duration::from_secs(60)) })
            .map_err(|e| OffscreenError::Readback(e.to_string()))?;
        Ok(())
    }

    /// Renders one frame and returns it as an sRGB RGBA image.
    pub fn render(&mut self, input: &FrameInput, catalog: &Catalog, width: u32, height: u32) -> Result<image::RgbaImage, OffscreenError> {
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        self.renderer.render(&mut encoder, input, catalog, [width, height]);
        let (tex, _) = self.renderer.output().expect("rendered");
        let row = (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buf = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo { texture: tex, mip_level: 0, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            wgpu::TexelCopyBufferInfo { buffer: &buf, layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: Some(height) } },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        self.queue.submit([encoder.finish()]);
        let slice = buf.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::Wait { submission_index: None, timeout: Some(Duration::from_secs(60)) })
            .map_err(|e| OffscreenError::Readback(e.to_string()))?;
        rx.recv().map_err(|e| OffscreenError::Readback(e.to_string()))?.map_err(|e| OffscreenError::Readback(e.to_string()))?;
        let data = slice.get_mapped_range().map_err(|e| OffscreenError::Readback(e.to_string()))?;
        let mut out = Vec::with_capacity((width * height * 4) as usize);
        for y in 0..height as usize {
            out.extend_from_slice(&data[y * row as usize..y * row as usize + width as usize * 4]);
        }
        drop(data);
        buf.unmap();
        Ok(image::RgbaImage::from_raw(width, height, out).expect("sized above"))
    }

    pub fn describe(&self) -> String {
        format!("{} ({:?}, {} × MSAA)", self.adapter_info.name, self.adapter_info.backend, self.renderer.sample_count())
    }
}

/// Frame-time figures of [`bench`].
#[derive(Debug, Clone)]
pub struct BenchReport {
    pub device: String,
    pub width: u32,
    pub height: u32,
    pub frames: usize,
    pub mean_ms: f64,
    pub median_ms: f64,
    pub p95_ms: f64,
    pub min_ms: f64,
    pub triangles: usize,
    pub draw_calls: usize,
    /// Mean of frames that also redraw the shadow map (what an edit costs).
    pub full_mean_ms: f64,
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}x{} on {}: {} orbit frames, mean {:.2} ms, median {:.2} ms, p95 {:.2} ms, min {:.2} ms ({:.1} fps); with the shadow map redrawn (an edit) mean {:.2} ms; {} triangles, {} draw calls",
            self.width, self.height, self.device, self.frames, self.mean_ms, self.median_ms, self.p95_ms, self.min_ms, 1000.0 / self.mean_ms, self.full_mean_ms, self.triangles, self.draw_calls
        )
    }
}

/// Renders `frames` frames (after `warmup`), each submitted and waited for, orbiting the camera
/// a little each frame (the camera-independent shadow map is re-used, as when the user orbits);
/// then a quarter as many frames that redraw the shadow map too (as after an edit).
pub fn bench(off: &mut Offscreen, input: &FrameInput, catalog: &Catalog, width: u32, height: u32, warmup: usize, frames: usize) -> Result<BenchReport, OffscreenError> {
    let mut input = input.clone();
    for _ in 0..warmup {
        off.draw(&input, catalog, width, height)?;
    }
    let mut times = Vec::with_capacity(frames);
    for _ in 0..frames.max(1) {
        input.camera.orbit(2.0, 0.0);
        let t = Instant::now();
        off.draw(&input, catalog, width, height)?;
        times.push(t.elapsed().as_secs_f64() * 1000.0);
    }
    let mut full = Vec::new();
    for _ in 0..(frames / 4).max(1) {
        input.camera.orbit(2.0, 0.0);
        off.renderer.invalidate_shadows();
        let t = Instant::now();
        off.draw(&input, catalog, width, height)?;
        full.push(t.elapsed().as_secs_f64() * 1000.0);
    }
    let mut sorted = times.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
    Ok(BenchReport {
        device: off.describe(),
        width,
        height,
        frames: times.len(),
        mean_ms: times.iter().sum::<f64>() / times.len() as f64,
        median_ms: q(0.5),
        p95_ms: q(0.95),
        min_ms: sorted[0],
        triangles: off.renderer.stats.triangles,
        draw_calls: off.renderer.stats.draw_calls,
        full_mean_ms: full.iter().sum::<f64>() / full.len() as f64,
    })
}

/// Renders a scene file to a PNG (the `render` subcommand). Returns a one-line summary.
#[allow(clippy::too_many_arguments)]
pub fn render_scene_file(
    scene_path: &std::path::Path,
    out: &std::path::Path,
    width: u32,
    height: u32,
    view: super::ViewPreset,
    options: super::RenderOptions,
    msaa: u32,
    catalog: &Catalog,
) -> anyhow::Result<String> {
    anyhow::ensure!((16..=8192).contains(&width) && (16..=8192).contains(&height), "width and height must be 16…8192 pixels");
    // The output is checked before anything is drawn or written: an unsupported format must
    // not leave an empty file where a picture was.
    let png = out.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("png"));
    anyhow::ensure!(png, "{}: only PNG output is supported (give a file name ending in .png)", out.display());
    let scene = crate::scene::load(scene_path)?;
    let camera = super::OrbitCamera::preset(&scene, view, width as f32 / height as f32);
    let mut input = FrameInput::new(scene, camera);
    input.options = options;
    let issues = crate::report::SceneSummary::of(&input.scene);
    input.flagged = issues.collisions.iter().flat_map(|(a, b)| [a.clone(), b.clone()]).chain(issues.outside.iter().cloned()).collect();
    let mut off = Offscreen::new(msaa)?;
    let t = Instant::now();
    let img = off.render(&input, catalog, width, height)?;
    let ms = t.elapsed().as_secs_f64() * 1000.0;
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    crate::atomic_file::write_atomic(out, bytes.get_ref()).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    Ok(format!("{} → {} ({width}×{height}, {} objects, {} triangles, {:.0} ms on {})", scene_path.display(), out.display(), input.scene.objects.len(), off.renderer.stats.triangles, ms, off.describe()))
}

/// The `bench render` subcommand: frame times of a scene at a size.
pub fn bench_scene_file(scene_path: &std::path::Path, width: u32, height: u32, frames: usize, msaa: u32, options: super::RenderOptions, catalog: &Catalog) -> anyhow::Result<BenchReport> {
    let scene = crate::scene::load(scene_path)?;
    let camera = super::OrbitCamera::preset(&scene, super::ViewPreset::Iso, width as f32 / height as f32);
    let mut input = FrameInput::new(scene, camera);
    input.options = options;
    let mut off = Offscreen::new(msaa)?;
    Ok(bench(&mut off, &input, catalog, width, height, 5, frames)?)
}
