//! One writer per run directory.
//!
//! Two `bench train` into the same `--out` used to interleave: `run.json`, `last/` and `best/`
//! from different configs. [`lock_run`] takes an exclusive advisory lock on `<run>/.lock` for the
//! whole training (std's `File::try_lock`, the same `flock` the `fs4` crate wraps, stable since
//! Rust 1.89, so no crate is needed for it) and writes the holder's pid into it for the message
//! the second writer prints. The lock goes with the process, so a killed run never leaves it
//! held. Holding it, the run also removes what dead writers left: their `.NAME.PID.tmp` files.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::Path;

use super::TrainError;

/// Locks `run` (created if missing) for this process; the lock is released when the returned
/// file is dropped.
pub fn lock_run(run: &Path) -> Result<File, TrainError> {
    let io = |p: &Path| {
        let path = p.display().to_string();
        move |cause| TrainError::Io { path, cause }
    };
    std::fs::create_dir_all(run).map_err(io(run))?;
    let lp = run.join(".lock");
    let mut f = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&lp)
        .map_err(io(&lp))?;
    match f.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let mut pid = String::new();
            let _ = f.read_to_string(&mut pid);
            return Err(TrainError::Busy {
                path: run.display().to_string(),
                pid: pid.trim().to_string(),
            });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(&lp)(e)),
    }
    f.set_len(0).map_err(io(&lp))?;
    f.rewind().map_err(io(&lp))?;
    writeln!(f, "{}", std::process::id()).map_err(io(&lp))?;
    crate::fsutil::clean_dead_temp_files(run);
    Ok(f)
}
