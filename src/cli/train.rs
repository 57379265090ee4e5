//! `bench train`: train a learned model on a scene's leave-one-out train split.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use crate::data::{Dataset, Part};
use crate::model::ModelName;
use crate::pipeline::augment::{Augmentation, augmentation};
use crate::pipeline::job::{member_dir, run_dir};
use crate::train::{Preset, TrainConfig, TrainOptions, train};

use super::at_least_one;

#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Dataset name under datasets/ (eth_ucy) or a dataset directory (synthetic ones included).
    #[arg(long, default_value = "eth_ucy")]
    pub dataset: String,
    /// The scene whose leave-one-out split to train on (its test part is never read).
    #[arg(long)]
    pub scene: String,
    /// Learned model: srnn, social_attention, hh, hho, or hh_cv / hho_cv (the head's mean measured
    /// from the last displacement: untrained, constant velocity).
    #[arg(long, value_enum)]
    pub model: ModelName,
    /// Training preset.
    #[arg(long, value_enum, default_value = "default")]
    pub preset: Preset,
    /// Run directory (default: runs/<dataset>/<scene>/<model>_<preset>, with `_with_<name>` for
    /// --augment and `_seed<S>` for another --seed).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the run in the output directory (ends with the same weights as an
    /// uninterrupted run).
    #[arg(long)]
    pub resume: bool,
    /// Override the preset's number of epochs.
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Override the preset's early-stopping patience: epochs without a better validation ADE
    /// before the run stops (the best checkpoint is kept either way).
    #[arg(long)]
    pub patience: Option<usize>,
    /// Override the preset's windows per batch.
    #[arg(long)]
    pub batch_size: Option<usize>,
    /// Override the preset's training windows per epoch (0: all).
    #[arg(long)]
    pub train_windows: Option<usize>,
    /// Override the preset's scheduled-sampling probability: the share of training windows whose
    /// predicted steps are fed the model's own mean prediction (0: teacher forcing).
    #[arg(long)]
    pub feed_predicted: Option<f64>,
    /// Anneal the feeding: the share fed the model's own prediction grows linearly from 0 in
    /// the first epoch to --feed-predicted at this epoch (0-based; 0: from the first epoch; at
    /// K ≥ the epochs the full share is never reached). Needs a feeding share above 0.
    #[arg(long)]
    pub feed_anneal_epochs: Option<usize>,
    /// Override the preset's Adam learning rate (at the first batch, before any decay).
    #[arg(long)]
    pub lr: Option<f64>,
    /// Decay the learning rate by a cosine over the run, from the preset's rate at the first
    /// batch to this share of it at the end (0 < F ≤ 1; 1: a constant rate; default: the
    /// preset's, 0.1 at `default`, constant at `quick` and `paper`).
    #[arg(long)]
    pub lr_decay_to: Option<f64>,
    /// Override the preset's data-parallel shards per batch: each batch's gradient computed in
    /// this many parts side by side (on up to this many threads) and averaged. The weights
    /// depend on the shard count, not on the machine.
    #[arg(long)]
    pub shards: Option<usize>,
    /// Override the preset's input scaling: `true` divides each input of the model by its spread
    /// on the training windows (measured before training, recorded in `run.json`); `false` feeds
    /// metres, as the paper.
    #[arg(long)]
    pub normalise_inputs: Option<bool>,
    /// Add the displacement error of the predicted means, times this weight, to the training
    /// loss (NLL + w · mean distance in metres; under scheduled sampling the rollout's error at
    /// each step; 0: the NLL alone, every preset's).
    #[arg(long)]
    pub displacement_loss: Option<f64>,
    /// Add an obstacle term, times this weight, to the training loss: the mean depth (m) of the
    /// predicted positions inside the 0.2 m body-radius margin of an obstacle, where the true
    /// position is clear of it (0: no term).
    #[arg(long)]
    pub obstacle_loss: Option<f64>,
    /// Average the weights: validate and keep as `best` an exponential moving average of the
    /// weights with this decay per optimizer step (0 < D < 1, e.g. 0.99; 0: the weights
    /// themselves, every preset's).
    #[arg(long)]
    pub weight_average: Option<f64>,
    /// Override the preset's seed (42) of the weight initialisation, the shuffling and the
    /// rotations: another draw of the same model and config (the members of a seed ensemble).
    /// Without --out such a run goes to `<model>_<preset>_seed<S>` beside the canonical run
    /// directory, where `bench table --members` finds it.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the preset's hidden size of the edge LSTMs (temporal, spatial, obstacle;
    /// `default` 32, `paper` 256).
    #[arg(long)]
    pub edge_hidden: Option<usize>,
    /// Override the preset's hidden size of the node LSTM (`default` 64, `paper` 256).
    #[arg(long)]
    pub node_hidden: Option<usize>,
    /// Override the preset's size of every input embedding, and of the `dot` aggregator's
    /// attention (`default` 16, `paper` 64).
    #[arg(long)]
    pub embed: Option<usize>,
    /// Add the train part of this dataset (of one scene: a synthetic one written by `bench
    /// simulate`, e.g. of `scenarios/augment/street_doors.json`) to the training recordings;
    /// validation stays the split's own val part. Repeatable. Refused when it is the dataset
    /// trained on, has more than one scene, was fitted to the scene held out (its card's
    /// `real`), copies one of the split's recordings, or has another sample step. Without --out
    /// the run goes to `<model>_<preset>_with_<name>` beside the canonical run directory.
    #[arg(long, value_name = "DATASET")]
    pub augment: Vec<String>,
}

