//! The driving layer: strings the stages together for the commands (as rapier's `pipeline/`
//! drives its stages).
//!
//! - [`predictor`]: a predictor is a baseline or a checkpoint (which knows its model and the
//!   dataset it was trained on);
//! - [`evaluate`]: one predictor on one [`WindowSet`](crate::data::WindowSet) → a score row
//!   (and the point predictions), under the evaluation settings of a preset;
//! - [`job`]: a learned model's run, trained if missing (reused when its config and data
//!   digest match, resumed when unfinished);
//! - [`cache`]: content-addressed caches keyed by the digests of their inputs;
//! - [`table`] and [`run`]: the `bench table` and `bench run` pipelines, built from jobs.
//!
//! `cli/` only parses arguments, calls in here and writes what comes back.

pub mod augment;
pub mod budget;
pub mod cache;
pub mod ci;
pub mod draws;
pub mod estimate;
pub mod evaluate;
pub mod job;
pub mod members;
pub mod predictor;
pub mod progress;
pub mod run;
pub mod simulate;
pub mod stress;
pub mod table;

use std::path::PathBuf;

pub use evaluate::{EvalSettings, Evaluation, evaluate};
pub use predictor::Predictor;

/// Errors of the pipeline: a stage's error, or a request that makes no sense.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error(transparent)]
    Data(#[from] crate::data::DataError),
    #[error(transparent)]
    Train(#[from] crate::train::TrainError),
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    #[error(transparent)]
    Write(#[from] crate::sim::dataset::WriteError),
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// A file the pipeline writes or reads (the path named once; the OS message once).
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    /// A request that parses but makes no sense (exit code 2).
    #[error("{0}")]
    Usage(String),
    /// A stage failed; `what` says which (training hh on hotel, evaluating …).
    #[error("{what}")]
    Stage {
        what: String,
        #[source]
        source: Box<PipelineError>,
    },
}

impl PipelineError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, e: &std::io::Error) -> PipelineError {
        PipelineError::Io {
            path: path.into(),
            message: e.to_string(),
        }
    }

    /// Wraps the error with what was being done.
    pub fn during(self, what: impl Into<String>) -> PipelineError {
        PipelineError::Stage {
            what: what.into(),
            source: Box::new(self),
        }
    }

    /// Whether the user's input is at fault (exit code 2) rather than the run (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            PipelineError::Data(_) | PipelineError::Scenario(_) | PipelineError::Usage(_) => true,
            PipelineError::Model(e) => e.is_bad_input(),
            PipelineError::Train(e) => e.is_bad_input(),
            PipelineError::Write(crate::sim::dataset::WriteError::Occupied { .. }) => true,
            PipelineError::Report(e) => e.is_bad_input(),
            PipelineError::Stage { source, .. } => source.is_bad_input(),
            PipelineError::Sim(_) | PipelineError::Write(_) | PipelineError::Io { .. } => false,
        }
    }
}

/// Adds "what was being done" to a result's error.
pub trait During<T> {
    fn during(self, what: impl FnOnce() -> String) -> Result<T, PipelineError>;
}

impl<T, E: Into<PipelineError>> During<T> for Result<T, E> {
    fn during(self, what: impl FnOnce() -> String) -> Result<T, PipelineError> {
        self.map_err(|e| e.into().during(what()))
    }
}
