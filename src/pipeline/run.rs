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

use std::path::PathBuf;
use std::time::Instant;

use serde_json::json;

use super::cache::EvalCache;
use super::evaluate::evaluate_grid;
use super::job::{Plan, RunStatus, TrainData, TrainJob, TrainedRun, summary_line};
use super::progress::Progress;
use super::simulate::{SimStatus, default_dir, ensure_dataset};
use super::{EvalSettings, Evaluation, PipelineError, Predictor, estimate};
use crate::data::{Dataset, Part, Protocol, Recording, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::report::figures::FigureFile;
use crate::report::rules::{metric_rules, sampling_rules};
use crate::report::run::draws::{Draw, DrawCell};
use crate::report::run::figures::{FigureData, Predicted};
use crate::report::run::{
    Cell, Provenance, ReportRow, RunEntry, RunReport, ScenarioRef, Side, StageTime, TestSet,
    Timing, TransferRow,
};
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

/// Runs the whole pipeline.
pub fn run(req: &RunRequest, progress: &Progress) -> Result<RunOutcome, PipelineError> {
    let total = Instant::now();
    let mut stages = Vec::new();
    let clock = Clock::start();
    let c = check(req)?;
    let sc = &c.scenario;
    let settings = EvalSettings::for_preset(req.preset, req.sample_seed);
    let workers = crate::parallel::worker_count(req.workers, usize::MAX);
    progress.line(format!(
        "[1/6] {}: ok ({}, paired with {}/{}); preset {}; models {}; report → {}",
        req.scenario.display(),
        sc.name,
        c.real.card.name,
        c.real_scene,
        req.preset.name(),
        req.models
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", "),
        c.out.display()
    ));
    stages.push(clock.stage("validate", "ok".into()));

    // 2. Simulate.
    let clock = Clock::start();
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
    stages.push(clock.stage("simulate", detail));

    let cfg = MetricConfig::default();
    let sets = [
        WindowSet::load(&syn, &sc.name, Part::Test, &cfg.protocol)?
            .subsample(settings.max_windows, settings.max_pairs),
        WindowSet::load(&c.real, &c.real_scene, Part::Test, &cfg.protocol)?
            .subsample(settings.max_windows, settings.max_pairs),
    ];
    let mut warnings: Vec<String> = sets.iter().filter_map(WindowSet::empty_reason).collect();
    for w in &warnings {
        progress.line(format!("warning: {w}"));
    }

    // 3. Train.
    let clock = Clock::start();
    let learned: Vec<ModelName> = req
        .models
        .iter()
        .copied()
        .filter(|m| m.is_learned())
        .collect();
    let jobs: Vec<(ModelName, Side, TrainJob)> = learned
        .iter()
        .flat_map(|&m| {
            [
                (m, Side::Synthetic, syn.clone(), sc.name.clone()),
                (m, Side::Real, c.real.clone(), c.real_scene.clone()),
            ]
        })
        .map(|(m, side, dataset, scene)| {
            (
                m,
                side,
                TrainJob {
                    data: TrainData::Split(dataset),
                    scene,
                    model: m,
                    preset: req.preset,
                    runs: req.runs.clone(),
                    fresh: req.fresh,
                },
            )
        })
        .collect();
    let plans: Vec<Plan> = jobs
        .iter()
        .map(|(_, _, job)| job.plan())
        .collect::<Result<_, _>>()?;
    progress.line(estimate_line(
        &jobs, &plans, &sets, &cfg, req, &settings, workers,
    )?);
    progress.line(format!(
        "[3/6] train {} run{} ({} side by side)",
        jobs.len(),
        if jobs.len() == 1 { "" } else { "s" },
        workers.min(jobs.len().max(1))
    ));
    let order: Vec<usize> = (0..jobs.len()).collect();
    let plans: Vec<std::sync::Mutex<Option<Plan>>> = plans
        .into_iter()
        .map(|p| std::sync::Mutex::new(Some(p)))
        .collect();
    let slots = crate::parallel::run_queue(
        jobs.len(),
        &order,
        vec![(); workers.min(jobs.len().max(1))],
        |_, i| {
            let (_, _, job) = &jobs[i];
            let plan = match plans[i].lock() {
                Ok(mut p) => p.take(),
                Err(_) => None,
            };
            let run = match plan {
                Some(p) => job.run_plan(p, progress)?,
                None => job.ensure(progress)?,
            };
            progress.line(format!("  {}", summary_line(job, &run)));
            Ok::<_, PipelineError>(run)
        },
    );
    let trained = crate::parallel::into_results(slots, |i| {
        PipelineError::Usage(format!("training {} did not run", jobs[i].2.label()))
    })?;
    let runs: Vec<SideRun> = jobs
        .into_iter()
        .zip(trained)
        .map(|((model, side, job), run)| SideRun {
            model,
            side,
            job,
            run,
        })
        .collect();
    let count = |s: RunStatus| runs.iter().filter(|r| r.run.status == s).count();
    stages.push(clock.stage(
        "train",
        format!(
            "{} trained, {} resumed, {} reused",
            count(RunStatus::Trained),
            count(RunStatus::Resumed),
            count(RunStatus::Reused)
        ),
    ));

    // 4. Evaluate every predictor on both test sets.
    let clock = Clock::start();
    let mut predictors: Vec<(Option<Side>, Predictor)> = Vec::new();
    for &m in &req.models {
        if m.is_learned() {
            for r in runs.iter().filter(|r| r.model == m) {
                predictors.push((Some(r.side), Predictor::open(&r.run.dir)?));
            }
        } else {
            predictors.push((None, Predictor::baseline(m)?));
        }
    }
    let evals = evaluate_all(&predictors, &sets, &cfg, &settings, req, workers, progress)?;
    let computed = evals.iter().filter(|(_, _, cached)| !cached).count();
    stages.push(clock.stage(
        "evaluate",
        format!(
            "{} evaluations: {} cached, {computed} computed",
            evals.len(),
            evals.len() - computed
        ),
    ));

    // 4b. The other draws of the crowd (`--seeds`).
    let extra_draws = if req.seeds > 1 {
        let clock = Clock::start();
        let (draws, detail) = super::draws::extra_draws(
            &super::draws::DrawsInput {
                sc,
                synthetic_dir: &c.synthetic_dir,
                real_set: &sets[1],
                models: &req.models,
                preset: req.preset,
                runs: &req.runs,
                fresh: req.fresh,
                cfg: &cfg,
                settings: &settings,
                workers,
                seeds: req.seeds,
            },
            progress,
        )?;
        stages.push(clock.stage("draws", detail));
        draws
    } else {
        Vec::new()
    };

    // 5. Crowd statistics.
    let clock = Clock::start();
    let synthetic_full: Vec<Recording> = [Part::Train, Part::Val, Part::Test]
        .into_iter()
        .map(|p| syn.load(&sc.name, p))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .flatten()
        .collect();
    let real_full = sets[1].recordings.clone();
    let stats = crate::report::run::figures::crowd_stats_pair(&synthetic_full, &real_full);
    let crowd_stats = crate::report::run::figures::crowd_stats_json(&stats);
    progress.line(format!(
        "[5/6] crowd statistics of {} ({} recordings) and {}/{} ({} recordings)",
        sc.name,
        synthetic_full.len(),
        c.real.card.name,
        c.real_scene,
        real_full.len()
    ));
    stages.push(clock.stage("crowd statistics", "computed".into()));

    // 6. The report.
    let mut rows = Vec::new();
    let mut means = Vec::new();
    let mut eval_timing = Vec::new();
    for (pi, si, e, cached) in evals.iter().map(|(i, e, c)| (i / 2, i % 2, e, *c)) {
        let (trained_on, p) = &predictors[pi];
        let test = Side::BOTH[si];
        let mut row = e.row.clone();
        row.preset = Some(req.preset.name().to_string());
        eval_timing.push(json!({
            "model": p.model().name(),
            "trained_on": trained_on.map(Side::name),
            "test": test.name(),
            "cached": cached,
            "eval_s": if cached { None } else { Some(e.eval_s) },
        }));
        means.push(Predicted {
            model: p.model(),
            trained_on: *trained_on,
            test,
            means: e.means.clone(),
        });
        rows.push(ReportRow {
            test,
            trained_on: *trained_on,
            row,
        });
    }
    let run_entries: Vec<RunEntry> = runs
        .iter()
        .zip(predictors.iter().filter(|(s, _)| s.is_some()))
        .map(|(r, (_, p))| run_entry(r, p))
        .collect();
    let run_timing = runs
        .iter()
        .map(|r| {
            json!({
                "model": r.model.name(), "trained_on": r.side.name(), "dir": r.run.dir.display().to_string(),
                "status": r.run.status.name(), "train_s": r.run.train_s, "windows_per_s": r.run.windows_per_s,
                "epoch_seconds": r.run.state.history.iter().map(|e| e.seconds).collect::<Vec<_>>(),
            })
        })
        .collect();
    let transfer = transfer_rows(&req.models, &rows);
    let draws = if extra_draws.is_empty() {
        Vec::new()
    } else {
        let first = first_draw(&c, &sets[0], &rows, &runs, &predictors);
        std::iter::once(first).chain(extra_draws).collect()
    };
    let draw_spreads = crate::report::run::draws::spreads(
        &draws,
        &req.models
            .iter()
            .map(|m| (m.name().to_string(), m.is_learned()))
            .collect::<Vec<_>>(),
    );
    if learned.is_empty() {
        warnings.push(
            "no learned model among --models: the transfer matrix holds the baselines only".into(),
        );
    }
    let test_sets = Side::BOTH
        .iter()
        .zip(&sets)
        .map(|(&side, s)| TestSet {
            side,
            dataset: s.dataset.clone(),
            scene: s.scene.clone(),
            part: s.part.name().into(),
            files: s.files(),
            description: s.describe(),
            windows: s.windows.len(),
            windows_available: s.windows_available,
            agents: s.agents(),
            digest: s.digest(),
            empty_reason: s.empty_reason(),
        })
        .collect();
    let report = RunReport {
        title: format!(
            "{} beside {}/{} (preset {})",
            sc.name,
            c.real.card.name,
            c.real_scene,
            req.preset.name()
        ),
        scenario: ScenarioRef {
            name: sc.name.clone(),
            file: req.scenario.display().to_string(),
            description: sc.description.clone(),
            sha256: sc.sha256.clone(),
            seed: sc.seed,
            real_scene: c.real_scene.clone(),
        },
        provenance: Provenance {
            crowdbench_version: crate::VERSION.into(),
            git_commit: env!("CROWDBENCH_GIT_COMMIT").into(),
            backend: crate::model::backend::BACKEND.into(),
            cores: crate::parallel::worker_count(0, usize::MAX),
            preset: req.preset.name().into(),
            models: req.models.iter().map(|m| m.name().to_string()).collect(),
            sample_seed: req.sample_seed,
            synthetic_dataset: c.synthetic_dir.display().to_string(),
            real_dataset: c.real.root.display().to_string(),
        },
        rules: json!({
            "metrics": metric_rules(&cfg, c.real.card.format.dt_s),
            "sampling": sampling_rules(&settings),
            "transfer": "cells[trained on][tested on], sides [synthetic, real]; delta_test_ade_m = ADE on the synthetic test set − ADE on the real one (per training side); delta_train_ade_m = ADE trained on synthetic − ADE trained on real (per test side); baselines have no training side",
            "crowd_stats": "synthetic: every part of the synthetic dataset (the whole simulated recording); real: the real scene's test part (the full recordings of its camera)",
        }),
        test_sets,
        runs: run_entries,
        rows,
        transfer,
        draws,
        draw_spreads,
        crowd_stats,
        figures: Vec::<FigureFile>::new(),
        warnings,
        timing: Timing {
            stages,
            runs: run_timing,
            evaluations: eval_timing,
            total_s: total.elapsed().as_secs_f64(),
        },
    };
    let [syn_set, real_set] = sets;
    Ok(RunOutcome {
        report,
        figures: FigureData {
            synthetic_full,
            real_full,
            sets: [syn_set, real_set],
            means,
            stats,
        },
        out: c.out,
    })
}

