//! Where model files come from: a zip archive (`.sh3f`) or a folder, behind one trait, both
//! confined to their root and capped by [`Limits`].

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use super::limits::{ImportError, Limits, confine, join_confined, read_file_capped};

/// A read-only tree of files addressed by confined `/`-separated relative paths.
pub trait FileSource: Send + Sync {
    /// Reads the file at `path` (already confined: see [`confine`]).
    fn read(&self, path: &str) -> Result<Vec<u8>, ImportError>;
    /// Whether `path` exists.
    fn exists(&self, path: &str) -> bool;
    /// A short name for messages.
    fn describe(&self) -> String;
}

/// Uncompressed entries smaller than this are not subject to the compression-ratio check
/// (a few hundred kilobytes of zeros are harmless).
const RATIO_EXEMPT_BYTES: u64 = 1024 * 1024;

/// A zip archive opened with every entry checked up front.
pub struct ZipSource {
    path: PathBuf,
    archive: Mutex<zip::ZipArchive<BufReader<File>>>,
    /// Confined entry name → (index, declared uncompressed size).
    entries: HashMap<String, (usize, u64)>,
    /// Lower-cased name → name, for case-insensitive references (Windows-made libraries).
    folded: HashMap<String, String>,
    /// Confined name → the entry's name as stored (`./Home.xml` is stored, `Home.xml` confined).
    raw: HashMap<String, String>,
    /// Pairs of stored names that are one entry once confined or case-folded (a later entry
    /// would shadow an earlier one), in archive order.
    aliases: Vec<(String, String)>,
    limits: Limits,
    read_total: AtomicU64,
}

impl ZipSource {
    pub fn open(path: &Path, limits: &Limits) -> Result<ZipSource, ImportError> {
        let io = |e: std::io::Error| ImportError::Io { path: path.to_path_buf(), message: e.to_string() };
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() {
            return Err(ImportError::Io { path: path.to_path_buf(), message: "not a regular file".into() });
        }
        if meta.len() > limits.max_file_bytes {
            return Err(ImportError::TooLarge {
                what: path.display().to_string(),
                size: meta.len(),
                limit: limits.max_file_bytes,
            });
        }
        let file = File::open(path).map_err(io)?;
        let mut archive = zip::ZipArchive::new(BufReader::new(file))
            .map_err(|e| ImportError::Archive(format!("{}: {e}", path.display())))?;
        if archive.len() > limits.max_archive_entries {
            return Err(ImportError::TooMany {
                what: format!("{}: archive entries", path.display()),
                count: archive.len() as u64,
                limit: limits.max_archive_entries as u64,
            });
        }
        let mut entries = HashMap::new();
        let mut folded: HashMap<String, String> = HashMap::new();
        let (mut raw, mut aliases) = (HashMap::new(), Vec::new());
        let mut declared_total = 0u64;
        for i in 0..archive.len() {
            let f = archive
                .by_index_raw(i)
                .map_err(|e| ImportError::Archive(format!("{}: entry {i}: {e}", path.display())))?;
            let raw_name = f
                .name()
                .map_err(|e| ImportError::Archive(format!("{}: entry {i}: {e}", path.display())))?
                .to_string();
            if f.enclosed_name().is_none() {
                return Err(ImportError::UnsafePath(raw_name));
            }
            let name = confine("", &raw_name)?;
            if f.is_dir() {
                continue;
            }
            let (size, packed) = (f.size(), f.compressed_size());
            if size > limits.max_entry_bytes {
                return Err(ImportError::TooLarge { what: raw_name, size, limit: limits.max_entry_bytes });
            }
            if size > RATIO_EXEMPT_BYTES {
                let ratio = size / packed.max(1);
                if ratio > limits.max_compression_ratio {
                    return Err(ImportError::CompressionRatio { entry: raw_name, ratio, limit: limits.max_compression_ratio });
                }
            }
            declared_total = declared_total.saturating_add(size);
            if declared_total > limits.max_total_bytes {
                return Err(ImportError::TooLarge {
                    what: format!("{}: uncompressed total", path.display()),
                    size: declared_total,
                    limit: limits.max_total_bytes,
                });
            }
            if let Some(earlier) = folded.get(&name.to_lowercase()).and_then(|n| raw.get(n)) {
                aliases.push((String::clone(earlier), raw_name.clone()));
            }
            folded.insert(name.to_lowercase(), name.clone());
            raw.insert(name.clone(), raw_name);
            entries.insert(name, (i, size));
        }
        Ok(ZipSource {
            path: path.to_path_buf(),
            archive: Mutex::new(archive),
            entries,
            folded,
            raw,
            aliases,
            limits: *limits,
            read_total: AtomicU64::new(0),
        })
    }

