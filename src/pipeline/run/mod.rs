//! `bench run SCENARIO`: a scenario all the way to a report, synthetic beside real.
//!
//! 1. validate the scenario and find its paired real scene; check the output path;
//! 2. simulate it into its synthetic dataset (cached by scenario digest and crate version);
//! 3. train every learned model twice, on the synthetic dataset's train/val parts and on the
//!    real scene's leave-one-out split (cached runs, [`super::job`]);
//! 4. evaluate every model on both test sets: the transfer matrix (cached evaluations); with
//!    `--seeds N`, the same for N − 1 more draws of the crowd ([`super::draws`]);
//! 5. the crowd statistics of both datasets side by side;
//! 6. the typed report, written by `report::run::write`.

mod assemble;
mod train;

use std::path::PathBuf;
use std::time::Instant;

use super::cache::EvalCache;
use super::evaluate::evaluate_grid;
use super::job::{TrainJob, TrainedRun};
use super::progress::Progress;
use super::simulate::{SimStatus, default_dir, ensure_dataset};
use super::{EvalSettings, Evaluation, PipelineError, Predictor};
use crate::data::{Dataset, Part, Protocol, Recording, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::report::run::draws::Draw;
use crate::report::run::figures::FigureData;
use crate::report::run::{RunReport, Side, StageTime};
use crate::scenario::{Scenario, limits_of, load_scenario_with};
use crate::train::Preset;

/// What `bench run` was asked.
#[derive(Debug, Clone)]
pub struct RunRequest {
    pub scenario: PathBuf,
    pub preset: Preset,
    pub models: Vec<ModelName>,
    /// The report directory (`None`: `reports/<scenario name>`).
    pub out: Option<PathBuf>,
    /// The runs root (training runs and the evaluation cache).
    pub runs: PathBuf,
    /// The real dataset the scenario's `real` scene belongs to.
    pub real_dataset: String,
    /// The synthetic dataset directory (`None`: `datasets/synthetic/<name>`).
    pub synthetic_dir: Option<PathBuf>,
    /// Recompute every stage instead of reusing its cache.
    pub fresh: bool,
    /// Jobs side by side (0: one per core).
    pub workers: usize,
    pub sample_seed: u64,
    /// Lift the scenario size limits (`--allow-large`).
    pub allow_large: bool,
    /// Draws of the synthetic crowd: the scenario's seed and the `seeds − 1` after it
    /// ([`super::draws`]; 1: the scenario's own draw only).
    pub seeds: usize,
}

/// Everything `bench run` computed: the report and the data its figures are drawn from.
pub struct RunOutcome {
    pub report: RunReport,
    pub figures: FigureData,
    pub out: PathBuf,
}

/// Stage 1: the scenario, its real scene, the output path. Nothing is written.
pub struct Checked {
    pub scenario: Scenario,
    pub real: Dataset,
    pub real_scene: String,
    pub out: PathBuf,
    pub synthetic_dir: PathBuf,
}

/// Validates the request before anything runs.
pub fn check(req: &RunRequest) -> Result<Checked, PipelineError> {
    let sc = load_scenario_with(&req.scenario, &limits_of(req.allow_large))?;
    let real_scene = sc.real.clone().ok_or_else(|| {
        PipelineError::Usage(format!(
            "{}: real: missing; expected the paired real scene (one of {}) so the report can put the synthetic crowd beside it",
            req.scenario.display(),
            crate::scenario::REAL_SCENES.join(", ")
        ))
    })?;
    let real = Dataset::open(&req.real_dataset)?;
    real.scene(&real_scene)?;
    if sc.protocol != Protocol::default() {
        return Err(PipelineError::Usage(format!(
            "{}: protocol: found obs {} pred {}, expected obs 8 pred 12 (the real scenes' protocol; the transfer matrix compares like with like)",
            req.scenario.display(),
            sc.protocol.obs,
            sc.protocol.pred
        )));
    }
    if req.models.is_empty() {
        return Err(PipelineError::Usage(
            "--models: empty; expected at least one model".into(),
        ));
    }
    if !(1..=super::draws::MAX_SEEDS).contains(&req.seeds) {
        return Err(PipelineError::Usage(format!(
            "--seeds: {}; expected 1 to {} draws of the synthetic crowd",
            req.seeds,
            super::draws::MAX_SEEDS
        )));
    }
    let out = req
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(&sc.name));
    crate::report::output::check_output(&out, "report.json")?;
    let synthetic_dir = req
        .synthetic_dir
        .clone()
        .unwrap_or_else(|| default_dir(&sc));
    for seed in super::draws::seeds(&sc, req.seeds) {
        let dir = if seed == sc.seed {
            synthetic_dir.clone()
        } else {
            super::draws::draw_dir(&synthetic_dir, seed)
        };
        if !crate::sim::dataset::replaceable(&dir) {
            return Err(crate::sim::dataset::WriteError::Occupied { path: dir }.into());
        }
    }
    Ok(Checked {
        scenario: sc,
        real,
        real_scene,
        out,
        synthetic_dir,
    })
}