/// The estimate printed before the long stages: the trainings still to do, and the
/// evaluations not in the cache (those of runs still to train count as not cached).
fn estimate_line(
    jobs: &[(ModelName, Side, TrainJob)],
    plans: &[Plan],
    sets: &[WindowSet; 2],
    cfg: &MetricConfig,
    req: &RunRequest,
    settings: &EvalSettings,
    workers: usize,
) -> Result<String, PipelineError> {
    let cache = EvalCache::new(&req.runs);
    let mut total = 0.0;
    let mut to_train = 0;
    let mut to_eval = 0;
    let mut add_evals = |p: Option<&Predictor>, learned: bool, total: &mut f64| {
        for s in sets {
            let hit = !req.fresh
                && p.is_some_and(|p| cache.exists(&EvalCache::key(&p.digest(), s, cfg, settings)));
            if !hit {
                to_eval += 1;
                *total += estimate::eval_s(s, settings, learned);
            }
        }
    };
    for ((_, _, job), plan) in jobs.iter().zip(plans) {
        if plan.finished.is_none() {
            to_train += 1;
            let crowd = estimate::TrainCrowd::of(&plan.train_recs);
            total += estimate::train_s(&job.config()?, &crowd);
            add_evals(None, true, &mut total);
        } else {
            let p = Predictor::open(&plan.dir)?;
            add_evals(Some(&p), true, &mut total);
        }
    }
    for m in req.models.iter().filter(|m| !m.is_learned()) {
        let p = Predictor::baseline(*m)?;
        add_evals(Some(&p), false, &mut total);
    }
    Ok(format!(
        "estimated time: about {} ({to_train} training run{} and {to_eval} evaluation{} to do, {workers} side by side; rates of the 2-core development machine on 2026-12-17; a slower or busier machine takes longer){}",
        estimate::human(total / workers.max(1) as f64),
        if to_train == 1 { "" } else { "s" },
        if to_eval == 1 { "" } else { "s" },
        if req.seeds > 1 {
            format!(
                "; the {} other draws of the crowd come after, estimated once simulated",
                req.seeds - 1
            )
        } else {
            String::new()
        }
    ))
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

fn run_entry(r: &SideRun, p: &Predictor) -> RunEntry {
    let weights = match p {
        Predictor::Learned(c) => c.weights_sha256.clone(),
        Predictor::Baseline(_) => String::new(),
    };
    RunEntry {
        model: r.model.name().into(),
        trained_on: r.side,
        dataset: r.job.dataset_name().to_string(),
        scene: r.job.scene.clone(),
        dir: r.run.dir.display().to_string(),
        config: r.run.info.config.clone(),
        data_digest: r.run.info.data_digest.clone(),
        weights_sha256: weights,
        training_revision: r.run.info.training_revision,
        epochs_done: r.run.state.epochs_done,
        best_epoch: r.run.state.best_epoch,
        best_val_ade_m: r.run.state.best_val_ade_m,
        finished: r.run.state.finished.clone(),
        history: r.run.state.history.iter().map(Into::into).collect(),
    }
}

/// The first draw (the scenario's own seed) as a [`Draw`], from the sections' rows and runs.
fn first_draw(
    c: &Checked,
    syn_set: &WindowSet,
    rows: &[ReportRow],
    runs: &[SideRun],
    predictors: &[(Option<Side>, Predictor)],
) -> Draw {
    let cells = rows
        .iter()
        .filter(|r| r.trained_on != Some(Side::Real))
        .map(|r| DrawCell {
            model: r.row.model.clone(),
            trained_on: r.trained_on,
            test: r.test,
            ade_m: r.row.ade_m,
            fde_m: r.row.fde_m,
            obstacle_col_pct: r.row.obstacle_col_pct,
        })
        .collect();
    let draw_runs = runs
        .iter()
        .zip(predictors.iter().filter(|(s, _)| s.is_some()))
        .filter(|(r, _)| r.side == Side::Synthetic)
        .map(|(r, (_, p))| super::draws::draw_run(r.model, &r.run, p))
        .collect();
    Draw {
        seed: c.scenario.seed,
        scenario: c.scenario.name.clone(),
        dataset: c.synthetic_dir.display().to_string(),
        test_windows: syn_set.windows.len(),
        test_agents: syn_set.agents(),
        test_digest: syn_set.digest(),
        cells,
        runs: draw_runs,
    }
}

fn transfer_rows(models: &[ModelName], rows: &[ReportRow]) -> Vec<TransferRow> {
    let cell = |m: ModelName, trained: Option<Side>, test: Side| -> Cell {
        let r = rows
            .iter()
            .find(|r| r.row.model == m.name() && r.trained_on == trained && r.test == test);
        Cell {
            ade_m: r.and_then(|r| r.row.ade_m),
            fde_m: r.and_then(|r| r.row.fde_m),
            obstacle_col_pct: r.and_then(|r| r.row.obstacle_col_pct),
        }
    };
    let diff = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| a - b);
    models
        .iter()
        .map(|&m| {
            let learned = m.is_learned();
            let train_sides: [Option<Side>; 2] = if learned {
                [Some(Side::Synthetic), Some(Side::Real)]
            } else {
                [None, None]
            };
            let cells = [0, 1].map(|t| Side::BOTH.map(|test| cell(m, train_sides[t], test)));
            let empty = Cell {
                ade_m: None,
                fde_m: None,
                obstacle_col_pct: None,
            };
            let cells = if learned {
                cells
            } else {
                [cells[0], [empty; 2]]
            };
            TransferRow {
                model: m.name().into(),
                learned,
                delta_test_ade_m: [0, 1].map(|t| diff(cells[t][0].ade_m, cells[t][1].ade_m)),
                delta_train_ade_m: if learned {
                    [0, 1].map(|s| diff(cells[0][s].ade_m, cells[1][s].ade_m))
                } else {
                    [None, None]
                },
                cells,
            }
        })
        .collect()
}
