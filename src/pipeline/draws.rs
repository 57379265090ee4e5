//! `bench run --seeds N`: the synthetic crowd drawn again at the N − 1 seeds after the
//! scenario's own, each draw simulated, trained on and tested, so that the report can say how
//! much its transfer result depends on the draw ([`crate::report::run::draws`]).
//!
//! A draw is the scenario at another seed ([`Scenario::with_seed`]: `<name>_seed<S>`), its
//! dataset beside the first one as `<dir>_seed<S>`, its runs filed under that name like any
//! dataset's; all three are cached as `bench run` caches its first draw. The real side (its
//! runs, its test set) is the first draw's and is not repeated. Simulations, trainings and
//! evaluations each run side by side; the numbers do not depend on how many.

use std::path::{Path, PathBuf};

use super::cache::EvalCache;
use super::evaluate::evaluate_grid;
use super::job::{TrainData, TrainJob, TrainedRun, status_counts, train_all};
use super::progress::Progress;
use super::simulate::{SimStatus, ensure_dataset};
use super::{EvalSettings, PipelineError, Predictor, estimate};
use crate::data::{Dataset, Part, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::parallel::{into_results, run_queue};
use crate::report::run::Side;
use crate::report::run::draws::{Draw, DrawCell, DrawRun};
use crate::scenario::Scenario;
use crate::train::Preset;

/// The most draws `--seeds` takes: each one costs a simulation and a training per model.
pub const MAX_SEEDS: usize = 20;

/// The seeds of `n` draws: the scenario's own and the `n − 1` after it.
pub fn seeds(sc: &Scenario, n: usize) -> Vec<u64> {
    (0..n as u64).map(|k| sc.seed.wrapping_add(k)).collect()
}

/// The dataset directory of the draw at `seed`, beside the first draw's `first`.
pub fn draw_dir(first: &Path, seed: u64) -> PathBuf {
    beside(first, &format!("_seed{seed}"))
}

/// `dir` with `suffix` appended to its last component: a directory beside it (a draw's, an
/// ensemble member's, an augmented run's).
pub fn beside(dir: &Path, suffix: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.with_file_name(format!("{name}{suffix}"))
}

/// What the draws share with the first one.
pub struct DrawsInput<'a> {
    pub sc: &'a Scenario,
    /// The first draw's dataset directory.
    pub synthetic_dir: &'a Path,
    pub real_set: &'a WindowSet,
    pub models: &'a [ModelName],
    pub preset: Preset,
    pub runs: &'a Path,
    pub fresh: bool,
    pub cfg: &'a MetricConfig,
    pub settings: &'a EvalSettings,
    pub workers: usize,
    pub seeds: usize,
    /// The real split's mean agents per training window, which every draw's runs are matched to
    /// as the first draw's are ([`super::budget`]).
    pub real_agents: Option<f64>,
}

