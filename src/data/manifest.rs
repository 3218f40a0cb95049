//! A dataset folder's manifest (`dataset.json`): the options it was generated with and what it
//! holds. Its own module so the statistics can read a folder's manifest without depending on
//! the generator behind [`super::dataset`].

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::DataError;
use crate::ops::OpKind;
use crate::scene::RoomType;

/// The manifest file, written last.
pub const MANIFEST_FILE: &str = "dataset.json";
/// The manifest's format tag and version.
pub const MANIFEST_FORMAT: &str = "editroom-dataset";
pub const MANIFEST_VERSION: u32 = 1;

/// Pairs per scene when the options leave it open: one edit of each kind (removal twice, since
/// its reverse is the add), both directions.
pub const DEFAULT_PAIRS_PER_SCENE: usize = 12;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct GenerateOptions {
    pub room_type: RoomType,
    pub scenes: usize,
    pub seed: u64,
    /// Edit pairs per scene, both directions counted (rounded down to even);
    /// `None`: [`DEFAULT_PAIRS_PER_SCENE`] (12: two of each of the six kinds).
    pub pairs_per_scene: Option<usize>,
}

impl GenerateOptions {
    pub fn new(room_type: RoomType, scenes: usize, seed: u64) -> GenerateOptions {
        GenerateOptions { room_type, scenes, seed, pairs_per_scene: None }
    }

    pub fn pairs_per_scene(&self) -> usize {
        self.pairs_per_scene.unwrap_or(DEFAULT_PAIRS_PER_SCENE)
    }
}

/// The manifest (`dataset.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    pub version: u32,
    pub generator: String,
    pub options: GenerateOptions,
    pub scenes: usize,
    pub objects: usize,
    pub pairs: usize,
    pub pairs_by_kind: BTreeMap<OpKind, usize>,
    pub scene_files: String,
    pub pairs_file: String,
}

/// Reads a folder's `dataset.json`.
pub fn read_manifest(dir: &Path) -> Result<Manifest, DataError> {
    let path = dir.join(MANIFEST_FILE);
    // A manifest is a few kB; a FIFO or device in its place is refused, not waited on.
    let text = crate::read_file::read_text(&path, 16 * 1024 * 1024).map_err(|e| DataError::invalid(path.display().to_string(), e.reason()))?;
    let m: Manifest =
        serde_json::from_str(&text).map_err(|e| DataError::invalid(path.display().to_string(), e.to_string()))?;
    if m.format != MANIFEST_FORMAT || m.version != MANIFEST_VERSION {
        return Err(DataError::invalid(
            path.display().to_string(),
            format!("not an {MANIFEST_FORMAT} version {MANIFEST_VERSION} manifest"),
        ));
    }
    Ok(m)
}
