//! Checkpoint directories.
//!
//! ```text
//! <run>/run.json            config, data digest, backend, crate version (written once)
//! <run>/last/model.bpk      burn's `save_file` (burnpack) of the latest epoch's weights
//! <run>/last/optimizer.bpk  the Adam state (burn's `ModuleOptimizer::save`)
//! <run>/last/average.bpk    the moving average of the weights (runs with `weight_average`)
//! <run>/last/state.json     epochs done, best epoch, loss curve so far
//! <run>/last/digest.json    SHA-256 of the two .bpk files and of the config they belong to
//! <run>/best/…              the same for the epoch with the best validation ADE (its
//!                           `model.bpk` the averaged weights when the run averages them)
//! <run>/.lock               held (advisory file lock) by the one `bench train` writing the run
//! <run>/loss_curve.csv      epoch, train NLL, validation ADE/FDE, seconds
//! <run>/loss_curve.json     the same as JSON
//! ```
//!
//! A checkpoint is written into `<run>/.<name>.tmp-<pid>/` and renamed into place by
//! [`crate::fsutil::replace_dir`] (the previous one moved aside to `.<name>.old-<pid>` first), so
//! a killed run always leaves a complete checkpoint; [`resolve`] puts back one a kill left
//! aside. Loading checks `digest.json`: a truncated or swapped `.bpk`, or a checkpoint of another
//! config, is refused rather than scored or resumed.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::TrainError;
use super::config::TrainConfig;
use crate::data::Recording;
use crate::data::ethucy::sha256_hex;
use crate::model::backend::Device;
use crate::model::{Forecaster, InputScale};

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
    /// The inputs' spreads on the training windows, when the config normalises inputs
    /// ([`crate::model::input_scale`]; absent otherwise, as in runs written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_scale: Option<InputScale>,
    /// The training code's revision ([`super::REVISION`]; 0 in runs written before it was
    /// recorded).
    #[serde(default)]
    pub training_revision: u64,
    /// The datasets whose train parts were added to the split's (`bench train --augment`; absent
    /// for a run on its split alone). The data digest covers their recordings too.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub augment: Vec<String>,
    /// The CPU the run was started on ([`crate::machine`]: weights depend on it; absent in runs
    /// written before 2026-12-24). Not compared on `--resume`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu: Option<crate::machine::Cpu>,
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
    move |cause| TrainError::Io {
        path: path.display().to_string(),
        cause,
    }
}

/// `digest.json` of a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointDigest {
    pub model_sha256: String,
    /// `None` for `best/`, which keeps no optimizer state.
    pub optimizer_sha256: Option<String>,
    /// SHA-256 of `average.bpk`, in `last/` of a run that averages its weights (absent
    /// otherwise, as in every checkpoint written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub average_sha256: Option<String>,
    /// SHA-256 of the config (as JSON) the weights were trained with.
    pub config_sha256: String,
}

/// SHA-256 of a file's bytes.
fn file_sha256(path: &Path) -> Result<String, TrainError> {
    Ok(sha256_hex(&std::fs::read(path).map_err(io(path))?))
}

/// SHA-256 of a config's JSON.
pub fn config_sha256(config: &TrainConfig) -> String {
    sha256_hex(serde_json::to_string(config).unwrap_or_default().as_bytes())
}

