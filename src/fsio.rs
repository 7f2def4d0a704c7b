//! The one atomic file write every writer of the crate uses.
//!
//! # How it works
//! 1. The content goes to a hidden sibling, `dir/.NAME.partial` ([`partial_path`]), in the same
//!    directory (so the final rename never crosses a file system).
//! 2. The sibling is flushed to disk (`sync_all`) and renamed over `path` in one step: a reader
//!    sees the old file or the complete new one, never a prefix, and a crash mid-write leaves
//!    only the `.partial` file.
//! 3. On any error the partial file is removed and the error names the path and what failed.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A failed atomic write: what failed, on which path.
#[derive(Debug, thiserror::Error)]
#[error("{what} {}: {source}", path.display())]
pub struct WriteError {
    /// The step that failed (`cannot write`, `cannot rename into`).
    pub what: &'static str,
    /// The destination.
    pub path: PathBuf,
    /// The underlying error.
    #[source]
    pub source: std::io::Error,
}

/// The hidden temporary sibling of `path`: `dir/.name.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.partial"))
}

/// Writes what `body` writes to `path`, atomically (see the module doc).
pub fn write_with(
    path: &Path,
    body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let tmp = partial_path(path);
    let written = (|| {
        let f = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(f);
        body(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    let err = |what, source| {
        let _ = std::fs::remove_file(&tmp);
        WriteError {
            what,
            path: path.to_path_buf(),
            source,
        }
    };
    written.map_err(|e| err("cannot write", e))?;
    std::fs::rename(&tmp, path).map_err(|e| err("cannot rename into", e))
}

/// Writes `bytes` to `path`, atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_with(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_files_and_leaves_no_partial_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(!partial_path(&p).exists());
    }

    #[test]
    fn a_failing_body_keeps_the_old_file_and_removes_the_partial_one() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"old").unwrap();
        let e = write_with(&p, |w| {
            w.write_all(b"new")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(e.what, "cannot write");
        assert!(e.to_string().contains("a.txt"), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert!(!partial_path(&p).exists());
    }

    #[test]
    fn a_missing_directory_is_an_error_naming_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no/such/dir/a.txt");
        let e = write_atomic(&p, b"x").unwrap_err();
        assert!(e.to_string().contains("no/such/dir/a.txt"), "{e}");
    }
}