/// `value` if `ok(value)`, else the usage error naming `flag`, the value and what was expected.
fn checked(
    flag: &str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    what: &str,
) -> Result<f64, super::UsageError> {
    if !ok(value) {
        return Err(super::UsageError(format!(
            "{flag}: found {value}, expected {what}"
        )));
    }
    Ok(value)
}

/// `cfg` with the command line's overrides of its preset, or the usage error of the first bad
/// one: the schedule, the optimiser and the seed here, the rest in [`apply_model_overrides`].
fn apply_overrides(a: &TrainArgs, cfg: &mut TrainConfig) -> anyhow::Result<()> {
    if let Some(e) = a.epochs {
        cfg.epochs = at_least_one("--epochs", e, "1 epoch")?;
    }
    if let Some(p) = a.patience {
        cfg.patience = at_least_one("--patience", p, "1 epoch")?;
    }
    if let Some(b) = a.batch_size {
        cfg.batch_size = at_least_one("--batch-size", b, "1 window per batch")?;
    }
    if let Some(w) = a.train_windows {
        cfg.train_windows_per_epoch = (w > 0).then_some(w);
    }
    if let Some(p) = a.feed_predicted {
        let probability = |p: f64| (0.0..=1.0).contains(&p);
        cfg.feed_predicted = checked(
            "--feed-predicted",
            p,
            probability,
            "a probability between 0 and 1",
        )?;
    }
    if let Some(k) = a.feed_anneal_epochs {
        if k > 0 && cfg.feed_predicted <= 0.0 {
            return Err(super::UsageError(format!(
                "--feed-anneal-epochs: found {k}, but the feeding share is 0 (teacher forcing at preset {}); give --feed-predicted P > 0 or leave --feed-anneal-epochs out",
                a.preset.name()
            ))
            .into());
        }
        cfg.feed_anneal_epochs = k;
    }
    if let Some(lr) = a.lr {
        let positive = |lr: f64| lr.is_finite() && lr > 0.0;
        cfg.lr = checked("--lr", lr, positive, "a learning rate above 0")?;
    }
    if let Some(f) = a.lr_decay_to {
        let share = |f: f64| f > 0.0 && f <= 1.0;
        let what = "a share of the learning rate, 0 < F ≤ 1";
        let f = checked("--lr-decay-to", f, share, what)?;
        // 1: a constant rate, written as no decay (the config of runs before the decay existed,
        // so they can be resumed and reproduced at `default`).
        cfg.lr_decay_to = (f < 1.0).then_some(f);
    }
    if let Some(k) = a.shards {
        cfg.shards = at_least_one("--shards", k, "1 shard")?;
    }
    if let Some(seed) = a.seed {
        cfg.set_seed(seed);
    }
    apply_model_overrides(a, cfg)
}

/// The overrides of the forecaster's sizes and inputs, the loss terms and the weight average.
fn apply_model_overrides(a: &TrainArgs, cfg: &mut TrainConfig) -> anyhow::Result<()> {
    if let Some(n) = a.normalise_inputs {
        cfg.forecaster.normalise_inputs = n;
    }
    if let Some(h) = a.edge_hidden {
        cfg.forecaster.edge_hidden = at_least_one("--edge-hidden", h, "1 unit")?;
    }
    if let Some(h) = a.node_hidden {
        cfg.forecaster.node_hidden = at_least_one("--node-hidden", h, "1 unit")?;
    }
    if let Some(e) = a.embed {
        let e = at_least_one("--embed", e, "1 unit")?;
        cfg.forecaster.embed = e;
        // The presets tie the attention size to the embedding's.
        cfg.forecaster.attention = e;
    }
    // The two loss terms' weights: finite, at least 0 (0: the term is off).
    let weight = |flag: &str, w: f64| {
        let ok = |w: f64| w.is_finite() && w >= 0.0;
        checked(flag, w, ok, "a weight of at least 0")
    };
    if let Some(w) = a.displacement_loss {
        cfg.displacement_loss = weight("--displacement-loss", w)?;
    }
    if let Some(w) = a.obstacle_loss {
        cfg.obstacle_loss = weight("--obstacle-loss", w)?;
    }
    if let Some(d) = a.weight_average {
        let decay = |d: f64| (0.0..1.0).contains(&d);
        let what = "a decay per step, 0 ≤ D < 1 (0: off)";
        let d = checked("--weight-average", d, decay, what)?;
        cfg.weight_average = (d > 0.0).then_some(d);
    }
    Ok(())
}

