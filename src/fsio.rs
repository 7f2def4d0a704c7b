//! The one atomic file write every writer of the crate uses, and the checksum seal of the text
//! files the crate writes for itself to read back.
//!
//! # How it works
//! Atomic writes:
//! 1. The content goes to a hidden sibling, `dir/.NAME.partial` ([`partial_path`]), in the same
//!    directory (so the final rename never crosses a file system).
//! 2. The sibling is flushed to disk (`sync_all`) and renamed over `path` in one step: a reader
//!    sees the old file or the complete new one, never a prefix, and a crash mid-write leaves
//!    only the `.partial` file.
//! 3. On any error the partial file is removed and the error names the path and what failed.
//!
//! Seals ([`seal`], [`check_seal`]; issue 16), for trace CSVs and the run directory's TOML files:
//! 1. A sealed text is `#halffield KIND` (first line), the body, and `#fnv1a64 HEX` (last line):
//!    the FNV-1a 64 hash of every byte before the last line, 16 lowercase hex digits, then a
//!    newline. Both lines are comments for TOML and for a CSV reader that skips `#` lines.
//! 2. FNV-1a (`h ← (h ⊕ byte) · p` from an offset basis) changes its result for every change of a
//!    single byte: each step is a bijection of `h` for a fixed byte, and `h ⊕ b` differs for two
//!    different bytes, so a difference once made is never undone. So any one-byte flip of the body
//!    or of the first line is a checksum mismatch.
//! 3. A file that starts with the mark but has no checksum line was cut short; a checksum line
//!    that is not exactly 16 hex digits and a newline is corrupt. Both are errors naming the byte.
//! 4. A file with neither line (hand-written, or HFO's own trace files) is unsealed: it is read as
//!    it is, and only the reader's own checks (ranges, unknown keys, column counts) guard it.
//!
//! (The mechanism is the one of the recording's checksum line, `logs::recording`.)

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

/// First line of a sealed text: this, then the kind (`trace`, `config`, `task`).
pub const SEAL_MARK: &str = "#halffield ";
/// Start of a sealed text's last line: the FNV-1a 64 hash of every byte before it, in hex.
pub const SEAL_SUM: &str = "#fnv1a64 ";

/// FNV-1a, 64 bits, of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// `body` sealed as `kind` (module doc): the mark line, the body (a final newline added if it has
/// none) and the checksum line.
pub fn seal(kind: &str, body: &str) -> String {
    let mut s = format!("{SEAL_MARK}{kind}\n{body}");
    if !s.ends_with('\n') {
        s.push('\n');
    }
    let h = fnv1a64(s.as_bytes());
    s.push_str(&format!("{SEAL_SUM}{h:016x}\n"));
    s
}

/// Why a sealed text does not check.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SealError(pub String);

/// Checks `text`'s seal: `Ok(true)` when sealed and intact, `Ok(false)` when it carries no seal
/// (neither the mark nor a checksum line), an error when it has one and does not check (module
/// doc). The caller names the file.
pub fn check_seal(text: &str) -> Result<bool, SealError> {
    // A text cut inside the mark itself counts as marked.
    let marked = text.starts_with(SEAL_MARK) || (!text.is_empty() && SEAL_MARK.starts_with(text));
    let body_end = text.strip_suffix('\n').unwrap_or(text);
    let last_start = body_end.rfind('\n').map_or(0, |i| i + 1);
    let last = &text[last_start..];
    if !last.starts_with(SEAL_SUM) {
        if marked {
            return Err(SealError(format!(
                "written by halffield but its checksum line (`{SEAL_SUM}…`) is missing at byte {}: cut short?",
                text.len()
            )));
        }
        return Ok(false);
    }
    let hex = &last[SEAL_SUM.len()..];
    let ok_hex = hex.len() == 17
        && hex.ends_with('\n')
        && hex[..16]
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b));
    if !ok_hex {
        return Err(SealError(format!(
            "the checksum line at byte {last_start} is not `{SEAL_SUM}` + 16 hex digits + newline"
        )));
    }
    let want = u64::from_str_radix(&hex[..16], 16).map_err(|e| SealError(e.to_string()))?;
    let got = fnv1a64(&text.as_bytes()[..last_start]);
    if want != got {
        return Err(SealError(format!(
            "checksum mismatch (stored {want:016x}, bytes 0..{last_start} hash to {got:016x}): the file was changed after it was written"
        )));
    }
    Ok(true)
}

/// The byte range of a sealed text's body (between the mark line and the checksum line); the
/// whole text when it is not sealed. Call after [`check_seal`].
pub fn sealed_body(text: &str) -> &str {
    let start = if text.starts_with(SEAL_MARK) {
        text.find('\n').map_or(text.len(), |i| i + 1)
    } else {
        0
    };
    let body_end = text.strip_suffix('\n').unwrap_or(text);
    let last_start = body_end.rfind('\n').map_or(0, |i| i + 1);
    let end = if text[last_start..].starts_with(SEAL_SUM) {
        last_start
    } else {
        text.len()
    };
    &text[start..end.max(start)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_published_test_vectors() {
        // From the FNV reference test suite (Fowler, Noll, Vo).
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn every_single_byte_flip_of_a_sealed_text_is_an_error_or_keeps_the_body() {
        let text = seal("task", "a = 1\nb = \"x\"\n");
        assert_eq!(check_seal(&text), Ok(true));
        assert_eq!(sealed_body(&text), "a = 1\nb = \"x\"\n");
        for k in 0..text.len() {
            for bit in 0..8 {
                let mut b = text.clone().into_bytes();
                b[k] ^= 1 << bit;
                let Ok(t) = String::from_utf8(b) else {
                    continue;
                };
                match check_seal(&t) {
                    Err(_) => {}
                    // Only a flip inside the checksum line's prefix can unseal the text, and then
                    // the body is what was written.
                    Ok(_) => panic!("flip of byte {k} bit {bit} passed: {t:?}"),
                }
            }
        }
        // A cut anywhere is an error.
        for k in 0..text.len() {
            assert!(
                check_seal(&text[..k]).is_err() || k == 0,
                "cut at {k} passed"
            );
        }
        assert_eq!(check_seal("plain = 1\n"), Ok(false));
    }

    /// A fresh temporary directory and the path `name` inside it (gone with the directory).
    fn temp_path(name: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(name);
        (dir, p)
    }

    /// `p` holds exactly `want` and no partial file is left beside it.
    fn assert_holds(p: &Path, want: &[u8]) {
        assert_eq!(std::fs::read(p).unwrap(), want);
        assert!(!partial_path(p).exists());
    }

    #[test]
    fn writes_whole_files_and_leaves_no_partial_file() {
        let (_dir, p) = temp_path("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_holds(&p, b"two");
    }

    #[test]
    fn a_failing_body_keeps_the_old_file_and_removes_the_partial_one() {
        let (_dir, p) = temp_path("a.txt");
        write_atomic(&p, b"old").unwrap();
        let e = write_with(&p, |w| {
            w.write_all(b"new")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(e.what, "cannot write");
        assert!(e.to_string().contains("a.txt"), "{e}");
        assert_holds(&p, b"old");
    }

    #[test]
    fn a_missing_directory_is_an_error_naming_the_path() {
        let (_dir, p) = temp_path("no/such/dir/a.txt");
        let e = write_atomic(&p, b"x").unwrap_err();
        assert!(e.to_string().contains("no/such/dir/a.txt"), "{e}");
    }
}
