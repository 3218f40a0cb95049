//! EditRoom: language-driven editing of 3D room layouts (ICLR 2025, *EditRoom*).
//!
//! The pure core (scene, ops, data, planner) has no UI or GPU code, so the CLI, the tests and the
//! benchmarks drive it headless.

pub mod atomic_file;
pub mod read_file;
pub mod scene;
pub mod layout;
pub mod ops;
pub mod report;
pub mod model;
pub mod data;
pub mod eval;
pub mod train;
pub mod planner;
pub mod project;
pub mod catalog;
pub mod interchange;
pub mod render;
#[cfg(feature = "gui")]
pub mod app;
