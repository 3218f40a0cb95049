//! The frame's two passes as the renderer records them: the sun's shadow map, then the main
//! pass (opaque furniture and openings, walls, floor and ground, floor marks, translucent parts,
//! faded walls, ghost boxes, lines), in the order that keeps early depth tests and blending
//! right.

use eframe::wgpu;

use super::frame::SlotIndex;
use super::{FrameStats, GpuPart, Renderer};

/// What the passes draw, uploaded already: mesh keys per object and opening, slot starts, and
/// the vertex counts of the frame's dynamic buffers.
pub(super) struct FrameDraw {
    pub object_meshes: Vec<String>,
    pub opening_keys: Vec<String>,
    /// Per opening: in a cut-away wall (drawn faded, after everything opaque).
    pub opening_faded: Vec<bool>,
    pub slots: SlotIndex,
    pub ghosts: usize,
    pub floor: u32,
    pub solid_walls: u32,
    pub faded_walls: u32,
    pub marks: u32,
    pub lines: u32,
    pub overlay: u32,
}

const BACKGROUND: wgpu::Color = wgpu::Color { r: 0.055, g: 0.06, b: 0.07, a: 1.0 };

impl Renderer {
    fn offset(&self, slot: usize) -> u32 {
        (slot as u64 * self.obj_stride) as u32
    }

