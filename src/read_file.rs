//! Reading the user's files safely: only regular files (a FIFO, a device or a directory is a
//! clear error instead of a hang or a "0 bytes, larger than the limit"), never more than a
//! limit, and I/O errors that say their text once, with the path.

use std::io::Read;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The error is kept as text in the message (not as a source), so a chain printer does
    /// not repeat it.
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{path}: not a regular file ({kind}); give the path of a file")]
    NotRegular { path: PathBuf, kind: &'static str },
    #[error("{path}: file is {size} bytes, larger than the {limit}-byte limit")]
    TooLarge { path: PathBuf, size: u64, limit: u64 },
}

impl ReadError {
    /// What went wrong, without the path (for errors that name the path themselves).
    pub fn reason(&self) -> String {
        match self {
            ReadError::Io { message, .. } => message.clone(),
            ReadError::NotRegular { kind, .. } => format!("not a regular file ({kind})"),
            ReadError::TooLarge { size, limit, .. } => format!("file is {size} bytes, larger than the {limit}-byte limit"),
        }
    }
}

fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() { "a directory" } else { "not a plain file" }
}

/// Text from a file made safe to print on one line: control characters (a newline in a JSON
/// key, an ANSI escape) are written as escapes.
pub fn printable(s: &str) -> String {
    s.chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect()
}

/// Reads a regular file of at most `limit` bytes. The file is opened without blocking (a FIFO
/// swapped in after the check cannot hang the read) and checked on the open handle.
pub fn read_regular(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let io = |e: std::io::Error| ReadError::Io { path: path.to_path_buf(), message: e.to_string() };
    if let Ok(m) = std::fs::metadata(path)
        && !m.is_file()
    {
        return Err(ReadError::NotRegular { path: path.to_path_buf(), kind: kind_of(m.file_type()) });
    }
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(libc::O_NONBLOCK);
    }
    let f = opts.open(path).map_err(io)?;
    let meta = f.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular { path: path.to_path_buf(), kind: kind_of(meta.file_type()) });
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge { path: path.to_path_buf(), size: meta.len(), limit });
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { path: path.to_path_buf(), size: bytes.len() as u64, limit });
    }
    Ok(bytes)
}

/// [`read_regular`] as UTF-8 text; a byte-order mark at the start is dropped.
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    let bytes = read_regular(path, limit)?;
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").map(<[u8]>::to_vec).unwrap_or(bytes);
    String::from_utf8(bytes).map_err(|e| ReadError::Io { path: path.to_path_buf(), message: format!("not a text file: invalid UTF-8 at byte {}", e.utf8_error().valid_up_to()) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_within_the_limit() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_regular(dir.path(), 10).unwrap_err().to_string();
        assert!(e.ends_with("not a regular file (a directory); give the path of a file"), "{e}");
        #[cfg(unix)]
        {
            let e = read_regular(Path::new("/dev/zero"), 10).unwrap_err().to_string();
            assert_eq!(e, "/dev/zero: not a regular file (a device); give the path of a file");
            let fifo = dir.path().join("pipe");
            let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
            // SAFETY: a valid NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            let e = read_regular(&fifo, 10).unwrap_err().to_string();
            assert!(e.contains("not a regular file (a FIFO)"), "{e}");
        }
        let f = dir.path().join("a.json");
        std::fs::write(&f, "\u{feff}{\"x\": 1}").unwrap();
        assert_eq!(read_text(&f, 100).unwrap(), "{\"x\": 1}", "the BOM is dropped");
        assert!(matches!(read_regular(&f, 3), Err(ReadError::TooLarge { size: 11, limit: 3, .. })));
        let e = read_regular(&dir.path().join("missing"), 10).unwrap_err().to_string();
        assert_eq!(e.matches("No such file").count(), 1, "the error text once: {e}");
    }
}
