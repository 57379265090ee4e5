//! The evaluation cache: one JSON file per (predictor, window set, metric config, evaluation
//! settings, crate version), named by the SHA-256 of those inputs, under `<runs>/.cache/eval/`.
//!
//! A `bench run` whose inputs did not change reads its scores back instead of rolling the models
//! out again. Entries are written atomically; an unreadable entry is a miss, recomputed and
//! replaced.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::PipelineError;
use super::evaluate::{EvalSettings, Evaluation};
use crate::data::WindowSet;
use crate::eval::MetricConfig;

/// The evaluation cache under a runs root.
#[derive(Debug, Clone)]
pub struct EvalCache {
    pub dir: PathBuf,
}

/// A cache entry: what it was computed from (for a reader) and the result.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Entry {
    crowdbench_version: String,
    predictor: String,
    window_set: String,
    window_set_digest: String,
    evaluation: Evaluation,
}

impl EvalCache {
    pub fn new(runs: &Path) -> EvalCache {
        EvalCache {
            dir: runs.join(".cache").join("eval"),
        }
    }

    /// The key of an evaluation: SHA-256 over every input of its numbers.
    pub fn key(
        predictor_digest: &str,
        set: &WindowSet,
        cfg: &MetricConfig,
        settings: &EvalSettings,
    ) -> String {
        let mut h = Sha256::new();
        for part in [
            crate::VERSION.to_string(),
            predictor_digest.to_string(),
            set.digest(),
            serde_json::to_string(cfg).unwrap_or_default(),
            serde_json::to_string(settings).unwrap_or_default(),
        ] {
            h.update(part.as_bytes());
            h.update(b"\n");
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }

    fn path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.json"))
    }

    /// The cached evaluation of `key`, if there is a readable one.
    pub fn get(&self, key: &str) -> Option<Evaluation> {
        let text = std::fs::read_to_string(self.path(key)).ok()?;
        let e: Entry = serde_json::from_str(&text).ok()?;
        Some(e.evaluation)
    }

    /// Whether `key` has an entry (not checked for readability).
    pub fn exists(&self, key: &str) -> bool {
        self.path(key).is_file()
    }

    /// Stores an evaluation under `key`.
    pub fn put(
        &self,
        key: &str,
        predictor: &str,
        set: &WindowSet,
        evaluation: &Evaluation,
    ) -> Result<(), PipelineError> {
        let entry = Entry {
            crowdbench_version: crate::VERSION.to_string(),
            predictor: predictor.to_string(),
            window_set: set.describe(),
            window_set_digest: set.digest(),
            evaluation: evaluation.clone(),
        };
        let path = self.path(key);
        let text = serde_json::to_string(&entry).map_err(|e| PipelineError::Io {
            path: path.clone(),
            message: e.to_string(),
        })?;
        crate::fsutil::write_atomic(&path, text.as_bytes())
            .map_err(|e| PipelineError::io(&path, &e))
    }
}