/// Where a run goes without `--out`: the canonical directory of its model, scene and preset,
/// or, trained at another seed than the preset's, `<canonical>_seed<S>` beside it, where `bench
/// table --members` keeps (and finds) the members of a seed ensemble.
fn default_out(dataset: &str, a: &TrainArgs, preset_seed: u64, augment: &Augmentation) -> PathBuf {
    let canonical = run_dir(Path::new("runs"), dataset, &a.scene, a.model, a.preset);
    seeded_dir(augment.dir(canonical), a.seed, preset_seed)
}

fn seeded_dir(canonical: PathBuf, seed: Option<u64>, preset_seed: u64) -> PathBuf {
    match seed {
        Some(seed) if seed != preset_seed => member_dir(&canonical, seed),
        _ => canonical,
    }
}

pub fn run(a: TrainArgs) -> anyhow::Result<ExitCode> {
    let ds = Dataset::open(&a.dataset)?;
    ds.scene(&a.scene)?;
    let mut cfg = TrainConfig::preset(a.preset, a.model)?;
    let preset_seed = cfg.seed;
    apply_overrides(&a, &mut cfg)?;
    let mut train_recs = ds.load(&a.scene, Part::Train)?;
    let val_recs = ds.load(&a.scene, Part::Val)?;
    let augment = augmentation(&ds, &a.scene, &[&train_recs, &val_recs], &a.augment)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| default_out(&ds.card.name, &a, preset_seed, &augment));
    train_recs.extend(augment.train);
    let opts = TrainOptions {
        resume: a.resume,
        stop_after_epochs: None,
        progress: true,
        bars: None,
        dataset: ds.card.name.clone(),
        scene: a.scene.clone(),
        threads: 0,
        augment: augment.names,
    };
    let t0 = Instant::now();
    let outcome = train(&cfg, &train_recs, &val_recs, &out, &opts)
        .with_context(|| format!("training {} on {}", cfg.model.name(), a.scene))?;
    let s = &outcome.state;
    eprintln!(
        "{} {}: {} epochs ({}), best epoch {} val ADE {}, {} windows/s, {:.1} s; run in {}",
        cfg.model.name(),
        a.scene,
        s.epochs_done,
        s.finished.as_deref().unwrap_or("not finished"),
        s.best_epoch
            .map(|e| e.to_string())
            .unwrap_or_else(|| "-".into()),
        s.best_val_ade_m
            .map(|v| format!("{v:.3} m"))
            .unwrap_or_else(|| "-".into()),
        outcome
            .windows_per_s
            .map(|v| format!("{v:.1}"))
            .unwrap_or_else(|| "-".into()),
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_seed_trains_beside_the_canonical_run() {
        let canonical = PathBuf::from("runs/eth_ucy/hotel/hho_cv_default");
        let at = |seed| seeded_dir(canonical.clone(), seed, 42);
        assert_eq!(at(None), canonical);
        assert_eq!(at(Some(42)), canonical);
        assert_eq!(
            at(Some(43)),
            PathBuf::from("runs/eth_ucy/hotel/hho_cv_default_seed43")
        );
    }

    #[test]
    fn an_augmented_run_goes_beside_the_canonical_run() {
        let canonical = PathBuf::from("runs/eth_ucy/eth/hho_cv_default");
        assert_eq!(Augmentation::default().dir(canonical.clone()), canonical);
        let doors = Augmentation {
            names: vec!["street_doors".into()],
            train: Vec::new(),
        };
        let with = doors.dir(canonical);
        assert_eq!(
            with,
            PathBuf::from("runs/eth_ucy/eth/hho_cv_default_with_street_doors")
        );
        assert_eq!(
            seeded_dir(with, Some(43), 42),
            PathBuf::from("runs/eth_ucy/eth/hho_cv_default_with_street_doors_seed43")
        );
    }
}
