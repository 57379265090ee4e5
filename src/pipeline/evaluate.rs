//! One predictor scored on one window set, under a preset's evaluation settings.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{PipelineError, Predictor};
use crate::data::WindowSet;
use crate::eval::{MetricConfig, ScoreRow, score};
use crate::geometry::Point;
use crate::model::predict::Sampling;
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
    /// And at most about this many agent pairs (`agents²` summed over the kept windows): fewer
    /// windows of a dense crowd ([`WindowSet::subsample`](crate::data::WindowSet::subsample)).
    pub max_pairs: Option<usize>,
    /// Seed of the sampled rollouts.
    pub seed: u64,
    /// How the samples are drawn (absent when the paper's, so that the cache keys of earlier
    /// evaluations stay the same).
    #[serde(default, skip_serializing_if = "Sampling::is_sequential")]
    pub sampling: Sampling,
}

impl EvalSettings {
    /// `paper`, `default` and `long`: 30 samples, best-of-20, every window (the field's
    /// protocol).
    /// `quick` (a smoke test): 10 samples, best-of-10, at most 120 windows and about 20 000
    /// agent pairs per test set, so that it evaluates in seconds even on a dense crowd (univ: 947
    /// windows of 25.7 agents on average); its rows are marked `quick` wherever shown.
    ///
    /// The samples are drawn the way the preset trains: `paper` and `quick` teacher-force, so
    /// their Gaussians are those of the next step given the past and are sampled step by step
    /// (the paper's); `default` and `long` train on their own mean rollout (scheduled sampling,
    /// P = 1), so their Gaussians are the spread of the rollout's error at each step and are
    /// sampled around the mean rollout (chosen on the validation parts; README, "Sampled
    /// rollouts").
    pub fn for_preset(preset: Preset, seed: u64) -> EvalSettings {
        match preset {
            Preset::Paper | Preset::Default | Preset::Long => EvalSettings {
                samples: PAPER_SAMPLES,
                best_of: BEST_OF,
                max_windows: None,
                max_pairs: None,
                seed,
                sampling: if preset != Preset::Paper {
                    Sampling::AroundMean
                } else {
                    Sampling::Sequential
                },
            },
            Preset::Quick => EvalSettings {
                samples: 10,
                best_of: 10,
                max_windows: Some(120),
                max_pairs: Some(20_000),
                seed,
                sampling: Sampling::Sequential,
            },
        }
    }

    /// These settings with the samples drawn as `sampling` says, if it says (a command line's
    /// `--sampling`).
    pub fn with_sampling(mut self, sampling: Option<Sampling>) -> EvalSettings {
        if let Some(s) = sampling {
            self.sampling = s;
        }
        self
    }

    /// The settings in words, for the output.
    pub fn describe(&self) -> String {
        format!(
            "{} sampled rollouts per agent ({}; paper protocol: their mean), best-of-{}, {}, sample seed {}",
            self.samples,
            self.sampling.describe(),
            self.best_of,
            match (self.max_windows, self.max_pairs) {
                (Some(k), Some(p)) => format!(
                    "at most {k} windows and about {p} agent pairs per test set (evenly spaced)"
                ),
                (Some(k), None) => format!("at most {k} windows per test set (evenly spaced)"),
                (None, Some(p)) => format!("about {p} agent pairs per test set (evenly spaced)"),
                (None, None) => "every window".into(),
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
            &predictor.label(),
        )
        .with_sampled(sampled);
    row.preset = predictor.preset().map(|p| p.name().to_string());
    Ok(Evaluation {
        row,
        means: preds.into_iter().map(|p| p.mean).collect(),
        eval_s: t0.elapsed().as_secs_f64(),
    })
}

/// One cell of an evaluation grid.
#[derive(Debug)]
pub struct GridCell {
    pub predictor: usize,
    pub set: usize,
    pub result: Result<Evaluation, PipelineError>,
    /// Read from the cache rather than computed.
    pub cached: bool,
}

/// Every predictor on every set (`(label, predictor)`; cell `p · sets + s`), from the cache
/// where it has the cell (unless `fresh`), the rest computed `workers` side by side and stored.
/// A failing cell does not stop the others: each cell carries its own result.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_grid(
    predictors: &[(String, Predictor)],
    sets: &[WindowSet],
    cfg: &MetricConfig,
    settings: &EvalSettings,
    cache: &super::cache::EvalCache,
    fresh: bool,
    workers: usize,
    progress: &super::progress::Progress,
    stage: &str,
) -> Vec<GridCell> {
    use super::cache::EvalCache;
    let n = predictors.len() * sets.len();
    let cell = |i: usize| (i / sets.len(), i % sets.len());
    let keys: Vec<String> = (0..n)
        .map(|i| {
            let (p, s) = cell(i);
            EvalCache::key(&predictors[p].1.digest(), &sets[s], cfg, settings)
        })
        .collect();
    let cached: Vec<Option<Evaluation>> = keys
        .iter()
        .map(|k| if fresh { None } else { cache.get(k) })
        .collect();
    let todo: Vec<usize> = (0..n).filter(|&i| cached[i].is_none()).collect();
    progress.line(format!(
        "{stage} evaluate {n} (model, test set) pairs: {} cached, {} to compute ({})",
        n - todo.len(),
        todo.len(),
        settings.describe()
    ));
    let bar = progress.bar(todo.len() as u64, "evaluating", "pairs");
    let threads = if workers > 1 { 1 } else { 0 };
    let slots = crate::parallel::run_queue(
        n,
        &todo,
        vec![(); workers.min(todo.len()).max(1)],
        |_, i| {
            let (p, s) = cell(i);
            let (label, predictor) = &predictors[p];
            let set = &sets[s];
            let what = || format!("evaluating {label} on {}", set.describe());
            let result = evaluate(predictor, set, cfg, settings, threads)
                .map_err(|e| e.during(what()))
                .and_then(|e| {
                    cache.put(&keys[i], &predictor.digest(), set, &e)?;
                    Ok(e)
                });
            if let Some(b) = &bar {
                b.inc(1);
            }
            match &result {
                Ok(e) => progress.line(format!(
                    "  {label} on {}: ADE/FDE {} ({:.1} s)",
                    set.describe(),
                    crate::report::pair(e.row.ade_m, e.row.fde_m),
                    e.eval_s
                )),
                Err(e) => progress.line(format!("  error: {e}")),
            }
            // The queue goes on after a failed cell: the error travels inside the result.
            Ok::<_, std::convert::Infallible>(result)
        },
    );
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    cached
        .into_iter()
        .zip(slots)
        .enumerate()
        .map(|(i, (hit, slot))| {
            let (p, s) = cell(i);
            let (result, cached) = match (hit, slot) {
                (Some(e), _) => (Ok(e), true),
                (None, Some(Ok(r))) => (r, false),
                (None, _) => (
                    Err(PipelineError::Usage(format!(
                        "evaluation of {} did not run",
                        predictors[p].0
                    ))),
                    false,
                ),
            };
            GridCell {
                predictor: p,
                set: s,
                result,
                cached,
            }
        })
        .collect()
}
