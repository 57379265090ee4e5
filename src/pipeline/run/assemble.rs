//! Stage 6 of `bench run`: the typed report assembled from what the stages computed: the
//! score rows, the runs, the transfer matrix, the draws. Split from `run` when `--seeds` grew it.

use std::time::Instant;

use serde_json::json;

use super::{Checked, RunOutcome, RunRequest, SideRun};
use crate::data::{Recording, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::pipeline::{EvalSettings, Evaluation, Predictor};
use crate::report::figures::FigureFile;
use crate::report::rules::{metric_rules, sampling_rules};
use crate::report::run::draws::{Draw, DrawCell, DrawSpread};
use crate::report::run::figures::{FigureData, Predicted};
use crate::report::run::{
    Cell, Provenance, ReportRow, RunEntry, RunReport, ScenarioRef, Side, StageTime, TestSet,
    Timing, TransferRow,
};

/// What the stages before the report computed.
pub(super) struct Computed {
    pub c: Checked,
    pub sets: [WindowSet; 2],
    pub runs: Vec<SideRun>,
    pub predictors: Vec<(Option<Side>, Predictor)>,
    /// `(predictor index · 2 + set index, evaluation, cached)`.
    pub evals: Vec<(usize, Evaluation, bool)>,
    /// The draws after the first (`--seeds`).
    pub extra_draws: Vec<Draw>,
    pub synthetic_full: Vec<Recording>,
    pub real_full: Vec<Recording>,
    pub stats: [crate::data::stats::CrowdStats; 2],
    pub crowd_stats: serde_json::Value,
    pub warnings: Vec<String>,
    pub cfg: MetricConfig,
    pub settings: EvalSettings,
}

/// The report and its figures' data.
pub(super) fn assemble(
    req: &RunRequest,
    k: Computed,
    stages: Vec<StageTime>,
    total: Instant,
) -> RunOutcome {
    let Computed {
        c,
        sets,
        runs,
        predictors,
        evals,
        extra_draws,
        synthetic_full,
        real_full,
        stats,
        crowd_stats,
        mut warnings,
        cfg,
        settings,
    } = k;
    let scored = score_rows(req, &predictors, &evals);
    let rows = scored.rows;
    let run_entries: Vec<RunEntry> = runs
        .iter()
        .zip(predictors.iter().filter(|(s, _)| s.is_some()))
        .map(|(r, (_, p))| run_entry(r, p))
        .collect();
    let transfer = transfer_rows(&req.models, &rows);
    let (draws, draw_spreads) =
        draw_table(req, &c, &sets[0], &rows, &runs, &predictors, extra_draws);
    if !req.models.iter().any(|m| m.is_learned()) {
        warnings.push(
            "no learned model among --models: the transfer matrix holds the baselines only".into(),
        );
    }
    let report = RunReport {
        title: format!(
            "{} beside {}/{} (preset {})",
            c.scenario.name,
            c.real.card.name,
            c.real_scene,
            req.preset.name()
        ),
        scenario: scenario_ref(req, &c),
        provenance: provenance(req, &c),
        rules: rules(&c, &cfg, &settings),
        test_sets: test_set_entries(&sets),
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
            runs: run_timing(&runs),
            evaluations: scored.eval_timing,
            total_s: total.elapsed().as_secs_f64(),
        },
    };
    let [syn_set, real_set] = sets;
    RunOutcome {
        report,
        figures: FigureData {
            synthetic_full,
            real_full,
            sets: [syn_set, real_set],
            means: scored.means,
            stats,
        },
        out: c.out,
    }
}

/// Every draw of `--seeds` (the first is this run's own) and their spreads; empty for one draw.
fn draw_table(
    req: &RunRequest,
    c: &Checked,
    synthetic_set: &WindowSet,
    rows: &[ReportRow],
    runs: &[SideRun],
    predictors: &[(Option<Side>, Predictor)],
    extra_draws: Vec<Draw>,
) -> (Vec<Draw>, Vec<DrawSpread>) {
    let draws: Vec<Draw> = if extra_draws.is_empty() {
        Vec::new()
    } else {
        let first = first_draw(c, synthetic_set, rows, runs, predictors);
        std::iter::once(first).chain(extra_draws).collect()
    };
    let model_kinds: Vec<(String, bool)> = req
        .models
        .iter()
        .map(|m| (m.name().to_string(), m.is_learned()))
        .collect();
    let spreads = crate::report::run::draws::spreads(&draws, &model_kinds);
    (draws, spreads)
}

