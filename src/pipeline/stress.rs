//! `bench stress FAMILY`: as obstacles get denser, which predictor keeps off them?
//!
//! A family is the scenario files of a folder, or those sharing a path prefix
//! (`scenarios/stress/density` → `scenarios/stress/density*.json`), one file per level. Every
//! level is simulated (cached as in `bench run`); every learned model is trained once on the
//! family (the train and val parts of all levels together, so no level is out of distribution);
//! every model, baselines included, is evaluated on each level's test part. A level that fails
//! (its simulation or an evaluation) is reported with its scenario, the others still run, and the
//! command exits 1 at the end.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::cache::EvalCache;
use super::evaluate::evaluate_grid;
use super::job::{TrainData, TrainJob, train_all};
use super::progress::Progress;
use super::simulate::ensure_dataset;
use super::{EvalSettings, PipelineError, Predictor};
use crate::data::{Part, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::report::rules::{metric_rules, sampling_rules};
use crate::report::stress::{Level, LevelRow, StressReport, StressRun};
use crate::scenario::{Scenario, load_scenario};
use crate::train::Preset;

/// What `bench stress` was asked.
#[derive(Debug, Clone)]
pub struct StressRequest {
    /// A folder of scenario files, or a path prefix.
    pub family: PathBuf,
    pub preset: Preset,
    pub models: Vec<ModelName>,
    /// The report directory (`None`: `reports/stress_<family>`).
    pub out: Option<PathBuf>,
    pub runs: PathBuf,
    /// Where the levels' datasets go (`<root>/<scenario name>`).
    pub synthetic_root: PathBuf,
    pub fresh: bool,
    pub workers: usize,
    pub sample_seed: u64,
}

/// The family's name and its scenario files, sorted: a folder's `*.json` (the JSON Schema
/// excluded), or the `*.json` files of the prefix's folder whose names start with the prefix.
pub fn family_files(family: &Path) -> Result<(String, Vec<PathBuf>), PipelineError> {
    let is_scenario = |p: &Path| {
        p.extension().is_some_and(|e| e == "json")
            && !p.to_string_lossy().ends_with(".schema.json")
            && p.is_file()
    };
    let (name, dir, prefix) = if family.is_dir() {
        let name = family
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "family".into());
        (name, family.to_path_buf(), String::new())
    } else {
        let prefix = family
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let dir = match family.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        (prefix.trim_end_matches('_').to_string(), dir, prefix)
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| {
                    is_scenario(p)
                        && p.file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with(&prefix))
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    if files.is_empty() {
        let tried = if prefix.is_empty() {
            format!("{}/*.json", dir.display())
        } else {
            format!("{}/{prefix}*.json", dir.display())
        };
        return Err(PipelineError::Usage(format!(
            "family {}: no scenario files match {tried}; expected a folder of scenario files or a path prefix they share",
            family.display()
        )));
    }
    Ok((name, files))
}

/// Loads every level; refuses (listing the files) when any is invalid or when the levels
/// disagree on the paired real scene or the protocol.
pub fn load_family(files: &[PathBuf]) -> Result<Vec<Scenario>, PipelineError> {
    let mut scenarios = Vec::new();
    let mut bad = Vec::new();
    for f in files {
        match load_scenario(f) {
            Ok(s) => scenarios.push(s),
            Err(e) => bad.push(e.to_string()),
        }
    }
    if !bad.is_empty() {
        return Err(PipelineError::Usage(format!(
            "{} of the family's {} scenario files are invalid:\n{}",
            bad.len(),
            files.len(),
            bad.join("\n")
        )));
    }
    let first = &scenarios[0];
    for s in &scenarios[1..] {
        for (what, a, b) in [
            (
                "real scene",
                format!("{:?}", first.real),
                format!("{:?}", s.real),
            ),
            (
                "protocol",
                format!("obs {} pred {}", first.protocol.obs, first.protocol.pred),
                format!("obs {} pred {}", s.protocol.obs, s.protocol.pred),
            ),
        ] {
            if a != b {
                return Err(PipelineError::Usage(format!(
                    "the family's levels disagree on the {what}: {} has {a}, {} has {b}; expected the same for every level",
                    first.path.display(),
                    s.path.display()
                )));
            }
        }
    }
    Ok(scenarios)
}

/// Obstacle area and walkable area (the bounds minus the obstacles), m².
pub fn obstacle_density(sc: &Scenario) -> (f64, f64) {
    let b = sc.bounds;
    let total = (b.max[0] - b.min[0]) * (b.max[1] - b.min[1]);
    let area: f64 = sc.obstacles.iter().map(|o| o.area_m2()).sum();
    (area, (total - area).max(0.0))
}

/// Runs the stress test. Bad input is an error; failed levels are in the report's `failures`.
pub fn stress(
    req: &StressRequest,
    progress: &Progress,
) -> Result<(StressReport, PathBuf), PipelineError> {
    let started = Instant::now();
    let (name, files) = family_files(&req.family)?;
    let scenarios = load_family(&files)?;
    let out = req
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(format!("stress_{name}")));
    crate::report::output::check_output(&out, "stress.json")?;
    let workers = crate::parallel::worker_count(req.workers, usize::MAX);
    let settings = EvalSettings::for_preset(req.preset, req.sample_seed);
    let cfg = MetricConfig::default();
    progress.line(format!(
        "[1/4] family {name}: {} levels ({}); preset {}; models {}",
        scenarios.len(),
        scenarios
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        req.preset.name(),
        req.models
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", ")
    ));

    // Simulate every level; a failed level is recorded and left out.
    let mut failures: Vec<String> = Vec::new();
    let mut levels: Vec<Level> = Vec::new();
    let mut datasets = Vec::new();
    for sc in &scenarios {
        let (obstacle_m2, walkable_m2) = obstacle_density(sc);
        let dir = req.synthetic_root.join(&sc.name);
        let mut level = Level {
            name: sc.name.clone(),
            file: sc.path.display().to_string(),
            description: sc.description.clone(),
            sha256: sc.sha256.clone(),
            seed: sc.seed,
            obstacle_m2,
            walkable_m2,
            density: obstacle_m2 / walkable_m2.max(1e-9),
            test_set: None,
            windows: 0,
            agents: 0,
            error: None,
        };
        match ensure_dataset(sc, &dir, req.fresh, progress) {
            Ok((ds, status)) => {
                progress.line(format!(
                    "[2/4] {}: {}",
                    sc.name,
                    match status {
                        super::simulate::SimStatus::Cached => "cached".to_string(),
                        super::simulate::SimStatus::Simulated { loop_s, .. } =>
                            format!("simulated in {loop_s:.1} s"),
                    }
                ));
                datasets.push(Some(ds));
            }
            Err(e) if !e.is_bad_input() => {
                let msg = format!("{}: {e}", sc.path.display());
                progress.line(format!("[2/4] level failed: {msg}"));
                level.error = Some(e.to_string());
                failures.push(msg);
                datasets.push(None);
            }
            Err(e) => return Err(e),
        }
        levels.push(level);
    }

    // The test sets, and the family's training data.
    let mut sets: Vec<WindowSet> = Vec::new();
    let mut set_level: Vec<usize> = Vec::new();
    let (mut train, mut val) = (Vec::new(), Vec::new());
    for (i, (sc, ds)) in scenarios.iter().zip(&datasets).enumerate() {
        let Some(ds) = ds else { continue };
        train.extend(ds.load(&sc.name, Part::Train)?);
        val.extend(ds.load(&sc.name, Part::Val)?);
        let set = WindowSet::load(ds, &sc.name, Part::Test, &cfg.protocol)?
            .subsample(settings.max_windows, settings.max_pairs);
        levels[i].test_set = Some(set.describe());
        levels[i].windows = set.windows.len();
        levels[i].agents = set.agents();
        if let Some(why) = set.empty_reason() {
            progress.line(format!("warning: {why}"));
        }
        sets.push(set);
        set_level.push(i);
    }

    // Train every learned model once on the family.
    let learned: Vec<ModelName> = req
        .models
        .iter()
        .copied()
        .filter(|m| m.is_learned())
        .collect();
    let jobs: Vec<TrainJob> = learned
        .iter()
        .map(|&m| TrainJob {
            data: TrainData::Recordings {
                name: format!("stress_{name}"),
                train: train.clone(),
                val: val.clone(),
            },
            scene: "family".into(),
            model: m,
            preset: req.preset,
            runs: req.runs.clone(),
            fresh: req.fresh,
            seed: None,
            augment: Vec::new(),
            match_agents: None,
        })
        .collect();
    progress.line(format!(
        "[3/4] train {} run{} on the family's {} train recordings",
        jobs.len(),
        if jobs.len() == 1 { "" } else { "s" },
        train.len()
    ));
    let plans = jobs
        .iter()
        .map(TrainJob::plan)
        .collect::<Result<Vec<_>, _>>()?;
    let trained = train_all(&jobs.iter().collect::<Vec<_>>(), plans, workers, progress)?;
    let mut predictors: Vec<(String, Predictor)> = Vec::new();
    let mut runs = Vec::new();
    for &m in &req.models {
        if m.is_learned() {
            let (_, run) = jobs
                .iter()
                .zip(&trained)
                .find(|(j, _)| j.model == m)
                .ok_or_else(|| PipelineError::Usage(format!("no run of {}", m.name())))?;
            let p = Predictor::open(&run.dir)?;
            runs.push(StressRun {
                model: m.name().into(),
                dir: run.dir.display().to_string(),
                status: run.status.name().into(),
                config: run.info.config.clone(),
                data_digest: run.info.data_digest.clone(),
                epochs_done: run.state.epochs_done,
                best_epoch: run.state.best_epoch,
                best_val_ade_m: run.state.best_val_ade_m,
                train_s: run.train_s,
            });
            predictors.push((m.name().to_string(), p));
        } else {
            predictors.push((m.name().to_string(), Predictor::baseline(m)?));
        }
    }

    // Evaluate everything on every level.
    let cells = evaluate_grid(
        &predictors,
        &sets,
        &cfg,
        &settings,
        &EvalCache::new(&req.runs),
        req.fresh,
        workers,
        progress,
        "[4/4]",
    );
    let mut rows = Vec::new();
    for c in cells {
        let li = set_level[c.set];
        match c.result {
            Ok(e) => {
                let mut row = e.row;
                row.preset = Some(req.preset.name().to_string());
                rows.push(LevelRow {
                    level: levels[li].name.clone(),
                    row,
                });
            }
            Err(e) => {
                let msg = format!("{}: {e}", levels[li].file);
                if levels[li].error.is_none() {
                    levels[li].error = Some(e.to_string());
                }
                failures.push(msg);
            }
        }
    }
    let dt_s = sets
        .first()
        .and_then(|s| s.recordings.first())
        .map_or(0.4, |r| r.dt_s);
    let report = StressReport {
        family: name,
        pattern: req.family.display().to_string(),
        preset: req.preset.name().into(),
        models: req.models.iter().map(|m| m.name().to_string()).collect(),
        crowdbench_version: crate::VERSION.into(),
        git_commit: env!("CROWDBENCH_GIT_COMMIT").into(),
        rules: serde_json::json!({
            "metrics": metric_rules(&cfg, dt_s),
            "sampling": sampling_rules(&settings),
            "density": "obstacle area (discs πr², benches length × depth, polygons; walls count 0) per m² of walkable space (the bounds minus the obstacles)",
            "training": "every learned model trained once on the train parts of all levels together (validated on their val parts), tested on each level's test part",
        }),
        levels,
        runs,
        rows,
        failures,
        figures: Vec::new(),
        wall_s: started.elapsed().as_secs_f64(),
    };
    Ok((report, out))
}
