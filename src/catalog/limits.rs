//! Limits against hostile furniture files, the import error type, and path confinement.
//!
//! Every importer reads through these checks: archive entry counts, declared and actual
//! uncompressed sizes, compression ratios (zip bombs), entry and reference paths (traversal),
//! vertex/triangle counts and texture dimensions. Each refusal is a clear [`ImportError`].

use std::path::{Component, Path, PathBuf};

/// Caps applied while reading furniture libraries and imported models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest file (archive, OBJ, glTF, GLB) read from disk, in bytes.
    pub max_file_bytes: u64,
    /// Most entries an archive may list.
    pub max_archive_entries: usize,
    /// Largest uncompressed size of one archive entry, in bytes.
    pub max_entry_bytes: u64,
    /// Largest uncompressed total read from one archive, in bytes.
    pub max_total_bytes: u64,
    /// Highest uncompressed/compressed ratio an archive entry may have (zip-bomb guard).
    pub max_compression_ratio: u64,
    /// Most vertices in one model (after de-duplication).
    pub max_vertices: usize,
    /// Most triangles in one model.
    pub max_triangles: usize,
    /// Textures wider or taller than this are refused before decoding.
    pub max_texture_side: u32,
    /// Decoded textures larger than this are downscaled (GPU memory; the look barely changes).
    pub texture_downscale_side: u32,
    /// Most distinct textures one model may reference.
    pub max_textures_per_model: usize,
    /// Most furniture items one library may declare.
    pub max_items_per_library: usize,
    /// Read geometry only (scanning a folder: textures are decoded when the model is drawn).
    pub skip_textures: bool,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_file_bytes: 256 * 1024 * 1024,
            max_archive_entries: 20_000,
            max_entry_bytes: 128 * 1024 * 1024,
            max_total_bytes: 1024 * 1024 * 1024,
            max_compression_ratio: 250,
            max_vertices: 2_000_000,
            max_triangles: 4_000_000,
            max_texture_side: 8192,
            texture_downscale_side: 1024,
            max_textures_per_model: 64,
            max_items_per_library: 5_000,
            skip_textures: false,
        }
    }
}

/// Why a furniture file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The I/O error as text (not a source: an error chain would print it twice).
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{what} is {size} bytes, over the {limit}-byte limit")]
    TooLarge { what: String, size: u64, limit: u64 },
    #[error("{what}: {count} is over the limit of {limit}")]
    TooMany { what: String, count: u64, limit: u64 },
    #[error("{entry}: compression ratio {ratio}:1 is over the {limit}:1 limit (zip bomb?)")]
    CompressionRatio { entry: String, ratio: u64, limit: u64 },
    #[error("unsafe path \"{0}\" (absolute, or leaves its folder)")]
    UnsafePath(String),
    #[error("{0}: not found")]
    Missing(String),
    #[error("not a valid archive: {0}")]
    Archive(String),
    #[error("{0}")]
    Format(String),
    #[error("texture {name}: {message}")]
    Texture { name: String, message: String },
}

impl ImportError {
    pub fn format(msg: impl Into<String>) -> ImportError {
        ImportError::Format(msg.into())
    }
}

/// Normalises a relative reference (`textures/../wood.jpg`, `.\wood.jpg`) inside a folder whose
/// own relative path is `base` (`""` for the root) and returns the confined, `/`-separated path.
/// Refuses absolute paths, drive letters, NUL bytes and anything that climbs above the root.
pub fn confine(base: &str, reference: &str) -> Result<String, ImportError> {
    let unsafe_path = || ImportError::UnsafePath(reference.to_string());
    if reference.contains('\0') || reference.is_empty() {
        return Err(unsafe_path());
    }
    let r = reference.replace('\\', "/");
    if r.starts_with('/') || r.chars().nth(1) == Some(':') || r.starts_with("//") {
        return Err(unsafe_path());
    }
    let mut parts: Vec<&str> = Vec::new();
    for seg in base.split('/').chain(r.split('/')) {
        match seg {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err(unsafe_path());
                }
            }
            s => parts.push(s),
        }
    }
    if parts.is_empty() {
        return Err(unsafe_path());
    }
    Ok(parts.join("/"))
}

/// The folder part of a confined `/`-separated path (`"a/b/c.obj"` → `"a/b"`).
pub fn parent_of(path: &str) -> &str {
    match path.rfind('/') {
        Some(i) => &path[..i],
        None => "",
    }
}

/// Joins a confined relative path under a real folder, re-checking it component by component.
pub fn join_confined(root: &Path, confined: &str) -> Result<PathBuf, ImportError> {
    let rel = Path::new(confined);
    if rel.components().any(|c| !matches!(c, Component::Normal(_))) {
        return Err(ImportError::UnsafePath(confined.to_string()));
    }
    Ok(root.join(rel))
}

/// Reads a whole file, refusing files over `limit` bytes (checked while reading too).
pub fn read_file_capped(path: &Path, limit: u64) -> Result<Vec<u8>, ImportError> {
    use crate::read_file::ReadError;
    crate::read_file::read_regular(path, limit).map_err(|e| match e {
        ReadError::TooLarge { path, size, limit } => ImportError::TooLarge { what: path.display().to_string(), size, limit },
        ReadError::NotRegular { path, kind } => ImportError::Io { path, message: format!("not a regular file ({kind})") },
        ReadError::Io { path, message } => ImportError::Io { path, message },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confine_normalises_and_refuses_escapes() {
        assert_eq!(confine("lib/bed", "bed.mtl").unwrap(), "lib/bed/bed.mtl");
        assert_eq!(confine("lib/bed", "./tex/../wood.jpg").unwrap(), "lib/bed/wood.jpg");
        assert_eq!(confine("lib/bed", "..\\wood.jpg").unwrap(), "lib/wood.jpg");
        assert_eq!(confine("", "a.obj").unwrap(), "a.obj");
        for bad in ["../../etc/passwd", "/etc/passwd", "C:/x", "a\0b", "..", ""] {
            assert!(confine("", bad).is_err(), "{bad:?}");
        }
        assert!(confine("lib", "../../x").is_err());
        assert_eq!(parent_of("a/b/c.obj"), "a/b");
        assert_eq!(parent_of("c.obj"), "");
    }
}