fn scenario_ref(req: &RunRequest, c: &Checked) -> ScenarioRef {
    let sc = &c.scenario;
    ScenarioRef {
        name: sc.name.clone(),
        file: req.scenario.display().to_string(),
        description: sc.description.clone(),
        sha256: sc.sha256.clone(),
        seed: sc.seed,
        real_scene: c.real_scene.clone(),
    }
}

/// Every evaluation as a report row, with its predicted means (for the figures) and its timing.
struct Scored {
    rows: Vec<ReportRow>,
    means: Vec<Predicted>,
    eval_timing: Vec<serde_json::Value>,
}

fn score_rows(
    req: &RunRequest,
    predictors: &[(Option<Side>, Predictor)],
    evals: &[(usize, Evaluation, bool)],
) -> Scored {
    let mut scored = Scored {
        rows: Vec::new(),
        means: Vec::new(),
        eval_timing: Vec::new(),
    };
    for (pi, si, e, cached) in evals.iter().map(|(i, e, c)| (i / 2, i % 2, e, *c)) {
        let (trained_on, p) = &predictors[pi];
        let test = Side::BOTH[si];
        let mut row = e.row.clone();
        row.preset = Some(req.preset.name().to_string());
        scored.eval_timing.push(json!({
            "model": p.model().name(),
            "trained_on": trained_on.map(Side::name),
            "test": test.name(),
            "cached": cached,
            "eval_s": if cached { None } else { Some(e.eval_s) },
        }));
        scored.means.push(Predicted {
            model: p.model(),
            trained_on: *trained_on,
            test,
            means: e.means.clone(),
        });
        scored.rows.push(ReportRow {
            test,
            trained_on: *trained_on,
            row,
        });
    }
    scored
}

fn run_timing(runs: &[SideRun]) -> Vec<serde_json::Value> {
    runs.iter()
        .map(|r| {
            json!({
                "model": r.model.name(), "trained_on": r.side.name(), "dir": r.run.dir.display().to_string(),
                "status": r.run.status.name(), "train_s": r.run.train_s, "windows_per_s": r.run.windows_per_s,
                "epoch_seconds": r.run.state.history.iter().map(|e| e.seconds).collect::<Vec<_>>(),
            })
        })
        .collect()
}

fn test_set_entries(sets: &[WindowSet; 2]) -> Vec<TestSet> {
    Side::BOTH
        .iter()
        .zip(sets)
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
        .collect()
}

fn provenance(req: &RunRequest, c: &Checked) -> Provenance {
    Provenance {
        crowdbench_version: crate::VERSION.into(),
        git_commit: env!("CROWDBENCH_GIT_COMMIT").into(),
        backend: crate::model::backend::BACKEND.into(),
        cores: crate::parallel::worker_count(0, usize::MAX),
        preset: req.preset.name().into(),
        models: req.models.iter().map(|m| m.name().to_string()).collect(),
        sample_seed: req.sample_seed,
        synthetic_dataset: c.synthetic_dir.display().to_string(),
        real_dataset: c.real.root.display().to_string(),
        cpu: Some(crate::machine::Cpu::this_machine()),
    }
}

/// The rules every figure of the report follows.
fn rules(c: &Checked, cfg: &MetricConfig, settings: &EvalSettings) -> serde_json::Value {
    json!({
        "metrics": metric_rules(cfg, c.real.card.format.dt_s),
        "sampling": sampling_rules(settings),
        "transfer": "cells[trained on][tested on], sides [synthetic, real]; delta_test_ade_m = ADE on the synthetic test set − ADE on the real one (per training side); delta_train_ade_m = ADE trained on synthetic − ADE trained on real (per test side); baselines have no training side",
        "crowd_stats": "synthetic: every part of the synthetic dataset (the whole simulated recording); real: the real scene's test part (the full recordings of its camera)",
    })
}

fn run_entry(r: &SideRun, p: &Predictor) -> RunEntry {
    RunEntry {
        model: r.model.name().into(),
        trained_on: r.side,
        dataset: r.job.dataset_name().to_string(),
        scene: r.job.scene.clone(),
        dir: r.run.dir.display().to_string(),
        config: r.run.info.config.clone(),
        data_digest: r.run.info.data_digest.clone(),
        weights_sha256: p.weights_sha256(),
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
        .map(|r| DrawCell::of(r.trained_on, r.test, &r.row))
        .collect();
    let draw_runs = runs
        .iter()
        .zip(predictors.iter().filter(|(s, _)| s.is_some()))
        .filter(|(r, _)| r.side == Side::Synthetic)
        .map(|(r, (_, p))| crate::pipeline::draws::draw_run(r.model, &r.run, p))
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
