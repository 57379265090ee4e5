//! Training the graph forecasters (stage: train/val `Window`s → checkpoint directory).
//!
//! `config` holds the settings and presets, `loop` the hand-written loop (teacher-forced
//! Gaussian NLL, Adam, global-norm clipping, rotation augmentation, validation ADE each epoch,
//! best checkpoint, early stopping), `start` a run's beginning (`run.json`, a fresh model or
//! the resumed one, the loss curve files), `checkpoint` the directory layout, `average` the
//! optional moving average of the weights, `obstacle_loss` the optional obstacle term of the
//! loss.

pub mod average;
pub mod checkpoint;
pub mod config;
mod epoch;
pub mod lock;
pub mod r#loop;
pub mod obstacle_loss;
pub mod shards;
mod start;
pub mod step;

pub use checkpoint::{EpochRecord, RunInfo, TrainState, open_run};
pub use config::{Preset, TrainConfig};
pub use r#loop::{TrainOptions, TrainOutcome, clip_global_norm, train};

/// Revision of the training code's output, recorded in every run's `run.json`
/// (`training_revision`). Raise it with any change that gives the same config and data other
/// weights (the order of the windows, the loss, the steps): `bench run`, `bench table` and
/// `bench stress` reuse a finished run only if it names this revision as well as the config and
/// the data digest, which alone let a changed trainer's runs pass for current, and `--resume`
/// refuses to continue a run of another revision.
/// 1: an epoch holds the preset's windows even when the training set is smaller
/// ([`epoch`], 2026-12-18); runs written before name no revision and read as 0.
pub const REVISION: u64 = 1;

/// Errors of training and checkpoint handling.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The OS error is printed once, in the message (it is not also the error's source).
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    /// Writing a record (a checkpoint, a JSON file) failed.
    #[error("{path}: {message}")]
    Record { path: String, message: String },
    /// A checkpoint or record that cannot be read back as written.
    #[error("{path}: corrupt checkpoint: {message}")]
    Corrupt { path: String, message: String },
    #[error(
        "{path}: another `bench train` (pid {pid}) is writing this run; wait for it, or choose another --out"
    )]
    Busy { path: String, pid: String },
    #[error(
        "{path}: --resume: run.json is missing; expected a run directory that `bench train` started (nothing to resume here)"
    )]
    NothingToResume { path: String },
    #[error(
        "{path}: no checkpoint there; expected a directory `bench train` wrote (run.json, best/ or last/)"
    )]
    NoCheckpoint { path: String },
    #[error(
        "{path}: a training run is already there; pass --resume to continue it, or choose another --out"
    )]
    Exists { path: String },
    #[error(
        "{path}: cannot resume: the run was started with a different {what}; expected the same config and data"
    )]
    Mismatch { path: String, what: &'static str },
    #[error(
        "training stopped: the loss became {value} at epoch {epoch}, batch {batch}; the last good checkpoint is kept in {kept}"
    )]
    NonFiniteLoss {
        epoch: usize,
        batch: usize,
        value: f32,
        kept: String,
    },
    #[error("no training windows: the train split has no window with at least 2 pedestrians")]
    NoWindows,
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
}

impl TrainError {
    /// Whether the error is the user's input (exit code 2) rather than a failure of the run.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            TrainError::NoCheckpoint { .. }
                | TrainError::Exists { .. }
                | TrainError::Mismatch { .. }
                | TrainError::Corrupt { .. }
                | TrainError::Busy { .. }
                | TrainError::NothingToResume { .. }
                | TrainError::NoWindows
                | TrainError::Model(crate::model::ModelError::NonFinite { .. })
        )
    }
}
