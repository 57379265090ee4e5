//! `bench table`: every (model, scene) job of a dataset, side by side: train what is missing,
//! evaluate on the scene's test part (or read the evaluation back from the cache under
//! `<runs>/.cache/eval/`), collect the rows (and each model's average row).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use super::cache::EvalCache;
use super::job::{AugmentSource, TrainData, TrainJob, TrainedRun, summary_line};
use super::progress::Progress;
use super::{EvalSettings, PipelineError, Predictor, evaluate};
use crate::data::{Dataset, Part, WindowSet};
use crate::eval::{MetricConfig, ScoreRow, average_row};
use crate::model::ModelName;
use crate::report::rules::{metric_rules, sampling_rules};
use crate::report::table::{DatasetRef, JobTiming, TableReport};
use crate::train::{Preset, TrainConfig};

/// What to tabulate.
#[derive(Debug, Clone)]
pub struct TableRequest {
    pub dataset: Dataset,
    pub scenes: Vec<String>,
    pub models: Vec<ModelName>,
    pub preset: Preset,
    pub runs: PathBuf,
    pub settings: EvalSettings,
    /// Jobs side by side.
    pub workers: usize,
    /// Runs per learned model and scene: 1, or a seed ensemble of K (the preset's seed and the
    /// K − 1 after it), scored as one row `<model>_xK`.
    pub members: usize,
    /// Datasets whose train parts are added to every learned run's training data, each with
    /// the real scene its card pairs it with (`real`): on that scene's split it is left out,
    /// since a crowd fitted to the held-out scene would put its data into training.
    pub augment: Vec<(AugmentSource, Option<String>)>,
}

impl TableRequest {
    /// The datasets added to `scene`'s training runs (those not fitted to `scene`).
    pub fn augment_for(&self, scene: &str) -> Vec<AugmentSource> {
        self.augment
            .iter()
            .filter(|(_, real)| real.as_deref() != Some(scene))
            .map(|(a, _)| a.clone())
            .collect()
    }
}

/// The seed of member `k` of a learned model's ensemble: `None` (the preset's, the canonical
/// run) for the first, the preset's seed + k after it.
pub fn member_seed(preset: Preset, model: ModelName, k: usize) -> Option<u64> {
    let seed = TrainConfig::preset(preset, model).ok()?.seed;
    (k > 0).then(|| seed + k as u64)
}

/// The training job of member `k` of a learned model's ensemble on `scene` (k = 0: the run of a
/// table without members).
pub fn member_job(req: &TableRequest, scene: &str, model: ModelName, k: usize) -> TrainJob {
    TrainJob {
        data: TrainData::Split(req.dataset.clone()),
        scene: scene.to_string(),
        model,
        preset: req.preset,
        runs: req.runs.clone(),
        fresh: false,
        seed: member_seed(req.preset, model, k),
        augment: req.augment_for(scene),
        match_agents: None,
    }
}

/// The name of a model's rows: `<model>_xK` for a learned model's ensemble of K.
pub fn row_label(model: ModelName, members: usize) -> String {
    if model.is_learned() && members > 1 {
        format!("{}_x{members}", model.name())
    } else {
        model.name().to_string()
    }
}

/// The paper's scene order where the dataset has those scenes, then the rest sorted.
pub fn ordered(mut scenes: Vec<String>) -> Vec<String> {
    let paper = ["eth", "hotel", "zara1", "zara2", "univ"];
    scenes.sort_by_key(|s| {
        (
            paper.iter().position(|p| p == s).unwrap_or(paper.len()),
            s.clone(),
        )
    });
    scenes
}

/// One (model, scene) job: train if missing, then evaluate.
fn run_job(
    req: &TableRequest,
    cfg: &MetricConfig,
    model: ModelName,
    set: &WindowSet,
    progress: &Progress,
) -> Result<(ScoreRow, JobTiming), PipelineError> {
    let mut runs = Vec::new();
    let predictor = if model.is_learned() {
        // An ensemble's members train one after another inside this job (jobs run side by
        // side already).
        for k in 0..req.members.max(1) {
            let job = member_job(req, &set.scene, model, k);
            let run = job.ensure(progress)?;
            progress.line(summary_line(&job, &run));
            runs.push(run);
        }
        let dirs: Vec<PathBuf> = runs.iter().map(|r| r.dir.clone()).collect();
        Predictor::open_ensemble(&dirs)?
    } else {
        Predictor::baseline(model)?
    };
    let label = predictor.label();
    // An evaluation already computed from the same weights, window set, metric config and
    // settings is read back (the cache `bench run` uses), so a table killed after hours, or
    // rerun with one more model, redoes only what is missing.
    let cache = EvalCache::new(&req.runs);
    let digest = predictor.digest();
    let key = EvalCache::key(&digest, set, cfg, &req.settings);
    let (e, eval_cached) = match cache.get(&key) {
        Some(e) => (e, true),
        None => {
            // Side by side with other jobs, each job predicts on one thread.
            let threads = if req.workers > 1 { 1 } else { 0 };
            let e = evaluate(&predictor, set, cfg, &req.settings, threads)
                .map_err(|e| e.during(format!("evaluating {label} on {}", set.describe())))?;
            cache.put(&key, &digest, set, &e)?;
            (e, false)
        }
    };
    let mut row = e.row;
    row.preset = Some(req.preset.name().to_string());
    progress.line(format!(
        "{label} on {}: ADE/FDE {} (eval {:.1} s{})",
        set.describe(),
        crate::report::pair(row.ade_m, row.fde_m),
        e.eval_s,
        if eval_cached {
            ", read from the cache"
        } else {
            ""
        }
    ));
    // An ensemble's timing: its members' statuses joined by `+`, their training seconds summed,
    // their rates averaged (over the members that trained).
    let trained: Vec<&TrainedRun> = runs.iter().filter(|r| r.train_s.is_some()).collect();
    let rates: Vec<f64> = trained.iter().filter_map(|r| r.windows_per_s).collect();
    let timing = JobTiming {
        model: label,
        scene: set.scene.clone(),
        run: (!runs.is_empty()).then(|| {
            let names: Vec<&str> = runs.iter().map(|r| r.status.name()).collect();
            names.join("+")
        }),
        train_s: (!trained.is_empty()).then(|| trained.iter().filter_map(|r| r.train_s).sum()),
        train_windows_per_s: (!rates.is_empty())
            .then(|| rates.iter().sum::<f64>() / rates.len() as f64),
        eval_s: e.eval_s,
        eval_cached,
        checkpoints: predictor.checkpoint_refs(),
    };
    Ok((row, timing))
}

