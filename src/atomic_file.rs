//! Crash-safe file writes: the new bytes go to a temporary file in the same folder, are flushed
//! to disk, and replace the old file with one rename, so a reader sees the old or the new file,
//! never half of one.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Writes `bytes` to `path` atomically (temporary sibling file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_replacing(path, bytes, true, false)
}

/// Like [`write_atomic`] for a file only its owner may read (one holding an API key): the
/// temporary file is created with mode 0600, so the bytes are never readable by others.
pub fn write_atomic_private(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_replacing(path, bytes, true, true)
}

/// Like [`write_atomic`] without the fsync: readers still see the old or the new file, but a
/// power cut may lose the new one. For files rewritten many times a second that only other
/// processes read live (the app's status file).
pub fn write_atomic_volatile(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_replacing(path, bytes, false, false)
}

/// Replacing read-only files is refused unless this is set (`--force`).
static FORCE: AtomicBool = AtomicBool::new(false);

/// Lets writes replace read-only files (the CLI's `--force`).
pub fn allow_read_only(on: bool) {
    FORCE.store(on, Ordering::Relaxed);
}

/// The file a path names after following symlinks (the path itself when it is not one). A
/// write then replaces the link's target and keeps the link.
fn resolve(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = fs::read_link(&p)?;
                p = if target.is_absolute() { target } else { p.parent().unwrap_or(Path::new(".")).join(target) };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// Removes `.NAME.tmp-PID` files left in `dir` by writers of `name` that were killed.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let prefix = format!(".{name}.tmp-");
    let Ok(entries) = fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(pid) = file.to_str().and_then(|f| f.strip_prefix(&prefix)).and_then(|p| p.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Whether process `pid` exists (a writer that left a temporary, the owner of a recovery file).
pub fn process_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        // SAFETY: signal 0 only asks whether the process exists.
        let r = unsafe { libc::kill(pid as libc::pid_t, 0) };
        r == 0 || io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// Whether a write to `path` could go ahead: its folder exists and it is not a folder, a
/// device or (without `--force`) a read-only file. Commands check every output first, so
/// nothing is written when one of them would fail.
pub fn check_writable(path: &Path) -> io::Result<()> {
    let path = resolve(path)?;
    if let Ok(m) = fs::metadata(&path) {
        if !m.is_file() {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, "not a regular file; give the path of a file to write"));
        }
        if m.permissions().readonly() && !FORCE.load(Ordering::Relaxed) {
            return Err(io::Error::new(io::ErrorKind::PermissionDenied, "the file is read-only; not replaced (--force replaces it)"));
        }
    }
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() && !d.is_dir() => Err(io::Error::new(io::ErrorKind::NotFound, format!("the folder {} does not exist", d.display()))),
        _ => Ok(()),
    }
}

/// Refuses an output that is one of the command's `inputs`: the same path, a symbolic link to
/// it, or a hard link of it (the same device and inode when both exist, else the same absolute
/// path), so a command never replaces the file it reads. Checked before anything is written.
pub fn refuse_input_as_output(out: &Path, inputs: &[&Path]) -> io::Result<()> {
    let Some(input) = inputs.iter().find(|input| same_file(out, input)) else { return Ok(()) };
    let shown = |p: &Path| crate::read_file::printable(&p.display().to_string());
    let which = if out == *input { String::new() } else { format!(" {} (the same file by another name)", shown(input)) };
    Err(io::Error::new(io::ErrorKind::InvalidInput, format!("{} is the input file{which}; choose another output file", shown(out))))
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (fs::metadata(a), fs::metadata(b)) {
        #[cfg(unix)]
        (Ok(x), Ok(y)) => {
            use std::os::unix::fs::MetadataExt;
            (x.dev(), x.ino()) == (y.dev(), y.ino())
        }
        #[cfg(not(unix))]
        (Ok(_), Ok(_)) => fs::canonicalize(a).ok() == fs::canonicalize(b).ok(),
        _ => std::path::absolute(a).ok() == std::path::absolute(b).ok(),
    }
}

