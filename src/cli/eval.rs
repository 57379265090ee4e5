//! `bench eval`: score a model on the test split of a dataset's scenes.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use crate::data::{Dataset, Part, windows_of};
use crate::eval::{MetricConfig, ScoreRow, average_row, score, trajnet::trajnet_ndjson};
use crate::model::{ModelName, predict_baseline};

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

pub fn run(a: EvalArgs) -> anyhow::Result<ExitCode> {
    if !(a.body_radius_m.is_finite() && a.body_radius_m >= 0.0) {
        return Err(super::UsageError(format!(
            "--body-radius-m: found {}, expected a radius ≥ 0 in metres",
            a.body_radius_m
        ))
        .into());
    }
    let ds = Dataset::open(&a.dataset)?;
    let scenes = match &a.scene {
        Some(s) => {
            ds.scene(s)?;
            vec![s.clone()]
        }
        None => ds.scenes(),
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
        let preds = predict_baseline(a.model, &recs, &windows, &cfg.protocol);
        let tally = score(&recs, &windows, &preds, &cfg);
        rows.push(tally.row(&ds.card.name, scene, a.split.name(), a.model.name()));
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