/// A stage's wall clock.
struct Clock(Instant);

impl Clock {
    fn start() -> Clock {
        Clock(Instant::now())
    }
    fn stage(&self, stage: &str, detail: String) -> StageTime {
        StageTime {
            stage: stage.into(),
            wall_s: self.0.elapsed().as_secs_f64(),
            detail,
        }
    }
}

/// One learned run and the side it was trained on.
struct SideRun {
    model: ModelName,
    side: Side,
    job: TrainJob,
    run: TrainedRun,
}

/// Runs the whole pipeline: each stage below is a function, timed into `stages`.
pub fn run(req: &RunRequest, progress: &Progress) -> Result<RunOutcome, PipelineError> {
    let total = Instant::now();
    let mut stages = Vec::new();
    let clock = Clock::start();
    let c = check(req)?;
    let sc = &c.scenario;
    let settings = EvalSettings::for_preset(req.preset, req.sample_seed);
    let workers = crate::parallel::worker_count(req.workers, usize::MAX);
    progress.line(checked_line(req, &c));
    stages.push(clock.stage("validate", "ok".into()));

    let clock = Clock::start();
    let (syn, detail) = simulate_stage(req, &c, progress)?;
    stages.push(clock.stage("simulate", detail));

    let cfg = MetricConfig::default();
    let sets = [
        WindowSet::load(&syn, &sc.name, Part::Test, &cfg.protocol)?
            .subsample(settings.max_windows, settings.max_pairs),
        WindowSet::load(&c.real, &c.real_scene, Part::Test, &cfg.protocol)?
            .subsample(settings.max_windows, settings.max_pairs),
    ];
    let warnings: Vec<String> = sets.iter().filter_map(WindowSet::empty_reason).collect();
    for w in &warnings {
        progress.line(format!("warning: {w}"));
    }

    let clock = Clock::start();
    let real_agents = train::real_agents(req, &c)?;
    let (runs, detail) = train::train_stage(
        req,
        &c,
        &syn,
        real_agents,
        &sets,
        &cfg,
        &settings,
        workers,
        progress,
    )?;
    stages.push(clock.stage("train", detail));

    let clock = Clock::start();
    let predictors = predictors_of(req, &runs)?;
    let evals = evaluate_all(&predictors, &sets, &cfg, &settings, req, workers, progress)?;
    let computed = evals.iter().filter(|(_, _, cached)| !cached).count();
    let detail = format!(
        "{} evaluations: {} cached, {computed} computed",
        evals.len(),
        evals.len() - computed
    );
    stages.push(clock.stage("evaluate", detail));

    // The other draws of the crowd (`--seeds`).
    let extra_draws = if req.seeds > 1 {
        let clock = Clock::start();
        let (draws, detail) = draws_stage(
            req,
            &c,
            &sets[1],
            real_agents,
            &cfg,
            &settings,
            workers,
            progress,
        )?;
        stages.push(clock.stage("draws", detail));
        draws
    } else {
        Vec::new()
    };

    let clock = Clock::start();
    let crowd = crowd_stage(&c, &syn, &sets[1], progress)?;
    stages.push(clock.stage("crowd statistics", "computed".into()));

    let k = assemble::Computed {
        c,
        sets,
        runs,
        predictors,
        evals,
        extra_draws,
        synthetic_full: crowd.synthetic_full,
        real_full: crowd.real_full,
        stats: crowd.stats,
        crowd_stats: crowd.json,
        warnings,
        cfg,
        settings,
    };
    Ok(assemble::assemble(req, k, stages, total))
}

/// Stage 1's line: what was checked and where the report goes.
fn checked_line(req: &RunRequest, c: &Checked) -> String {
    let models: Vec<&str> = req.models.iter().map(|m| m.name()).collect();
    format!(
        "[1/6] {}: ok ({}, paired with {}/{}); preset {}; models {}; report → {}",
        req.scenario.display(),
        c.scenario.name,
        c.real.card.name,
        c.real_scene,
        req.preset.name(),
        models.join(", "),
        c.out.display()
    )
}

