//! Writing a report directory atomically: everything goes into `.<name>.tmp-<pid>/` beside the
//! target, which then replaces the target in two renames (the previous report is moved to
//! `.<name>.old-<pid>/` first and removed after). A run killed at any point leaves either the
//! previous report or the new one at the target, never a mix; the leftovers of a killed run
//! (its temporary directory, or the previous report moved aside) are found by their dead pid
//! and cleaned (or put back) by the next run.
//!
//! A target that exists and holds anything but an earlier report of the same kind (its marker
//! file, `report.json` or `table.json`) is refused, never replaced.

use std::path::{Path, PathBuf};

use super::ReportError;

fn parts(out: &Path) -> Result<(PathBuf, String), ReportError> {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| n != "." && n != "..")
        .ok_or_else(|| ReportError::Occupied {
            path: out.to_path_buf(),
            message: "expected a directory name for the report (it is replaced as a whole), such as reports/<name>".into(),
        })?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name))
}

/// Checks, before any work, that a report can be written to `out`: it is new, or an earlier
/// report (holds `marker`), or an empty directory; and its nearest existing ancestor is a
/// writable directory.
pub fn check_output(out: &Path, marker: &str) -> Result<(), ReportError> {
    let (parent, _) = parts(out)?;
    if out.exists() {
        let ours = out.is_dir()
            && (out.join(marker).is_file()
                || std::fs::read_dir(out).is_ok_and(|mut e| e.next().is_none()));
        if !ours {
            return Err(ReportError::Occupied {
                path: out.to_path_buf(),
                message: format!(
                    "exists and is not a report written by bench (no {marker}); expected a new directory or an earlier report to replace"
                ),
            });
        }
    }
    let mut base = parent.as_path();
    while !base.exists() {
        base = match base.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
    if !base.is_dir() {
        return Err(ReportError::Occupied {
            path: base.to_path_buf(),
            message: "is not a directory; expected a directory to write the report under".into(),
        });
    }
    let probe = base.join(format!(".bench-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| ReportError::Io {
        path: base.to_path_buf(),
        message: format!("cannot write a report under it: {e}"),
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Checks, before any work, that a file can be written at `path`: not a directory, and under a
/// writable directory (the nearest existing ancestor).
pub fn check_file_output(path: &Path) -> Result<(), ReportError> {
    if path.is_dir() {
        return Err(ReportError::Occupied {
            path: path.to_path_buf(),
            message: "is a directory; expected a file path".into(),
        });
    }
    let mut base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    while !base.exists() {
        base = match base.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
    if !base.is_dir() {
        return Err(ReportError::Occupied {
            path: base.to_path_buf(),
            message: format!(
                "is not a directory; expected a directory to write {} under",
                path.display()
            ),
        });
    }
    let probe = base.join(format!(".bench-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| ReportError::Io {
        path: path.to_path_buf(),
        message: format!("cannot be written: {e}"),
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

pub use crate::fsutil::{clean_leftovers, pid_alive};

/// Writes a report directory: `write(tmp)` fills a fresh temporary directory, which then
/// replaces `out` (see the module doc and [`crate::fsutil::replace_dir`]).
pub fn write_dir_atomic(
    out: &Path,
    write: impl FnOnce(&Path) -> Result<(), ReportError>,
) -> Result<(), ReportError> {
    parts(out)?;
    crate::fsutil::replace_dir(
        out,
        // Errors name the target, not the temporary directory the user never asked for.
        |tmp| write(tmp).map_err(|e| rebase(e, tmp, out)),
        |p, e| ReportError::io(p, &e),
    )
}

fn rebase(e: ReportError, tmp: &Path, out: &Path) -> ReportError {
    let fix = |p: PathBuf| match p.strip_prefix(tmp) {
        Ok(rel) => out.join(rel),
        Err(_) => p,
    };
    match e {
        ReportError::Io { path, message } => ReportError::Io {
            path: fix(path),
            message,
        },
        ReportError::Encode { path, message } => ReportError::Encode {
            path: fix(path),
            message,
        },
        other => other,
    }
}

/// Writes `bytes` to `dir/rel`, creating directories.
pub fn write_file(dir: &Path, rel: &str, bytes: &[u8]) -> Result<(), ReportError> {
    let path = dir.join(rel);
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| ReportError::io(d, &e))?;
    }
    std::fs::write(&path, bytes).map_err(|e| ReportError::io(&path, &e))
}

/// Pretty JSON with a final newline.
pub fn json_text<T: serde::Serialize>(path: &Path, value: &T) -> Result<String, ReportError> {
    serde_json::to_string_pretty(value)
        .map(|s| s + "\n")
        .map_err(|e| ReportError::Encode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}
