//! The vertex of every triangle mesh: the room shell's (`shell`) and the catalog's furniture
//! meshes. Here, at the bottom, so the shell needs nothing from the catalog; `catalog::Vertex`
//! names the same type.

/// One vertex as the GPU reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
}
