//! Stage 3 of `bench run`: every learned model trained twice, on the synthetic dataset's
//! train/val parts and on the real scene's leave-one-out split, side by side, after an estimate
//! of the time the long stages will take. Split from `run` when `--seeds` grew it. The
//! synthetic runs' epochs hold at least as many agents as the real runs' ([`crate::pipeline::budget`]).

use super::{Checked, RunRequest, SideRun};
use crate::data::{Dataset, Part, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::pipeline::budget::agents_per_window;
use crate::pipeline::cache::EvalCache;
use crate::pipeline::job::{Plan, TrainData, TrainJob, status_counts, train_all};
use crate::pipeline::progress::Progress;
use crate::pipeline::{During, EvalSettings, PipelineError, Predictor, estimate};
use crate::report::run::Side;

/// The real split's mean agents per training window: what the synthetic runs' epochs are
/// matched to (`None` when no model is learned, or the split has no window).
pub(super) fn real_agents(req: &RunRequest, c: &Checked) -> Result<Option<f64>, PipelineError> {
    if !req.models.iter().any(|m| m.is_learned()) {
        return Ok(None);
    }
    let recs = c
        .real
        .load(&c.real_scene, Part::Train)
        .during(|| format!("reading the training part of {}", c.real_scene))?;
    Ok(agents_per_window(&recs))
}

/// Trains (or finds) every learned model's two runs, the synthetic ones' epochs raised to the
/// agents of the real ones' (`real_agents` a window, [`real_agents`]). Returns them and the
/// stage's detail line.
#[allow(clippy::too_many_arguments)]
pub(super) fn train_stage(
    req: &RunRequest,
    c: &Checked,
    syn: &Dataset,
    real_agents: Option<f64>,
    sets: &[WindowSet; 2],
    cfg: &MetricConfig,
    settings: &EvalSettings,
    workers: usize,
    progress: &Progress,
) -> Result<(Vec<SideRun>, String), PipelineError> {
    let sc = &c.scenario;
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
                    seed: None,
                    augment: Vec::new(),
                    match_agents: (side == Side::Synthetic).then_some(real_agents).flatten(),
                },
            )
        })
        .collect();
    let plans: Vec<Plan> = jobs
        .iter()
        .map(|(_, _, job)| job.plan())
        .collect::<Result<_, _>>()?;
    progress.line(estimate_line(&plans, sets, cfg, req, settings, workers)?);
    progress.line(format!(
        "[3/6] train {} run{} ({} side by side)",
        jobs.len(),
        if jobs.len() == 1 { "" } else { "s" },
        workers.min(jobs.len().max(1))
    ));
    let job_refs: Vec<&TrainJob> = jobs.iter().map(|(_, _, j)| j).collect();
    let trained = train_all(&job_refs, plans, workers, progress)?;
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
    let detail = status_counts(runs.iter().map(|r| &r.run));
    Ok((runs, detail))
}

/// The estimate printed before the long stages: the trainings still to do, and the
/// evaluations not in the cache (those of runs still to train count as not cached).
fn estimate_line(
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
    for plan in plans {
        if plan.finished.is_none() {
            to_train += 1;
            let crowd = estimate::TrainCrowd::of(&plan.train_recs);
            total += estimate::train_s(&plan.cfg, &crowd);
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
        "estimated time: about {} ({to_train} training run{} and {to_eval} evaluation{} to do, {workers} side by side; training rates of the 2-core development machine on 2026-12-24; a slower or busier machine takes longer){}",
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
