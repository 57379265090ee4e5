//! One predictor scored on one window set, under a preset's evaluation settings.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{PipelineError, Predictor};
use crate::data::WindowSet;
use crate::eval::{MetricConfig, ScoreRow, score};
use crate::geometry::Point;
use crate::train::Preset;

/// Sampled rollouts per agent for the paper's protocol, and the best-of-K set.
pub const PAPER_SAMPLES: usize = 30;
pub const BEST_OF: usize = 20;

/// How much evaluation a preset spends: sampled rollouts, the best-of-K set, and how many
/// windows of a test set are scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct EvalSettings {
    /// Sampled rollouts per agent (the paper's protocol is their mean ADE / FDE).
    pub samples: usize,
    /// The first `best_of` samples form the best-of-K set.
    pub best_of: usize,
    /// Score at most this many windows of a test set, evenly spaced (`None`: all).
    pub max_windows: Option<usize>,
    /// Seed of the sampled rollouts.
    pub seed: u64,
}

impl EvalSettings {
    /// `paper` and `default`: 30 samples, best-of-20, every window (the field's protocol).
    /// `quick` (a smoke test): 10 samples, best-of-10, at most 120 windows per test set, so that
    /// it evaluates in seconds even on univ; its rows are marked `quick` wherever shown.
    pub fn for_preset(preset: Preset, seed: u64) -> EvalSettings {
        match preset {
            Preset::Paper | Preset::Default => EvalSettings {
                samples: PAPER_SAMPLES,
                best_of: BEST_OF,
                max_windows: None,
                seed,
            },
            Preset::Quick => EvalSettings {
                samples: 10,
                best_of: 10,
                max_windows: Some(120),
                seed,
            },
        }
    }

    /// The settings in words, for the output.
    pub fn describe(&self) -> String {
        format!(
            "{} sampled rollouts per agent (paper protocol: their mean), best-of-{}, {}, sample seed {}",
            self.samples,
            self.best_of,
            match self.max_windows {
                Some(k) => format!("at most {k} windows per test set (evenly spaced)"),
                None => "every window".into(),
            },
            self.seed
        )
    }
}

/// A scored (predictor, window set).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub row: ScoreRow,
    /// Point predictions `[window][agent][step]`, for figures.
    pub means: Vec<Vec<Vec<Point>>>,
    /// Seconds spent predicting and scoring.
    pub eval_s: f64,
}

/// Scores `predictor` on `set` (which the caller subsampled per `settings`).
pub fn evaluate(
    predictor: &Predictor,
    set: &WindowSet,
    cfg: &MetricConfig,
    settings: &EvalSettings,
    threads: usize,
) -> Result<Evaluation, PipelineError> {
    predictor.check_unseen(set)?;
    let t0 = Instant::now();
    let (preds, sampled) = predictor.predict(set, settings, threads)?;
    let tally = score(&set.recordings, &set.windows, &preds, cfg);
    let mut row = tally
        .row(
            &set.dataset,
            &set.scene,
            set.part.name(),
            predictor.model().name(),
        )
        .with_sampled(sampled);
    row.preset = predictor.preset().map(|p| p.name().to_string());
    Ok(Evaluation {
        row,
        means: preds.into_iter().map(|p| p.mean).collect(),
        eval_s: t0.elapsed().as_secs_f64(),
    })
}