    /// The confined names of all file entries.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.entries.keys().map(|s| s.as_str())
    }

    /// The name as stored of the entry `path` resolves to (confined, maybe case-folded).
    pub fn stored_name(&self, path: &str) -> Option<&str> {
        let name = if self.entries.contains_key(path) { Some(path) } else { self.folded.get(&path.to_lowercase()).map(String::as_str) };
        name.and_then(|n| self.raw.get(n)).map(String::as_str)
    }

    /// Stored names that are the same entry to this reader (`Home.xml` and `./Home.xml`, or
    /// `HOME.XML`): tools that look names up exactly would see two files.
    pub fn aliases(&self) -> &[(String, String)] {
        &self.aliases
    }

    /// The uncompressed size an entry's header declares (the reader never reads past it).
    pub fn declared_size(&self, path: &str) -> Option<u64> {
        self.resolve(path).map(|(_, size)| size)
    }

    fn resolve(&self, path: &str) -> Option<(usize, u64)> {
        self.entries
            .get(path)
            .or_else(|| self.folded.get(&path.to_lowercase()).and_then(|n| self.entries.get(n)))
            .copied()
    }
}

impl FileSource for ZipSource {
    fn read(&self, path: &str) -> Result<Vec<u8>, ImportError> {
        let (index, declared) = self.resolve(path).ok_or_else(|| ImportError::Missing(format!("{}!{path}", self.path.display())))?;
        let mut archive = self.archive.lock().unwrap_or_else(|p| p.into_inner());
        let entry = archive.by_index(index).map_err(|e| ImportError::Archive(format!("{path}: {e}")))?;
        let mut bytes = Vec::with_capacity(declared.min(16 * 1024 * 1024) as usize);
        // Never trust the header: read at most one byte past the declared size.
        entry
            .take(declared + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| ImportError::Archive(format!("{path}: {e}")))?;
        if bytes.len() as u64 > declared {
            return Err(ImportError::Archive(format!("{path}: entry is larger than its header says")));
        }
        let total = self.read_total.fetch_add(bytes.len() as u64, Ordering::Relaxed) + bytes.len() as u64;
        if total > self.limits.max_total_bytes {
            return Err(ImportError::TooLarge {
                what: format!("{}: bytes read", self.path.display()),
                size: total,
                limit: self.limits.max_total_bytes,
            });
        }
        Ok(bytes)
    }

    fn exists(&self, path: &str) -> bool {
        self.resolve(path).is_some()
    }

    fn describe(&self) -> String {
        self.path.display().to_string()
    }
}

/// A folder on disk; references may not leave it.
pub struct DirSource {
    root: PathBuf,
    limits: Limits,
}

impl DirSource {
    pub fn new(root: &Path, limits: &Limits) -> DirSource {
        DirSource { root: root.to_path_buf(), limits: *limits }
    }

    pub fn root(&self) -> &Path {
        &self.root
    }
}

impl FileSource for DirSource {
    fn read(&self, path: &str) -> Result<Vec<u8>, ImportError> {
        let full = join_confined(&self.root, path)?;
        // A symlink could still point outside; resolve and re-check.
        let canon_root = self.root.canonicalize().map_err(|e| ImportError::Io { path: self.root.clone(), message: e.to_string() })?;
        let canon = full.canonicalize().map_err(|_| ImportError::Missing(full.display().to_string()))?;
        if !canon.starts_with(&canon_root) {
            return Err(ImportError::UnsafePath(path.to_string()));
        }
        read_file_capped(&canon, self.limits.max_file_bytes)
    }

    fn exists(&self, path: &str) -> bool {
        join_confined(&self.root, path).map(|p| p.is_file()).unwrap_or(false)
    }

    fn describe(&self) -> String {
        self.root.display().to_string()
    }
}
