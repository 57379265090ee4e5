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

/// Whether process `pid` is alive (Linux: `/proc/<pid>`; elsewhere assumed alive).
pub fn pid_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Cleans what killed writers of `parent/name` left: temporary directories of dead pids are
/// removed; a previous report moved aside by a dead writer is put back if the target is
/// missing (else removed).
pub fn clean_leftovers(parent: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    let out = parent.join(name);
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        for (tag, restore) in [(".tmp-", false), (".old-", true)] {
            let prefix = format!(".{name}{tag}");
            let Some(pid) = file
                .strip_prefix(&prefix)
                .and_then(|p| p.parse::<u32>().ok())
            else {
                continue;
            };
            if pid == std::process::id() || pid_alive(pid) {
                continue;
            }
            let path = e.path();
            if restore && !out.exists() {
                let _ = std::fs::rename(&path, &out);
            } else {
                let _ = std::fs::remove_dir_all(&path);
            }
        }
    }
}

/// Writes a report directory: `write(tmp)` fills a fresh temporary directory, which then
/// replaces `out` (see the module doc).
pub fn write_dir_atomic(
    out: &Path,
    write: impl FnOnce(&Path) -> Result<(), ReportError>,
) -> Result<(), ReportError> {
    let (parent, name) = parts(out)?;
    std::fs::create_dir_all(&parent).map_err(|e| ReportError::io(&parent, &e))?;
    clean_leftovers(&parent, &name);
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.tmp-{pid}"));
    let old = parent.join(format!(".{name}.old-{pid}"));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| ReportError::io(&tmp, &e))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|e| ReportError::io(&tmp, &e))?;
    // Errors name the target, not the temporary directory the user never asked for.
    let result = write(&tmp)
        .map_err(|e| rebase(e, &tmp, out))
        .and_then(|()| {
            let had_old = out.exists();
            if had_old {
                std::fs::rename(out, &old).map_err(|e| ReportError::io(out, &e))?;
            }
            std::fs::rename(&tmp, out).map_err(|e| ReportError::io(out, &e))?;
            if had_old {
                std::fs::remove_dir_all(&old).map_err(|e| ReportError::io(&old, &e))?;
            }
            Ok(())
        });
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
        if old.exists() && !out.exists() {
            let _ = std::fs::rename(&old, out);
        }
    }
    result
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