/// Runs the table: jobs longest first (learned models before baselines, scenes with the most
/// padded agent pairs first), results in job order.
pub fn table(req: &TableRequest, progress: &Progress) -> Result<TableReport, PipelineError> {
    let started = Instant::now();
    let cfg = MetricConfig::default();
    let mut sets: BTreeMap<&str, WindowSet> = BTreeMap::new();
    for scene in &req.scenes {
        let set = WindowSet::load(&req.dataset, scene, Part::Test, &cfg.protocol)?
            .subsample(req.settings.max_windows, req.settings.max_pairs);
        if let Some(why) = set.empty_reason() {
            progress.line(format!("warning: {why}"));
        }
        sets.insert(scene, set);
    }
    let jobs: Vec<(ModelName, &str)> = req
        .models
        .iter()
        .flat_map(|&m| req.scenes.iter().map(move |s| (m, s.as_str())))
        .collect();
    let cost: BTreeMap<&str, usize> = sets
        .iter()
        .map(|(&s, t)| (s, t.windows.iter().map(|w| w.agents.len().pow(2)).sum()))
        .collect();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&i| {
        let (m, s) = jobs[i];
        (!m.is_learned(), std::cmp::Reverse(cost[s]), i)
    });
    let workers = crate::parallel::worker_count(req.workers, jobs.len());
    let req = TableRequest {
        workers,
        ..req.clone()
    };
    let slots = crate::parallel::run_queue(jobs.len(), &order, vec![(); workers], |_, i| {
        let (model, scene) = jobs[i];
        run_job(&req, &cfg, model, &sets[scene], progress)
    });
    let results = crate::parallel::into_results(slots, |i| {
        PipelineError::Usage(format!(
            "table job {} on {} did not run",
            jobs[i].0.name(),
            jobs[i].1
        ))
    })?;
    let mut rows = Vec::new();
    let mut timing = Vec::new();
    let mut results = results.into_iter();
    for _ in &req.models {
        let mut model_rows = Vec::new();
        for _ in &req.scenes {
            if let Some((row, t)) = results.next() {
                timing.push(t);
                model_rows.push(row);
            }
        }
        if model_rows.len() > 1 {
            let refs: Vec<&ScoreRow> = model_rows.iter().collect();
            let avg = average_row(&refs);
            model_rows.push(avg);
        }
        rows.extend(model_rows);
    }
    let mut train_configs = BTreeMap::new();
    for &m in &req.models {
        if m.is_learned() {
            train_configs.insert(m.name().to_string(), TrainConfig::preset(req.preset, m)?);
        }
    }
    // Every scene's list (empty where each dataset was fitted to it), when any was given.
    let augment = if !req.augment.is_empty() && req.models.iter().any(|m| m.is_learned()) {
        req.scenes
            .iter()
            .map(|s| {
                (
                    s.clone(),
                    req.augment_for(s).into_iter().map(|a| a.name).collect(),
                )
            })
            .collect()
    } else {
        BTreeMap::new()
    };
    Ok(TableReport {
        crowdbench_version: crate::VERSION.to_string(),
        protocol: metric_rules(&cfg, req.dataset.card.format.dt_s),
        sampling: sampling_rules(&req.settings),
        dataset: DatasetRef {
            name: req.dataset.card.name.clone(),
            path: req.dataset.root.display().to_string(),
        },
        preset: req.preset.name().to_string(),
        scenes: req.scenes.clone(),
        models: req
            .models
            .iter()
            .map(|&m| row_label(m, req.members))
            .collect(),
        test_sets: req
            .scenes
            .iter()
            .map(|s| sets[s.as_str()].describe())
            .collect(),
        train_configs,
        timing,
        jobs_side_by_side: workers,
        wall_s: started.elapsed().as_secs_f64(),
        augment,
        cpu: Some(crate::machine::Cpu::this_machine()),
        rows,
    })
}
