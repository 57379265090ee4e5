//! `bench eval`: score a baseline or a checkpoint on the test part (or `--split`) of a dataset's
//! scenes, and print the table with the rules beside it.

use super::{out, outln};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use crate::data::{Dataset, Part, WindowPrediction, WindowSet};
use crate::eval::{MetricConfig, ScoreRow, average_row, trajnet::trajnet_ndjson};
use crate::model::ModelName;
use crate::model::predict::Sampling;
use crate::pipeline::{EvalSettings, Predictor, evaluate};
use crate::report::rules::{metric_rules, rules_text, sampling_rules};
use crate::train::Preset;

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Dataset name under datasets/ (eth_ucy) or a dataset directory (one `bench simulate`
    /// wrote) [default: the checkpoint's dataset, else eth_ucy].
    #[arg(long)]
    pub dataset: Option<String>,
    /// Model to evaluate (a baseline; with --checkpoint it is read from the run's run.json).
    #[arg(long, value_enum)]
    pub model: Option<ModelName>,
    /// Evaluate only this scene [default: every scene of the dataset, plus their average; with a
    /// checkpoint on its own dataset: the scene it was trained for].
    #[arg(long)]
    pub scene: Option<String>,
    /// Which part of each scene's split to score.
    #[arg(long, value_enum, default_value = "test")]
    pub split: Part,
    /// Body radius of the swept disc for obstacle collisions, metres.
    #[arg(long, default_value_t = 0.2)]
    pub body_radius_m: f64,
    /// Run directory of a learned model (`bench train --out`): its run.json names the model, the
    /// dataset and the scene it was trained on; its best checkpoint is scored. Given two or more
    /// times: a seed ensemble of those runs (same model, config and split, different `bench
    /// train --seed`), scored as one predictor named `<model>_x<K>`: the mean of the members'
    /// mean rollouts, and their samples mixed (README, "Seed ensembles").
    #[arg(long)]
    pub checkpoint: Vec<PathBuf>,
    /// Seed of the sampled rollouts of a learned model.
    #[arg(long, default_value_t = 0)]
    pub sample_seed: u64,
    /// How the sampled rollouts are drawn [default: the preset's; see the README, "Sampled
    /// rollouts"].
    #[arg(long, value_enum)]
    pub sampling: Option<Sampling>,
    /// Write the result as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write ground truth and predictions as Trajnet++ ndjson under this directory
    /// (`<dir>/ground_truth/<scene>/<recording>.ndjson`, `<dir>/<model>/<scene>/<recording>.ndjson`).
    #[arg(long)]
    pub predictions: Option<PathBuf>,
}