fn corrupt(path: &Path, message: impl Into<String>) -> TrainError {
    TrainError::Corrupt {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// Checks the checkpoint in `dir` against its `digest.json` and `config`.
pub fn verify(dir: &Path, config: &TrainConfig, with_optimizer: bool) -> Result<(), TrainError> {
    let dp = dir.join("digest.json");
    if !dp.is_file() {
        return Err(corrupt(
            &dp,
            "missing; expected the digest every checkpoint of this version has (retrain the run)",
        ));
    }
    let d: CheckpointDigest = read_json(&dp)?;
    if d.config_sha256 != config_sha256(config) {
        return Err(corrupt(
            dir,
            "the weights belong to another config than run.json's; expected a checkpoint of this run",
        ));
    }
    let mp = dir.join("model.bpk");
    let found = file_sha256(&mp)?;
    if found != d.model_sha256 {
        return Err(corrupt(
            &mp,
            format!(
                "SHA-256 {}…, expected {}… (digest.json): the file is truncated or was replaced",
                &found[..12],
                &d.model_sha256[..d.model_sha256.len().min(12)]
            ),
        ));
    }
    if with_optimizer {
        let mut files = vec![("optimizer.bpk", d.optimizer_sha256.as_deref())];
        if config.weight_average.is_some() {
            files.push(("average.bpk", d.average_sha256.as_deref()));
        }
        for (name, want) in files {
            let path = dir.join(name);
            if !path.is_file() {
                return Err(corrupt(
                    &path,
                    "missing; expected the file digest.json lists (retrain the run)",
                ));
            }
            if file_sha256(&path)? != want.unwrap_or("") {
                return Err(corrupt(
                    &path,
                    "SHA-256 differs from digest.json: the file is truncated or was replaced",
                ));
            }
        }
    }
    Ok(())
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
    serde_json::from_str(&text).map_err(|e| corrupt(path, e.to_string()))
}

/// Saves model, optimizer, the weights' moving average and state as checkpoint `name` under
/// `run`.
pub fn save(
    run: &Path,
    name: &str,
    model: &Forecaster,
    optim: Option<&ModuleOptimizer>,
    average: Option<&Forecaster>,
    state: &TrainState,
    config: &TrainConfig,
) -> Result<(), TrainError> {
    crate::fsutil::replace_dir(
        &run.join(name),
        |tmp| {
            let mp = tmp.join("model.bpk");
            model.clone().save_file(&mp).map_err(record(&mp))?;
            let optimizer_sha256 = match optim {
                Some(o) => {
                    let op = tmp.join("optimizer.bpk");
                    o.save(&op).map_err(record(&op))?;
                    Some(file_sha256(&op)?)
                }
                None => None,
            };
            let average_sha256 = match average {
                Some(a) => {
                    let ap = tmp.join("average.bpk");
                    a.clone().save_file(&ap).map_err(record(&ap))?;
                    Some(file_sha256(&ap)?)
                }
                None => None,
            };
            write_json(&tmp.join("state.json"), state)?;
            let digest = CheckpointDigest {
                model_sha256: file_sha256(&mp)?,
                optimizer_sha256,
                average_sha256,
                config_sha256: config_sha256(config),
            };
            write_json(&tmp.join("digest.json"), &digest)
        },
        |p, cause| TrainError::Io {
            path: p.display().to_string(),
            cause,
        },
    )
}

/// The directory of checkpoint `name` under `run`. A checkpoint a killed save left moved aside
/// (`.<name>.old-<pid>` of a dead pid, `name` missing) is put back first, and the temporary
/// directories of dead savers removed.
pub fn resolve(run: &Path, name: &str) -> Option<PathBuf> {
    crate::fsutil::clean_leftovers(run, name);
    let d = run.join(name);
    (d.join("model.bpk").is_file() && d.join("state.json").is_file()).then_some(d)
}

/// Loads a checkpoint's weights into a model built from `config`, fed its inputs scaled by
/// `input_scale` (its run's; required when the config normalises inputs). No digest check:
/// callers that read a run, [`open_run`] and resume, [`verify`] it first.
pub fn load_model(
    dir: &Path,
    config: &TrainConfig,
    input_scale: Option<&InputScale>,
    device: &Device,
) -> Result<Forecaster, TrainError> {
    load_weights(dir, "model.bpk", config, input_scale, device)
}

/// [`load_model`] of the file `file` in `dir` (`model.bpk`, or `average.bpk` of `last/`).
pub fn load_weights(
    dir: &Path,
    file: &str,
    config: &TrainConfig,
    input_scale: Option<&InputScale>,
    device: &Device,
) -> Result<Forecaster, TrainError> {
    let mp = dir.join(file);
    if !mp.is_file() {
        return Err(TrainError::NoCheckpoint {
            path: dir.display().to_string(),
        });
    }
    if config.forecaster.normalise_inputs && input_scale.is_none() {
        let info = dir.parent().unwrap_or(dir).join("run.json");
        return Err(corrupt(
            &info,
            "config.forecaster.normalise_inputs is true but input_scale is missing; expected the spreads `bench train` measured",
        ));
    }
    let scale = input_scale.filter(|_| config.forecaster.normalise_inputs);
    Ok(config
        .forecaster
        .init(device)
        .try_load_file(&mp)
        .map_err(|e| corrupt(&mp, e.to_string()))?
        .with_input_scale(scale))
}

/// Loads the optimizer state of a checkpoint into `optim`.
pub fn load_optimizer(dir: &Path, optim: ModuleOptimizer) -> Result<ModuleOptimizer, TrainError> {
    let op = dir.join("optimizer.bpk");
    optim.load(&op).map_err(|e| corrupt(&op, e.to_string()))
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
    verify(&dir, &info.config, false)?;
    let model = load_model(&dir, &info.config, info.input_scale.as_ref(), device)?;
    Ok((info, model))
}