    /// The sun's view of every opaque furniture part into the shadow map.
    pub(super) fn shadow_pass(&self, encoder: &mut wgpu::CommandEncoder, d: &FrameDraw, stats: &mut FrameStats) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.shadow.view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipes.shadow);
        pass.set_bind_group(0, &self.frame_bg, &[]);
        for (i, key) in d.object_meshes.iter().enumerate() {
            let g = &self.meshes[key];
            pass.set_bind_group(1, &self.obj_bg, &[self.offset(i)]);
            pass.set_vertex_buffer(0, g.vertices.slice(..));
            pass.set_index_buffer(g.indices.slice(..), wgpu::IndexFormat::Uint32);
            for p in g.parts.iter().filter(|p| !p.blend) {
                pass.draw_indexed(p.first..p.first + p.count, 0, 0..1);
                stats.draw_calls += 1;
            }
        }
    }

    /// The main pass into the target.
    pub(super) fn main_pass(&self, encoder: &mut wgpu::CommandEncoder, d: &FrameDraw, stats: &mut FrameStats) {
        let target = self.target.as_ref().expect("target ensured before the passes");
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
        pass.set_bind_group(3, &self.shadow.bind_group, &[]);
        self.draw_opaque(&mut pass, d, stats);
        self.draw_room(&mut pass, d, stats);
        self.draw_translucent(&mut pass, d, stats);
        self.draw_marks_on_top(&mut pass, d, stats);
    }

    /// Opaque furniture, then the doors and windows in standing walls (their glass comes with
    /// the translucent parts).
    fn draw_opaque(&self, pass: &mut wgpu::RenderPass<'_>, d: &FrameDraw, stats: &mut FrameStats) {
        pass.set_pipeline(&self.pipes.mesh);
        for (i, key) in d.object_meshes.iter().enumerate() {
            self.draw_parts(pass, key, self.offset(i), |p| !p.blend, stats);
        }
        for (i, key) in d.opening_keys.iter().enumerate().filter(|&(i, _)| !d.opening_faded[i]) {
            self.draw_parts(pass, key, self.offset(d.slots.openings + i), |p| !p.blend, stats);
        }
    }

    /// Solid walls, then the floor and the ground around it: after furniture and walls, front
    /// to back, so hidden floor is never shaded (early depth test); then on the floor the
    /// walkway tint and the door arcs.
    fn draw_room(&self, pass: &mut wgpu::RenderPass<'_>, d: &FrameDraw, stats: &mut FrameStats) {
        pass.set_bind_group(2, &self.plain_material, &[]);
        pass.set_vertex_buffer(0, self.walls.buffer.slice(..));
        pass.set_pipeline(&self.pipes.wall);
        pass.set_bind_group(1, &self.obj_bg, &[self.offset(d.slots.wall)]);
        pass.draw(0..d.solid_walls, 0..1);
        pass.set_pipeline(&self.pipes.floor);
        pass.set_bind_group(1, &self.obj_bg, &[self.offset(d.slots.floor)]);
        pass.set_vertex_buffer(0, self.floor.buffer.slice(..));
        pass.draw(0..d.floor, 0..1);
        pass.set_pipeline(&self.pipes.ground);
        pass.set_bind_group(1, &self.obj_bg, &[self.offset(d.slots.ground)]);
        pass.set_vertex_buffer(0, self.ground.slice(..));
        pass.draw(0..6, 0..1);
        stats.draw_calls += 2;
        if d.marks > 0 {
            pass.set_pipeline(&self.pipes.floor_mark);
            pass.set_vertex_buffer(0, self.floor_marks.buffer.slice(..));
            pass.draw(0..d.marks, 0..1);
            stats.draw_calls += 1;
        }
    }

    /// Translucent furniture parts (glass); window glass, and the whole of each door and window
    /// in a cut-away wall; then the faded walls between the eye and the room.
    fn draw_translucent(&self, pass: &mut wgpu::RenderPass<'_>, d: &FrameDraw, stats: &mut FrameStats) {
        pass.set_pipeline(&self.pipes.mesh_blend);
        for (i, key) in d.object_meshes.iter().enumerate() {
            // Translucent furniture parts count no triangles (as they never did).
            let g = &self.meshes[key];
            if !g.parts.iter().any(|p| p.blend) {
                continue;
            }
            pass.set_bind_group(1, &self.obj_bg, &[self.offset(i)]);
            pass.set_vertex_buffer(0, g.vertices.slice(..));
            pass.set_index_buffer(g.indices.slice(..), wgpu::IndexFormat::Uint32);
            for p in g.parts.iter().filter(|p| p.blend) {
                pass.set_bind_group(2, &p.bind_group, &[]);
                pass.draw_indexed(p.first..p.first + p.count, 0, 0..1);
                stats.draw_calls += 1;
            }
        }
        for (i, key) in d.opening_keys.iter().enumerate() {
            let faded = d.opening_faded[i];
            self.draw_parts(pass, key, self.offset(d.slots.openings + i), |p| faded || p.blend, stats);
        }
        pass.set_bind_group(2, &self.plain_material, &[]);
        if d.faded_walls > 0 {
            pass.set_pipeline(&self.pipes.wall_faded);
            pass.set_vertex_buffer(0, self.walls.buffer.slice(..));
            pass.set_bind_group(1, &self.obj_bg, &[self.offset(d.slots.faded_wall)]);
            pass.draw(d.solid_walls..d.solid_walls + d.faded_walls, 0..1);
        }
    }

    /// Translucent category boxes, then the lines: flagged and ghost edges depth-tested, the
    /// selection always on top.
    fn draw_marks_on_top(&self, pass: &mut wgpu::RenderPass<'_>, d: &FrameDraw, stats: &mut FrameStats) {
        if d.ghosts > 0 {
            pass.set_pipeline(&self.pipes.ghost);
            pass.set_vertex_buffer(0, self.cube.vertices.slice(..));
            pass.set_index_buffer(self.cube.indices.slice(..), wgpu::IndexFormat::Uint32);
            for i in 0..d.ghosts {
                pass.set_bind_group(1, &self.obj_bg, &[self.offset(d.slots.ghosts + i)]);
                pass.draw_indexed(0..36, 0, 0..1);
                stats.draw_calls += 1;
            }
        }
        if d.lines > 0 {
            pass.set_pipeline(&self.pipes.line);
            pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
            pass.draw(0..d.lines, 0..1);
        }
        if d.overlay > 0 {
            pass.set_pipeline(&self.pipes.overlay_line);
            pass.set_vertex_buffer(0, self.overlay_lines.buffer.slice(..));
            pass.draw(0..d.overlay, 0..1);
        }
    }

    /// Draws the parts of mesh `key` that `keep` selects with the object slot at `offset`.
    pub(super) fn draw_parts(&self, pass: &mut wgpu::RenderPass<'_>, key: &str, offset: u32, keep: impl Fn(&GpuPart) -> bool, stats: &mut FrameStats) {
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
}