/// The predictor the arguments name.
fn predictor(a: &EvalArgs) -> anyhow::Result<Predictor> {
    match (a.checkpoint.first(), a.model) {
        (Some(dir), model) => {
            let p = Predictor::open_ensemble(&a.checkpoint)?;
            if let Some(m) = model.filter(|&m| m != p.model()) {
                return Err(super::UsageError(format!(
                    "--model {}: the checkpoint {} is a `{}` run; expected --model {} or no --model",
                    m.name(),
                    dir.display(),
                    p.model().name(),
                    p.model().name()
                ))
                .into());
            }
            Ok(p)
        }
        (None, Some(m)) => Ok(Predictor::baseline(m)?),
        (None, None) => Err(super::UsageError(
            "expected --model (cvm or linear) or --checkpoint DIR (a run of a learned model)"
                .into(),
        )
        .into()),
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
    // Outputs are checked before the (possibly long) evaluation.
    if let Some(p) = &a.json {
        crate::report::output::check_file_output(p)?;
    }
    if let Some(d) = &a.predictions {
        crate::report::output::check_file_output(&d.join(".bench-check"))?;
    }
    let predictor = predictor(&a)?;
    let trained_on = predictor
        .trained_on()
        .map(|(d, s)| (d.to_string(), s.to_string()));
    let dataset = a
        .dataset
        .clone()
        .or_else(|| trained_on.as_ref().map(|(d, _)| d.clone()))
        .unwrap_or_else(|| "eth_ucy".into());
    let ds = Dataset::open(&dataset)?;
    let scenes = match (&a.scene, &trained_on) {
        (Some(s), _) => {
            ds.scene(s)?;
            vec![s.clone()]
        }
        (None, Some((d, s))) if *d == ds.card.name => {
            ds.scene(s)?;
            vec![s.clone()]
        }
        (None, _) => crate::pipeline::table::ordered(ds.scenes()),
    };
    let cfg = MetricConfig {
        body_radius_m: a.body_radius_m,
        ..MetricConfig::default()
    };
    let preset = predictor.preset().unwrap_or(Preset::Default);
    let settings = EvalSettings::for_preset(preset, a.sample_seed).with_sampling(a.sampling);
    let mut sets = Vec::new();
    for scene in &scenes {
        let set = WindowSet::load(&ds, scene, a.split, &cfg.protocol)?;
        let set = if predictor.preset().is_some() {
            set.subsample(settings.max_windows, settings.max_pairs)
        } else {
            set
        };
        predictor.check_unseen(&set)?;
        sets.push(set);
    }
    outln!("{}", header(&predictor, &ds, a.split, &settings));
    for set in &sets {
        outln!("  {}: {}", set.scene, set.describe());
    }
    let mut rows: Vec<ScoreRow> = Vec::new();
    let mut ndjson: Vec<(PathBuf, String)> = Vec::new();
    for set in &sets {
        if let Some(why) = set.empty_reason() {
            eprintln!("warning: {why}");
        }
        let e = evaluate(&predictor, set, &cfg, &settings, 0)
            .with_context(|| format!("evaluating {} on {}", predictor.label(), set.describe()))?;
        rows.push(e.row.clone());
        if let Some(dir) = &a.predictions {
            for (i, rec) in set.recordings.iter().enumerate() {
                let preds: Vec<WindowPrediction> = e
                    .means
                    .iter()
                    .map(|m| WindowPrediction {
                        mean: m.clone(),
                        samples: None,
                    })
                    .collect();
                let pairs: Vec<_> = set
                    .windows
                    .iter()
                    .zip(&preds)
                    .filter(|(w, _)| w.recording == i)
                    .collect();
                let files = trajnet_ndjson(rec, &pairs, &cfg.protocol);
                let name = format!("{}.ndjson", rec.name);
                ndjson.push((
                    dir.join("ground_truth").join(&set.scene).join(&name),
                    files.ground_truth,
                ));
                ndjson.push((
                    dir.join(predictor.label()).join(&set.scene).join(&name),
                    files.predictions,
                ));
            }
        }
    }
    if sets.len() > 1 {
        let refs: Vec<&ScoreRow> = rows.iter().collect();
        let avg = average_row(&refs);
        rows.push(avg);
    }
    out!("{}", crate::report::text::format_rows(&rows));
    outln!("{}", rules_text(&cfg, ds.card.format.dt_s));
    if predictor.preset() == Some(Preset::Quick) {
        outln!(
            "note: a `quick` checkpoint is a smoke test (tiny model, seconds of training), evaluated with {}; its numbers are not results",
            settings.describe()
        );
    }
    if let Some(path) = &a.json {
        let doc = json!({
            "crowdbench_version": crate::VERSION,
            "protocol": metric_rules(&cfg, ds.card.format.dt_s),
            "sampling": sampling_rules(&settings),
            "dataset": {"name": ds.card.name, "path": ds.root.display().to_string()},
            "split": a.split.name(),
            "test_sets": sets.iter().map(WindowSet::describe).collect::<Vec<_>>(),
            // One list whether one run is scored, an ensemble or none (a baseline: empty).
            "checkpoints": predictor.checkpoint_refs(),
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

/// ` and the train parts of a, b` for a run trained with `--augment a --augment b`.
fn augmented(augment: &[String]) -> String {
    if augment.is_empty() {
        String::new()
    } else {
        format!(" and the train parts of {}", augment.join(", "))
    }
}

/// The line above the table: what is scored, by what, under which settings.
fn header(p: &Predictor, ds: &Dataset, part: Part, settings: &EvalSettings) -> String {
    let who = match p {
        Predictor::Baseline(m) => format!("{} (baseline)", m.name()),
        Predictor::Learned(c) => format!(
            "{} (checkpoint {}, trained on the {} split of {}{}, preset {}; {})",
            c.info.config.model.name(),
            c.dir.display(),
            c.info.scene,
            c.info.dataset,
            augmented(&c.info.augment),
            c.info.config.preset.name(),
            settings.describe()
        ),
        Predictor::Ensemble(m) => format!(
            "{} (seed ensemble of {} checkpoints: {}; trained on the {} split of {}{}, preset {}; {})",
            p.label(),
            m.len(),
            m.iter()
                .map(|c| format!("{} (seed {})", c.dir.display(), c.info.config.seed))
                .collect::<Vec<_>>()
                .join(", "),
            m[0].info.scene,
            m[0].info.dataset,
            augmented(&m[0].info.augment),
            m[0].info.config.preset.name(),
            settings.describe()
        ),
    };
    format!(
        "Scoring {who} on {} ({}), {} part of each scene's leave-one-out split:",
        ds.card.name,
        ds.root.display(),
        part.name()
    )
}