fn write_replacing(path: &Path, bytes: &[u8], durable: bool, private: bool) -> io::Result<()> {
    let path = &resolve(path)?;
    check_writable(path)?;
    let old = fs::metadata(path).ok();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    if durable {
        remove_stale_temporaries(dir, &name.to_string_lossy());
    }
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let result = (|| {
        let mut options = fs::OpenOptions::new();
        options.write(true).create(true).truncate(true);
        #[cfg(unix)]
        if private {
            use std::os::unix::fs::OpenOptionsExt;
            options.mode(0o600);
        }
        let mut f = options.open(&tmp)?;
        f.write_all(bytes)?;
        // The replacement keeps the old file's permissions (a forced 0444 file stays 0444),
        // but a private file stays private.
        if let Some(m) = old.as_ref().filter(|_| !private) {
            f.set_permissions(m.permissions())?;
        }
        if durable {
            f.sync_all()?;
        }
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_content_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn an_input_is_never_an_output_by_any_name() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.json");
        fs::write(&input, b"{}").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink("in.json", &link).unwrap();
        let hard = dir.path().join("hard.json");
        fs::hard_link(&input, &hard).unwrap();
        let other = dir.path().join("other.json");
        fs::write(&other, b"{}").unwrap();
        let e = refuse_input_as_output(&input, &[&other, &input]).unwrap_err().to_string();
        assert_eq!(e, format!("{} is the input file; choose another output file", input.display()));
        for out in [&link, &hard] {
            let e = refuse_input_as_output(out, &[&input]).unwrap_err().to_string();
            assert!(e.contains("is the input file") && e.contains("the same file by another name"), "{e}");
        }
        let dotted = dir.path().join(".").join("in.json");
        assert!(refuse_input_as_output(&dotted, &[&input]).is_err(), "the same file by another path");
        assert!(refuse_input_as_output(&other, &[&input]).is_ok());
        assert!(refuse_input_as_output(&dir.path().join("new.json"), &[&input]).is_ok(), "a new file is no input");
    }

    #[test]
    fn failure_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("missing-dir").join("a.json");
        assert!(write_atomic(&p, b"x").is_err());
        assert!(!p.exists());
    }

    /// A private file is 0600 from its first byte on, even over a file others could read.
    #[cfg(unix)]
    #[test]
    fn private_files_are_never_readable_by_others() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("settings.json");
        fs::write(&p, b"{}").unwrap();
        fs::set_permissions(&p, fs::Permissions::from_mode(0o644)).unwrap();
        write_atomic_private(&p, b"{\"key\": \"secret\"}").unwrap();
        assert_eq!(fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o600);
        assert_eq!(fs::read(&p).unwrap(), b"{\"key\": \"secret\"}");
    }

    #[cfg(unix)]
    #[test]
    fn read_only_targets_symlinks_and_stale_temporaries() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        // A read-only file is refused and left as it was.
        let ro = dir.path().join("ro.json");
        fs::write(&ro, b"old").unwrap();
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o444)).unwrap();
        let e = write_atomic(&ro, b"new").unwrap_err();
        assert!(e.to_string().contains("read-only"), "{e}");
        assert_eq!(fs::read(&ro).unwrap(), b"old");
        // Through a symlink: the target is replaced, the link stays a link.
        let target = dir.path().join("target.json");
        fs::write(&target, b"one").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink("target.json", &link).unwrap();
        write_atomic(&link, b"two").unwrap();
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(fs::read(&target).unwrap(), b"two");
        // A killed writer's temporary is cleaned by the next write of that file.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let stale = dir.path().join(format!(".a.json.tmp-{dead}"));
        fs::write(&stale, b"half").unwrap();
        write_atomic(&dir.path().join("a.json"), b"whole").unwrap();
        assert!(!stale.exists());
        assert!(write_atomic(dir.path(), b"x").is_err(), "a folder is not replaced");
    }
}