/// The draws after the first, in seed order, and a line of what was done.
pub fn extra_draws(
    inp: &DrawsInput,
    progress: &Progress,
) -> Result<(Vec<Draw>, String), PipelineError> {
    let scenarios: Vec<(Scenario, PathBuf)> = seeds(inp.sc, inp.seeds)
        .into_iter()
        .skip(1)
        .map(|s| (inp.sc.with_seed(s), draw_dir(inp.synthetic_dir, s)))
        .collect();
    let n = scenarios.len();
    progress.line(format!(
        "[4/6] draws: {n} more crowd{} of {} (seeds {}), each simulated, trained on and tested",
        if n == 1 { "" } else { "s" },
        inp.sc.name,
        scenarios
            .iter()
            .map(|(s, _)| s.seed.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));

    // Simulate every draw.
    let order: Vec<usize> = (0..n).collect();
    let slots = run_queue(n, &order, vec![(); inp.workers.min(n).max(1)], |_, i| {
        let (sc, dir) = &scenarios[i];
        let (ds, status) = ensure_dataset(sc, dir, inp.fresh, progress)?;
        progress.line(format!(
            "  draw seed {}: {} → {}",
            sc.seed,
            match status {
                SimStatus::Cached => "cached".to_string(),
                SimStatus::Simulated { loop_s, output, .. } => format!(
                    "simulated {} agent-steps in {loop_s:.1} s",
                    output.stats.agent_steps
                ),
            },
            dir.display()
        ));
        Ok::<_, PipelineError>(ds)
    });
    let datasets: Vec<Dataset> = into_results(slots, |i| {
        PipelineError::Usage(format!("simulating draw {} did not run", i + 1))
    })?;
    let sets: Vec<WindowSet> = scenarios
        .iter()
        .zip(&datasets)
        .map(|((sc, _), ds)| {
            Ok::<_, PipelineError>(
                WindowSet::load(ds, &sc.name, Part::Test, &inp.cfg.protocol)?
                    .subsample(inp.settings.max_windows, inp.settings.max_pairs),
            )
        })
        .collect::<Result<_, _>>()?;

    let (trained, train_line) = train_draws(inp, &scenarios, &datasets, progress)?;
    let mut draws = Vec::new();
    let mut computed = 0;
    for (d, ((sc, dir), set)) in scenarios.iter().zip(sets).enumerate() {
        let runs: Vec<&(ModelName, TrainedRun)> = trained
            .iter()
            .filter(|(draw, _)| *draw == d)
            .map(|(_, r)| r)
            .collect();
        let (draw, fresh_evals) = score_draw(inp, sc, dir, set, &runs, progress)?;
        computed += fresh_evals;
        draws.push(draw);
    }
    Ok((
        draws,
        format!("{n} more draws: {train_line}; {computed} evaluations computed"),
    ))
}

/// A run trained on a draw: `(draw index, (model, run))`.
type DrawTrained = (usize, (ModelName, TrainedRun));

/// Trains every learned model on every draw (side by side), with an estimate first. Returns
/// `(draw index, (model, run))` and a line of what was trained and reused.
fn train_draws(
    inp: &DrawsInput,
    scenarios: &[(Scenario, PathBuf)],
    datasets: &[Dataset],
    progress: &Progress,
) -> Result<(Vec<DrawTrained>, String), PipelineError> {
    let jobs: Vec<(usize, ModelName, TrainJob)> = scenarios
        .iter()
        .zip(datasets)
        .enumerate()
        .flat_map(|(d, ((sc, _), ds))| {
            inp.models.iter().filter(|m| m.is_learned()).map(move |&m| {
                (
                    d,
                    m,
                    TrainJob {
                        data: TrainData::Split(ds.clone()),
                        scene: sc.name.clone(),
                        model: m,
                        preset: inp.preset,
                        runs: inp.runs.to_path_buf(),
                        fresh: inp.fresh,
                        seed: None,
                        augment: Vec::new(),
                        match_agents: inp.real_agents,
                    },
                )
            })
        })
        .collect();
    let plans = jobs
        .iter()
        .map(|(_, _, j)| j.plan())
        .collect::<Result<Vec<_>, _>>()?;
    let mut to_train = 0;
    let mut total_s = 0.0;
    for plan in &plans {
        if plan.finished.is_none() {
            to_train += 1;
            total_s += estimate::train_s(&plan.cfg, &estimate::TrainCrowd::of(&plan.train_recs));
        }
    }
    let workers = inp.workers.min(jobs.len()).max(1);
    progress.line(format!(
        "  draws: {} training run{} ({})",
        jobs.len(),
        if jobs.len() == 1 { "" } else { "s" },
        if to_train == 0 {
            "all finished already".to_string()
        } else {
            format!(
                "{to_train} to train, about {}, {workers} side by side",
                estimate::human(total_s / workers as f64)
            )
        }
    ));
    let job_refs: Vec<&TrainJob> = jobs.iter().map(|(_, _, j)| j).collect();
    let runs = train_all(&job_refs, plans, workers, progress)?;
    let line = status_counts(runs.iter());
    Ok((
        jobs.into_iter()
            .zip(runs)
            .map(|((d, m, _), r)| (d, (m, r)))
            .collect(),
        line,
    ))
}

/// Evaluates one draw's runs and the baselines on its test set and on the real one. Returns the
/// draw and how many evaluations were computed (not cached).
fn score_draw(
    inp: &DrawsInput,
    sc: &Scenario,
    dir: &Path,
    set: WindowSet,
    runs: &[&(ModelName, TrainedRun)],
    progress: &Progress,
) -> Result<(Draw, usize), PipelineError> {
    let mut labelled: Vec<(String, Predictor, Option<Side>)> = Vec::new();
    for &m in inp.models {
        if m.is_learned() {
            for (_, r) in runs.iter().filter(|(rm, _)| *rm == m) {
                labelled.push((
                    format!("{} (trained on {})", m.name(), sc.name),
                    Predictor::open(&r.dir)?,
                    Some(Side::Synthetic),
                ));
            }
        } else {
            labelled.push((m.name().to_string(), Predictor::baseline(m)?, None));
        }
    }
    let (test_windows, test_agents, test_digest) = (set.windows.len(), set.agents(), set.digest());
    let predictors: Vec<(String, Predictor)> = labelled
        .iter()
        .map(|(l, p, _)| (l.clone(), p.clone()))
        .collect();
    let sets = [set, inp.real_set.clone()];
    let cells = evaluate_grid(
        &predictors,
        &sets,
        inp.cfg,
        inp.settings,
        &EvalCache::new(inp.runs),
        inp.fresh,
        inp.workers,
        progress,
        &format!("  draw seed {}:", sc.seed),
    );
    let mut out = Vec::new();
    let mut computed = 0;
    for c in cells {
        let e = c.result?;
        computed += usize::from(!c.cached);
        let (_, _, trained_on) = &labelled[c.predictor];
        out.push(DrawCell::of(*trained_on, Side::BOTH[c.set], &e.row));
    }
    let draw_runs = runs
        .iter()
        .zip(labelled.iter().filter(|(_, _, t)| t.is_some()))
        .map(|((m, r), (_, p, _))| draw_run(*m, r, p))
        .collect();
    Ok((
        Draw {
            seed: sc.seed,
            scenario: sc.name.clone(),
            dataset: dir.display().to_string(),
            test_windows,
            test_agents,
            test_digest,
            cells: out,
            runs: draw_runs,
        },
        computed,
    ))
}

/// A run's entry in its draw.
pub fn draw_run(model: ModelName, r: &TrainedRun, p: &Predictor) -> DrawRun {
    DrawRun {
        model: model.name().into(),
        dir: r.dir.display().to_string(),
        weights_sha256: p.weights_sha256(),
        training_revision: r.info.training_revision,
        epochs_done: r.state.epochs_done,
        best_epoch: r.state.best_epoch,
        best_val_ade_m: r.state.best_val_ade_m,
        train_windows_per_epoch: r.info.config.train_windows_per_epoch,
    }
}
