//! The dataset side of EditRoom (docs/FORMATS.md, "Categories"; TRAINING.md, "Data"): real
//! furniture, procedural rooms and the EditRoom-DB edit pairs the scene editor trains on.
//!
//! * [`furniture`]: the embedded database of 3,417 real furniture captions with real sizes.
//! * [`room_gen`]: a seeded generator of believable bedrooms, living rooms and dining rooms whose
//!   bedroom class mix follows the published 3D-FRONT counts; every room it emits is
//!   collision-free, inside its walls and within the room type's limits.
//! * [`pairs`]: edit pairs of the six atomic ops, both directions, each target produced exactly
//!   by `ops::apply`.
//! * [`dataset`]: writing and reading a dataset folder (`scene-NNNNN.room.json`, `pairs.jsonl`,
//!   `dataset.json`).
//! * [`manifest`]: the folder's `dataset.json` (the generation options and counts), read alone.
//! * [`floor`]: floor-plan geometry shared by the generator and the statistics (the centroid).
//! * [`sizes`]: per-class size percentiles and the real piece that best matches a description.
//! * [`stats`]: the real 3D-FRONT figures and the same figures measured on a generated dataset.

pub mod dataset;
pub mod floor;
pub mod furniture;
pub mod manifest;
pub mod pairs;
pub mod room_gen;
pub mod sizes;
pub mod stats;

pub use dataset::{GenerateOptions, GenerateSummary, generate, read_pairs};
pub use furniture::{FurnitureDb, FurnitureItem};
pub use pairs::EditPair;
pub use room_gen::{check_room, generate_room, generate_rooms};
pub use stats::{DatasetStats, RealStats};

use std::path::PathBuf;

/// Everything that can go wrong reading or writing dataset files.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The I/O error as text (not a source: an error chain would print it twice).
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
    #[error("embedded data is broken (a build bug): {0}")]
    Embedded(String),
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error("{0}")]
    Other(String),
}

impl DataError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> DataError {
        DataError::Io { path: path.into(), message: source.to_string() }
    }

    pub(crate) fn invalid(path: impl Into<String>, message: impl Into<String>) -> DataError {
        DataError::Invalid { path: path.into(), message: message.into() }
    }
}

/// The op code's own wrapping into (−180, 180], so yaws the data side writes are fixed points of
/// it (replace-back reproduces them bit for bit).
pub(crate) use crate::scene::wrap_degrees;
