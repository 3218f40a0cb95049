//! Rooms in and out of other tools: Sweet Home 3D homes (`.sh3d`, read and written back) and
//! binary glTF scenes (`.glb`, written). Pure core: no UI, no GPU.

pub mod home_xml;
pub mod sh3d;
pub mod sh3d_export;
mod sh3d_openings;
mod sh3d_verify;
pub mod glb;
