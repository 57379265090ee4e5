//! `bench eval`: score a model on the test split of a dataset's scenes.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use crate::data::{Dataset, Part, windows_of};
use crate::data::{Protocol, Recording, Window};
use crate::eval::WindowPrediction;
use crate::eval::{MetricConfig, ScoreRow, average_row, score, trajnet::trajnet_ndjson};
use crate::model::predict::{PredictConfig, nll, predict};
use crate::model::{Forecaster, ModelError, ModelName, backend, predict_baseline};
use crate::train::{RunInfo, open_run};

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Dataset name under datasets/ (eth_ucy) or a dataset directory (one `bench simulate` wrote).
    #[arg(long, default_value = "eth_ucy")]
    pub dataset: String,
    /// Model to evaluate.
    #[arg(long, value_enum)]
    pub model: ModelName,
    /// Evaluate only this scene (default: every scene of the dataset, plus their average).
    #[arg(long)]
    pub scene: Option<String>,
    /// Which part of the split to score.
    #[arg(long, value_enum, default_value = "test")]
    pub split: Part,
    /// Body radius of the swept disc for obstacle collisions, metres.
    #[arg(long, default_value_t = 0.2)]
    pub body_radius_m: f64,
    /// Run directory of a learned model (`bench train --out`); evaluates its best checkpoint on
    /// the scene it was trained for.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Seed of the sampled rollouts of a learned model.
    #[arg(long, default_value_t = 0)]
    pub sample_seed: u64,
    /// Write the result as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write ground truth and predictions as Trajnet++ ndjson under this directory
    /// (`<dir>/ground_truth/<scene>/<recording>.ndjson`, `<dir>/<model>/<scene>/<recording>.ndjson`).
    #[arg(long)]
    pub predictions: Option<PathBuf>,
}

/// The output document's fixed part: protocol and every metric's rule and parameters.
pub fn protocol_json(cfg: &MetricConfig, dt_s: f64) -> serde_json::Value {
    json!({
        "obs": cfg.protocol.obs,
        "pred": cfg.protocol.pred,
        "dt_s": dt_s,
        "window_rule": "sgan",
        "window_rule_text": "20 consecutive present frames, stride 1; a pedestrian counts if present in all 20; a window is kept if at least 2 count",
        "best_of_rule": "per_agent",
        "best_of_rule_text": "minADE_K and minFDE_K: the minimum over the K samples per agent, each chosen independently (Social-STGCNN / Trajectron++)",
        "ade_fde": "mean over evaluated agents (all counted pedestrians of all windows) of the mean / final Euclidean error in metres",
        "ped_collision": {
            "rule": "trajnetplusplus",
            "person_radius_m": cfg.ped_collision.person_radius_m,
            "threshold_m": 2.0 * cfg.ped_collision.person_radius_m,
            "inter_parts": cfg.ped_collision.inter_parts,
            "frames": "prediction frames both tracks have",
            "col_pred": "Col-I: vs the other agents' predictions in the window",
            "col_gt": "Col-II: vs ground-truth neighbours (everyone in the window except those first seen after the observed part)",
            "unit": "% of evaluated agents"
        },
        "obstacle_collision": {
            "rule": "swept_disc_parry2d",
            "body_radius_m": cfg.body_radius_m,
            "path": "the last observed position followed by the predicted positions, joined by straight steps",
            "unit": "% of predicted trajectories; gt_obstacle_col_pct is the ground truth's own rate"
        }
    })
}

/// Sampled rollouts per agent for the paper's protocol, and the best-of-K set.
pub const PAPER_SAMPLES: usize = 30;
pub const BEST_OF: usize = 20;

/// Extra metrics of a row, by name.
pub type Extras = Vec<(String, Option<f64>)>;

/// Predictions of any model for one scene's windows, plus the learned models' extra metrics
/// (paper protocol: mean ADE/FDE over 30 sampled rollouts; teacher-forced NLL).
pub fn predict_any(
    model: ModelName,
    learned: Option<&(RunInfo, Forecaster)>,
    recs: &[Recording],
    windows: &[Window],
    protocol: &Protocol,
    sample_seed: u64,
    threads: usize,
) -> anyhow::Result<(Vec<WindowPrediction>, Extras)> {
    let Some((info, fm)) = learned else {
        return Ok((
            predict_baseline(model, recs, windows, protocol)?,
            Vec::new(),
        ));
    };
    let device = backend::device();
    let pc = PredictConfig {
        samples: PAPER_SAMPLES,
        best_of: BEST_OF,
        seed: sample_seed,
        threads,
        ..PredictConfig::default()
    };
    let fc = &info.config.forecaster;
    let p = predict(fm, fc, recs, windows, protocol, &pc, &device)?;
    let nll = nll(fm, fc, recs, windows, protocol, &pc, &device)?;
    Ok((
        p.windows,
        vec![
            ("paper_ade_m".into(), p.paper_ade_m),
            ("paper_fde_m".into(), p.paper_fde_m),
            ("paper_samples".into(), Some(p.samples as f64)),
            ("nll_nats".into(), nll),
        ],
    ))
}