/// Stage 2: the synthetic dataset, simulated or from its cache, and the stage's detail.
fn simulate_stage(
    req: &RunRequest,
    c: &Checked,
    progress: &Progress,
) -> Result<(Dataset, String), PipelineError> {
    let sc = &c.scenario;
    let (syn, status) = ensure_dataset(sc, &c.synthetic_dir, req.fresh, progress)?;
    let detail = match &status {
        SimStatus::Cached => format!(
            "cached: {} was simulated from the same scenario (sha256 {}…, seed {}) by crowdbench {}",
            c.synthetic_dir.display(),
            &sc.sha256[..12],
            sc.seed,
            crate::VERSION
        ),
        SimStatus::Simulated { loop_s, output, .. } => format!(
            "simulated {} agent-steps in {:.1} s → {}",
            output.stats.agent_steps,
            loop_s,
            c.synthetic_dir.display()
        ),
    };
    progress.line(format!("[2/6] simulate {}: {detail}", sc.name));
    Ok((syn, detail))
}

/// Stage 4's predictors, in `--models` order: each learned model once per training side (the
/// order of `runs`), each baseline once with no side.
fn predictors_of(
    req: &RunRequest,
    runs: &[SideRun],
) -> Result<Vec<(Option<Side>, Predictor)>, PipelineError> {
    let mut predictors = Vec::new();
    for &m in &req.models {
        if m.is_learned() {
            for r in runs.iter().filter(|r| r.model == m) {
                predictors.push((Some(r.side), Predictor::open(&r.run.dir)?));
            }
        } else {
            predictors.push((None, Predictor::baseline(m)?));
        }
    }
    Ok(predictors)
}

/// Stage 4b: the `--seeds − 1` draws after the scenario's own ([`super::draws`]).
#[allow(clippy::too_many_arguments)]
fn draws_stage(
    req: &RunRequest,
    c: &Checked,
    real_set: &WindowSet,
    real_agents: Option<f64>,
    cfg: &MetricConfig,
    settings: &EvalSettings,
    workers: usize,
    progress: &Progress,
) -> Result<(Vec<Draw>, String), PipelineError> {
    let input = super::draws::DrawsInput {
        sc: &c.scenario,
        synthetic_dir: &c.synthetic_dir,
        real_set,
        models: &req.models,
        preset: req.preset,
        runs: &req.runs,
        fresh: req.fresh,
        cfg,
        settings,
        workers,
        seeds: req.seeds,
        real_agents,
    };
    super::draws::extra_draws(&input, progress)
}

/// Stage 5's result: both crowds' recordings and their statistics.
struct Crowd {
    synthetic_full: Vec<Recording>,
    real_full: Vec<Recording>,
    stats: [crate::data::stats::CrowdStats; 2],
    json: serde_json::Value,
}

/// Stage 5: the crowd statistics of the whole synthetic recording (every part) beside the real
/// test part's recordings.
fn crowd_stage(
    c: &Checked,
    syn: &Dataset,
    real_set: &WindowSet,
    progress: &Progress,
) -> Result<Crowd, PipelineError> {
    let sc = &c.scenario;
    let synthetic_full: Vec<Recording> = [Part::Train, Part::Val, Part::Test]
        .into_iter()
        .map(|p| syn.load(&sc.name, p))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .flatten()
        .collect();
    let real_full = real_set.recordings.clone();
    let stats = crate::report::run::figures::crowd_stats_pair(&synthetic_full, &real_full);
    let json = crate::report::run::figures::crowd_stats_json(&stats);
    progress.line(format!(
        "[5/6] crowd statistics of {} ({} recordings) and {}/{} ({} recordings)",
        sc.name,
        synthetic_full.len(),
        c.real.card.name,
        c.real_scene,
        real_full.len()
    ));
    Ok(Crowd {
        synthetic_full,
        real_full,
        stats,
        json,
    })
}

/// Every (predictor, test set) evaluation, from the cache when it has it. Returns
/// `(predictor index · 2 + set index, evaluation, cached)` in that order; the first failure
/// fails the run.
fn evaluate_all(
    predictors: &[(Option<Side>, Predictor)],
    sets: &[WindowSet; 2],
    cfg: &MetricConfig,
    settings: &EvalSettings,
    req: &RunRequest,
    workers: usize,
    progress: &Progress,
) -> Result<Vec<(usize, Evaluation, bool)>, PipelineError> {
    let labelled: Vec<(String, Predictor)> = predictors
        .iter()
        .map(|(side, p)| {
            let label = format!(
                "{}{}",
                p.model().name(),
                side.map(|s| format!(" (trained on {})", s.name()))
                    .unwrap_or_default()
            );
            (label, p.clone())
        })
        .collect();
    let cells = evaluate_grid(
        &labelled,
        sets,
        cfg,
        settings,
        &EvalCache::new(&req.runs),
        req.fresh,
        workers,
        progress,
        "[4/6]",
    );
    cells
        .into_iter()
        .map(|c| Ok((c.predictor * 2 + c.set, c.result?, c.cached)))
        .collect()
}
