//! `bench ci`: `bench run` on every shipped scenario and `bench stress` on every family, then
//! the gates of `reports/ci/gates.json` checked against what was measured (see
//! [`crate::report::ci`]). A scenario or family that fails is recorded and the others still run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::progress::Progress;
use super::run::{RunRequest, run};
use super::stress::{StressRequest, stress};
use super::{EvalSettings, PipelineError, Predictor, evaluate};
use crate::data::{Dataset, Part, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::report::ci::{
    CiFamily, CiLevel, CiScenario, CiSummary, CvmEntry, CvmGate, CvmReference, Distance, Gates,
    LearnedAde, LearnedEntry, LearnedGate, SimulationGate, StatsEntry, StatsGate, check_gates,
    read_gates,
};
use crate::train::Preset;

/// What `bench ci` was asked.
#[derive(Debug, Clone)]
pub struct CiRequest {
    pub preset: Preset,
    pub models: Vec<ModelName>,
    pub scenarios: Vec<PathBuf>,
    pub families: Vec<PathBuf>,
    /// `reports/ci`: the summary, and a report directory per scenario and family.
    pub out: PathBuf,
    /// The gates file; `None`: no gates are checked.
    pub gates: Option<PathBuf>,
    pub runs: PathBuf,
    pub synthetic_root: PathBuf,
    pub real_dataset: String,
    pub workers: usize,
}

/// The shipped scenarios: `scenarios/*.json` (the JSON Schema excluded), sorted.
pub fn shipped_scenarios(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|e| {
            e.flatten()
                .map(|e| e.path())
                .filter(|p| {
                    p.is_file()
                        && p.extension().is_some_and(|x| x == "json")
                        && !p.to_string_lossy().ends_with(".schema.json")
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The obstacle penetrations a synthetic dataset's card counts.
fn penetrations(dataset_dir: &Path) -> Option<u64> {
    let ds = Dataset::open_dir(dataset_dir).ok()?;
    ds.card.extra.get("statistics")?["run"]["obstacle_penetrations"].as_u64()
}

fn scenario(req: &CiRequest, file: &Path, progress: &Progress) -> CiScenario {
    let t0 = Instant::now();
    let name = crate::scenario::load_scenario(file)
        .map(|s| s.name)
        .unwrap_or_else(|_| {
            file.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
    let out = req.out.join(&name);
    let mut entry = CiScenario {
        name: name.clone(),
        file: file.display().to_string(),
        real_scene: None,
        report: name.clone(),
        wall_s: 0.0,
        error: None,
        obstacle_penetrations: None,
        transfer: Vec::new(),
        learned: Vec::new(),
        distances: Vec::new(),
    };
    let rr = RunRequest {
        allow_large: false,
        scenario: file.to_path_buf(),
        preset: req.preset,
        models: req.models.clone(),
        out: Some(out.clone()),
        runs: req.runs.clone(),
        real_dataset: req.real_dataset.clone(),
        synthetic_dir: Some(req.synthetic_root.join(&name)),
        fresh: false,
        workers: req.workers,
        sample_seed: 0,
        seeds: 1,
    };
    progress.line(format!("== bench run {}", file.display()));
    let result = run(&rr, progress).and_then(|mut o| {
        crate::report::run::write(&o.out, &mut o.report, &o.figures)?;
        Ok(o.report)
    });
    match result {
        Ok(r) => {
            entry.real_scene = Some(r.scenario.real_scene.clone());
            entry.obstacle_penetrations = penetrations(Path::new(&r.provenance.synthetic_dataset));
            entry.learned = r
                .rows
                .iter()
                .filter_map(|row| {
                    row.trained_on.map(|t| LearnedAde {
                        model: row.row.model.clone(),
                        trained_on: t.name().into(),
                        test: row.test.name().into(),
                        ade_m: row.row.ade_m,
                    })
                })
                .collect();
            entry.distances = r.crowd_stats["distances"]
                .as_array()
                .map(|d| {
                    d.iter()
                        .map(|x| Distance {
                            statistic: x["name"].as_str().unwrap_or("").into(),
                            unit: x["unit"].as_str().unwrap_or("").into(),
                            w1: x["w1"].as_f64(),
                            w1_over_sigma: x["w1_over_sigma"].as_f64(),
                        })
                        .collect()
                })
                .unwrap_or_default();
            entry.transfer = r.transfer;
        }
        Err(e) => {
            progress.line(format!("error: {}: {e}", file.display()));
            entry.error = Some(error_chain(&e));
        }
    }
    entry.wall_s = t0.elapsed().as_secs_f64();
    entry
}

fn error_chain(e: &PipelineError) -> String {
    let mut s = e.to_string();
    let mut src = std::error::Error::source(e);
    while let Some(c) = src {
        s += &format!(": {c}");
        src = c.source();
    }
    s
}

fn family(req: &CiRequest, pattern: &Path, progress: &Progress) -> CiFamily {
    let t0 = Instant::now();
    let name = super::stress::family_files(pattern)
        .map(|(n, _)| n)
        .unwrap_or_else(|_| pattern.display().to_string());
    let report = format!("stress_{name}");
    let mut entry = CiFamily {
        name: name.clone(),
        pattern: pattern.display().to_string(),
        report: report.clone(),
        wall_s: 0.0,
        error: None,
        levels: Vec::new(),
    };
    let sr = StressRequest {
        family: pattern.to_path_buf(),
        preset: req.preset,
        models: req.models.clone(),
        out: Some(req.out.join(&report)),
        runs: req.runs.clone(),
        synthetic_root: req.synthetic_root.clone(),
        fresh: false,
        workers: req.workers,
        sample_seed: 0,
    };
    progress.line(format!("== bench stress {}", pattern.display()));
    match stress(&sr, progress).and_then(|(mut r, out)| {
        crate::report::stress::write(&out, &mut r)?;
        Ok(r)
    }) {
        Ok(r) => {
            for l in &r.levels {
                let mut rates: Vec<(String, Option<f64>)> = r
                    .models
                    .iter()
                    .map(|m| {
                        (
                            m.clone(),
                            r.row(m, &l.name).and_then(|x| x.obstacle_col_pct),
                        )
                    })
                    .collect();
                rates.push((
                    "ground_truth".into(),
                    r.rows
                        .iter()
                        .find(|x| x.level == l.name)
                        .and_then(|x| x.row.gt_obstacle_col_pct),
                ));
                entry.levels.push(CiLevel {
                    name: l.name.clone(),
                    density: l.density,
                    obstacle_penetrations: penetrations(&req.synthetic_root.join(&l.name)),
                    error: l.error.clone(),
                    obstacle_col_pct: rates,
                });
            }
            if !r.failures.is_empty() {
                entry.error = Some(r.failures.join("; "));
            }
        }
        Err(e) => {
            progress.line(format!("error: {}: {e}", pattern.display()));
            entry.error = Some(error_chain(&e));
        }
    }
    entry.wall_s = t0.elapsed().as_secs_f64();
    entry
}

/// CVM on every real scene's full test part.
fn cvm_reference(req: &CiRequest) -> Result<Vec<CvmReference>, PipelineError> {
    let ds = Dataset::open(&req.real_dataset)?;
    let cfg = MetricConfig::default();
    let settings = EvalSettings::for_preset(Preset::Default, 0);
    let cvm = Predictor::baseline(ModelName::Cvm)?;
    super::table::ordered(ds.scenes())
        .into_iter()
        .map(|scene| {
            let set = WindowSet::load(&ds, &scene, Part::Test, &cfg.protocol)?;
            let e = evaluate(&cvm, &set, &cfg, &settings, 0)?;
            Ok(CvmReference {
                scene,
                ade_m: e.row.ade_m,
                fde_m: e.row.fde_m,
            })
        })
        .collect()
}

/// Runs everything and checks the gates.
pub fn ci(req: &CiRequest, progress: &Progress) -> Result<CiSummary, PipelineError> {
    let started = Instant::now();
    // The gates file is read first: a broken one is bad input before an hour of work.
    let gates = match &req.gates {
        Some(p) => Some(read_gates(p).map_err(|e| PipelineError::Usage(e.to_string()))?),
        None => None,
    };
    std::fs::create_dir_all(&req.out).map_err(|e| PipelineError::io(&req.out, &e))?;
    let scenarios: Vec<CiScenario> = req
        .scenarios
        .iter()
        .map(|f| scenario(req, f, progress))
        .collect();
    let families: Vec<CiFamily> = req
        .families
        .iter()
        .map(|f| family(req, f, progress))
        .collect();
    let cvm = cvm_reference(req)?;
    let mut failures: Vec<String> = Vec::new();
    for s in &scenarios {
        if let Some(e) = &s.error {
            failures.push(format!("bench run {}: {e}", s.file));
        }
    }
    for f in &families {
        if let Some(e) = &f.error {
            failures.push(format!("bench stress {}: {e}", f.pattern));
        }
    }
    let mut summary = CiSummary {
        crowdbench_version: crate::VERSION.into(),
        git_commit: env!("CROWDBENCH_GIT_COMMIT").into(),
        preset: req.preset.name().into(),
        scenarios,
        families,
        cvm_reference: cvm,
        gates: Vec::new(),
        failures,
        wall_s: 0.0,
    };
    if let Some(g) = &gates {
        summary.gates = check_gates(&summary, g);
    }
    summary.wall_s = started.elapsed().as_secs_f64();
    Ok(summary)
}

/// A gates file from what `summary` measured: the CVM values exactly, every learned ADE with
/// `ade_tolerance_m`, every crowd-statistic distance plus `stats_margin`. Each entry's `why`
/// names the commit and the preset it was measured with.
pub fn record_gates(summary: &CiSummary, ade_tolerance_m: f64, stats_margin: f64) -> Gates {
    let at = format!(
        "measured by `bench ci --preset {}` at commit {}",
        summary.preset, summary.git_commit
    );
    Gates {
        description: "The thresholds of `bench ci` (`.ci/run` runs it after the tests). Regenerate with `bench ci --record-gates reports/ci/gates.json` after a change that moves the numbers on purpose, and say why in the commit.".into(),
        simulation: SimulationGate {
            why: "A simulated walker must never end up inside an obstacle (rapier2d's static colliders and the obstacle force keep them out); any penetration deeper than 1 cm is a simulator bug.".into(),
            max_obstacle_penetrations: 0,
        },
        cvm_reference: CvmGate {
            why: format!(
                "Constant velocity needs no training, so its ADE/FDE on the real test parts are exact: the README's baseline table ({at}). A difference means the data, the windowing or the metrics changed."
            ),
            tolerance_m: 1e-9,
            scenes: summary
                .cvm_reference
                .iter()
                .filter_map(|c| {
                    Some(CvmEntry {
                        scene: c.scene.clone(),
                        ade_m: c.ade_m?,
                        fde_m: c.fde_m?,
                    })
                })
                .collect(),
        },
        learned_ade: LearnedGate {
            why: format!(
                "Each learned model's ADE at the CI preset, per scenario and transfer cell, {at}; the tolerance covers floating-point differences between machines. A model worse by more than that is a regression of training or prediction."
            ),
            tolerance_m: ade_tolerance_m,
            thresholds: summary
                .scenarios
                .iter()
                .flat_map(|s| {
                    s.learned.iter().filter_map(|l| {
                        Some(LearnedEntry {
                            scenario: s.name.clone(),
                            model: l.model.clone(),
                            trained_on: l.trained_on.clone(),
                            test: l.test.clone(),
                            ade_m: l.ade_m?,
                            why: format!("{} m {at}", l.ade_m.map(|a| format!("{a:.6}"))?),
                        })
                    })
                })
                .collect(),
        },
        crowd_stats: StatsGate {
            why: format!(
                "How far each synthetic crowd may be from its real scene (Wasserstein-1 over the real spread), {at}, plus a margin of {stats_margin}: a simulator change that moves a crowd further from the real one fails."
            ),
            thresholds: summary
                .scenarios
                .iter()
                .flat_map(|s| {
                    s.distances.iter().filter_map(|d| {
                        let w = d.w1_over_sigma?;
                        Some(StatsEntry {
                            scenario: s.name.clone(),
                            statistic: d.statistic.clone(),
                            w1_over_sigma: ((w + stats_margin) * 1000.0).ceil() / 1000.0,
                            why: format!("measured {w:.4} + {stats_margin}"),
                        })
                    })
                })
                .collect(),
        },
    }
}
