//! Checkpoint directories.
//!
//! ```text
//! <run>/run.json            config, data digest, backend, crate version (written once)
//! <run>/last/model.bpk      burn's `save_file` (burnpack) of the latest epoch's weights
//! <run>/last/optimizer.bpk  the Adam state (burn's `ModuleOptimizer::save`)
//! <run>/last/state.json     epochs done, best epoch, loss curve so far
//! <run>/best/…              the same for the epoch with the best validation ADE
//! <run>/loss_curve.csv      epoch, train NLL, validation ADE/FDE, seconds
//! <run>/loss_curve.json     the same as JSON
//! ```
//!
//! A checkpoint is written into `<run>/.<name>.tmp/` and then renamed into place (the previous
//! one is moved aside first and removed after), so a killed run always leaves a complete
//! checkpoint: `last` or, between the two renames, `.last.old`, which [`resolve`] finds.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::TrainError;
use super::config::TrainConfig;
use crate::data::Recording;
use crate::model::Forecaster;
use crate::model::backend::Device;

/// `run.json`: what the checkpoints were trained with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    pub crowdbench_version: String,
    pub backend: String,
    pub config: TrainConfig,
    /// SHA-256 over the names and content digests of the train and val recordings.
    pub data_digest: String,
    pub dataset: String,
    pub scene: String,
}

/// One epoch of the loss curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    pub epoch: usize,
    /// Mean teacher-forced NLL per agent and step over the epoch's batches (nats).
    pub train_nll: f64,
    /// Deterministic-rollout ADE / FDE on the validation windows (metres).
    pub val_ade_m: Option<f64>,
    pub val_fde_m: Option<f64>,
    pub train_windows: usize,
    pub seconds: f64,
}

/// `state.json`: where training stands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TrainState {
    pub epochs_done: usize,
    pub best_epoch: Option<usize>,
    pub best_val_ade_m: Option<f64>,
    pub epochs_since_best: usize,
    pub history: Vec<EpochRecord>,
    /// Why training ended (`None` while it can continue).
    pub finished: Option<String>,
}

/// Digest of the training data: recording names and content hashes, train then val.
pub fn data_digest(train: &[Recording], val: &[Recording]) -> String {
    let mut h = Sha256::new();
    for (part, recs) in [("train", train), ("val", val)] {
        for r in recs {
            h.update(format!("{part}\t{}\t{}\n", r.name, r.provenance.sha256).as_bytes());
        }
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> TrainError + '_ {
    move |source| TrainError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn record(path: &Path) -> impl FnOnce(burn::store::RecordError) -> TrainError + '_ {
    move |e| TrainError::Record {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `value` as pretty JSON, atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), TrainError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| TrainError::Record {
        path: path.display().to_string(),
        message: e.to_string(),
    })? + "\n";
    crate::fsutil::write_atomic(path, text.as_bytes()).map_err(io(path))
}

/// Reads a JSON file.
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, TrainError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    serde_json::from_str(&text).map_err(|e| TrainError::Record {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Saves model, optimizer and state as checkpoint `name` under `run`.
pub fn save(
    run: &Path,
    name: &str,
    model: &Forecaster,
    optim: Option<&ModuleOptimizer>,
    state: &TrainState,
) -> Result<(), TrainError> {
    let tmp = run.join(format!(".{name}.tmp"));
    let dst = run.join(name);
    let old = run.join(format!(".{name}.old"));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
    }
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    let mp = tmp.join("model.bpk");
    model.clone().save_file(&mp).map_err(record(&mp))?;
    if let Some(o) = optim {
        let op = tmp.join("optimizer.bpk");
        o.save(&op).map_err(record(&op))?;
    }
    write_json(&tmp.join("state.json"), state)?;
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(io(&old))?;
    }
    if dst.exists() {
        std::fs::rename(&dst, &old).map_err(io(&dst))?;
    }
    std::fs::rename(&tmp, &dst).map_err(io(&dst))?;
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(io(&old))?;
    }
    Ok(())
}

/// The directory of checkpoint `name` under `run` (or the one moved aside by a killed save).
pub fn resolve(run: &Path, name: &str) -> Option<PathBuf> {
    [run.join(name), run.join(format!(".{name}.old"))]
        .into_iter()
        .find(|d| d.join("model.bpk").is_file() && d.join("state.json").is_file())
}

/// Loads a checkpoint's weights into a model built from `config`.
pub fn load_model(
    dir: &Path,
    config: &TrainConfig,
    device: &Device,
) -> Result<Forecaster, TrainError> {
    let mp = dir.join("model.bpk");
    if !mp.is_file() {
        return Err(TrainError::NoCheckpoint {
            path: dir.display().to_string(),
        });
    }
    config
        .forecaster
        .init(device)
        .try_load_file(&mp)
        .map_err(record(&mp))
}

/// Loads the optimizer state of a checkpoint into `optim`.
pub fn load_optimizer(dir: &Path, optim: ModuleOptimizer) -> Result<ModuleOptimizer, TrainError> {
    let op = dir.join("optimizer.bpk");
    optim.load(&op).map_err(record(&op))
}

/// A trained model ready for prediction: `run.json` plus the `best` checkpoint (falling back to
/// `last`).
pub fn open_run(run: &Path, device: &Device) -> Result<(RunInfo, Forecaster), TrainError> {
    let info_path = run.join("run.json");
    if !info_path.is_file() {
        return Err(TrainError::NoCheckpoint {
            path: run.display().to_string(),
        });
    }
    let info: RunInfo = read_json(&info_path)?;
    let dir = resolve(run, "best")
        .or_else(|| resolve(run, "last"))
        .ok_or_else(|| TrainError::NoCheckpoint {
            path: run.display().to_string(),
        })?;
    let model = load_model(&dir, &info.config, device)?;
    Ok((info, model))
}
