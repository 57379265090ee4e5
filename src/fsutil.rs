//! Atomic file output: write beside the target, then rename, so a killed run never leaves a
//! half-written file where a finished one is expected.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (temporary file in the same directory, fsync, rename).
/// Parent directories are created.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Removes the `.NAME.PID.tmp` files [`write_atomic`] left in `dir` in a killed process
/// whose pid is dead.
pub fn clean_dead_temp_files(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) else {
            continue;
        };
        let Some(pid) = stem.rsplit('.').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !pid_alive(pid) && e.path().is_file() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Whether process `pid` is alive (Linux: `/proc/<pid>`; elsewhere assumed alive, so nothing
/// of a live writer is ever touched).
pub fn pid_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Cleans what killed writers of directory `parent/name` left ([`replace_dir`]'s
/// `.<name>.tmp-<pid>` and `.<name>.old-<pid>`, only of dead pids): a temporary directory is
/// removed; a previous version moved aside is put back if `name` is missing (a kill between the
/// two renames), else removed.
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

/// `(parent, name)` of a directory to replace; `None` for a path without a name (`.`, `..`,
/// `/`), which cannot be renamed.
pub fn dir_parts(out: &Path) -> Option<(PathBuf, String)> {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| n != "." && n != "..")?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Some((parent, name))
}

/// Replaces directory `out` by the one `fill` writes into a fresh `.<name>.tmp-<pid>` beside it:
/// the previous `out` (if any) is renamed to `.<name>.old-<pid>`, the new one renamed into place,
/// the old one removed. A kill at any point leaves the previous version or the new one at `out`
/// (or, between the renames, the previous one moved aside, which the next writer puts back:
/// [`clean_leftovers`] runs first). On an error the temporary directory is removed and the
/// previous version kept. `io` turns an I/O failure on a path into the caller's error.
pub fn replace_dir<E>(
    out: &Path,
    fill: impl FnOnce(&Path) -> Result<(), E>,
    io: impl Fn(&Path, std::io::Error) -> E,
) -> Result<(), E> {
    let Some((parent, name)) = dir_parts(out) else {
        return Err(io(
            out,
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "expected a directory name to write (it is replaced as a whole)",
            ),
        ));
    };
    std::fs::create_dir_all(&parent).map_err(|e| io(&parent, e))?;
    clean_leftovers(&parent, &name);
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.tmp-{pid}"));
    let old = parent.join(format!(".{name}.old-{pid}"));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| io(&tmp, e))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|e| io(&tmp, e))?;
    let result = fill(&tmp).and_then(|()| {
        let had_old = out.exists();
        if had_old {
            std::fs::rename(out, &old).map_err(|e| io(out, e))?;
        }
        std::fs::rename(&tmp, out).map_err(|e| io(out, e))?;
        if had_old {
            std::fs::remove_dir_all(&old).map_err(|e| io(&old, e))?;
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