/// Opens the checkpoint of a learned model (or refuses the flag for a baseline).
pub fn open_learned(
    model: ModelName,
    checkpoint: Option<&std::path::Path>,
) -> anyhow::Result<Option<(RunInfo, Forecaster)>> {
    match (checkpoint, model.is_learned()) {
        (Some(dir), true) => {
            let (info, fm) = open_run(dir, &backend::device())
                .with_context(|| format!("opening checkpoint {}", dir.display()))?;
            if info.config.model != model {
                return Err(super::UsageError(format!(
                    "--checkpoint {}: found a `{}` run, expected `{}`",
                    dir.display(),
                    info.config.model.name(),
                    model.name()
                ))
                .into());
            }
            Ok(Some((info, fm)))
        }
        (None, true) => Err(ModelError::Learned(model.name()).into()),
        (Some(_), false) => Err(super::UsageError(format!(
            "--checkpoint: `{}` is not a learned model",
            model.name()
        ))
        .into()),
        (None, false) => Ok(None),
    }
}

pub fn run(a: EvalArgs) -> anyhow::Result<ExitCode> {
    if !(a.body_radius_m.is_finite() && a.body_radius_m >= 0.0) {
        return Err(super::UsageError(format!(
            "--body-radius-m: found {}, expected a radius ≥ 0 in metres",
            a.body_radius_m
        ))
        .into());
    }
    let learned = open_learned(a.model, a.checkpoint.as_deref())?;
    let ds = Dataset::open(&a.dataset)?;
    let scenes = match (&a.scene, &learned) {
        (Some(s), Some((info, _))) if *s != info.scene => {
            return Err(super::UsageError(format!(
                "--scene {s}: the checkpoint was trained on the `{}` split; its test scene is the only one it may be scored on",
                info.scene
            ))
            .into());
        }
        (None, Some((info, _))) => {
            ds.scene(&info.scene)?;
            vec![info.scene.clone()]
        }
        (Some(s), _) => {
            ds.scene(s)?;
            vec![s.clone()]
        }
        (None, None) => ds.scenes(),
    };
    let cfg = MetricConfig {
        body_radius_m: a.body_radius_m,
        ..MetricConfig::default()
    };
    let mut rows: Vec<ScoreRow> = Vec::new();
    let mut ndjson: Vec<(PathBuf, String)> = Vec::new();
    for scene in &scenes {
        let recs = ds.load(scene, a.split)?;
        let windows = windows_of(&recs, &cfg.protocol);
        let (preds, extra) = predict_any(
            a.model,
            learned.as_ref(),
            &recs,
            &windows,
            &cfg.protocol,
            a.sample_seed,
            0,
        )?;
        let tally = score(&recs, &windows, &preds, &cfg);
        let mut row = tally.row(&ds.card.name, scene, a.split.name(), a.model.name());
        row.extra.extend(extra);
        rows.push(row);
        if let Some(dir) = &a.predictions {
            for (i, rec) in recs.iter().enumerate() {
                let pairs: Vec<_> = windows
                    .iter()
                    .zip(&preds)
                    .filter(|(w, _)| w.recording == i)
                    .collect();
                let files = trajnet_ndjson(rec, &pairs, &cfg.protocol);
                let name = format!("{}.ndjson", rec.name);
                ndjson.push((
                    dir.join("ground_truth").join(scene).join(&name),
                    files.ground_truth,
                ));
                ndjson.push((
                    dir.join(a.model.name()).join(scene).join(&name),
                    files.predictions,
                ));
            }
        }
    }
    if scenes.len() > 1 {
        let refs: Vec<&ScoreRow> = rows.iter().collect();
        let avg = average_row(&refs);
        rows.push(avg);
    }
    print!("{}", super::table::format_rows(&rows));
    println!(
        "rules: SGAN windows (obs {}, pred {}, dt {} s); ADE/FDE in m, mean over agents; \
         Col-I/Col-II as Trajnet++ (person radius {} m, inter_parts {}), % of agents; \
         Obst: swept disc r {} m vs obstacles (parry2d), % of trajectories; GT = ground truth's own rate; \
         average = unweighted mean of scenes",
        cfg.protocol.obs,
        cfg.protocol.pred,
        ds.card.format.dt_s,
        cfg.ped_collision.person_radius_m,
        cfg.ped_collision.inter_parts,
        cfg.body_radius_m
    );
    for r in rows.iter().filter(|r| !r.extra.is_empty()) {
        let g = |k: &str| {
            r.extra
                .get(k)
                .copied()
                .flatten()
                .map(|v| format!("{v:.3}"))
                .unwrap_or_else(|| "-".into())
        };
        println!(
            "{} {}: paper protocol (mean over {} sampled rollouts) ADE {} m FDE {} m; NLL {} nats/step",
            r.model,
            r.scene,
            r.extra
                .get("paper_samples")
                .copied()
                .flatten()
                .map(|v| format!("{v:.0}"))
                .unwrap_or_else(|| "-".into()),
            g("paper_ade_m"),
            g("paper_fde_m"),
            g("nll_nats")
        );
    }
    if let Some(path) = &a.json {
        let doc = json!({
            "crowdbench_version": crate::VERSION,
            "protocol": protocol_json(&cfg, ds.card.format.dt_s),
            "dataset": {"name": ds.card.name, "path": ds.root.display().to_string()},
            "rows": rows,
        });
        let text = serde_json::to_string_pretty(&doc)? + "\n";
        crate::fsutil::write_atomic(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    for (path, text) in &ndjson {
        crate::fsutil::write_atomic(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(dir) = &a.predictions {
        eprintln!(
            "wrote {} Trajnet++ ndjson files under {}",
            ndjson.len(),
            dir.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
