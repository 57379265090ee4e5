//! The training loop, written out by hand.
//!
//! Per epoch: a seeded shuffle of the training windows (optionally a subset), a random rotation
//! per window, batches of similar-sized windows ([`plan_batches`]), the Gaussian NLL of the 12
//! predicted steps (teacher-forced, or with scheduled sampling: [`training_forward`]), backward
//! (over `shards` parts of the batch side by side: [`batch_gradient`]), gradient clipping by the
//! global norm over all
//! parameters ([`clip_global_norm`]; burn's `GradientClippingConfig::Norm` clips each tensor on
//! its own), an Adam step. Then the deterministic-rollout ADE on the validation windows, the
//! best checkpoint kept, early stopping after `patience` epochs without improvement.
//!
//! Every random choice of epoch `e` comes from a ChaCha RNG seeded by `(seed, e)`, and the
//! checkpoint holds the weights and the Adam state, so a resumed run ends with the same weights
//! as an uninterrupted one.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::module::Module;

use super::TrainError;
use super::checkpoint::{self, EpochRecord, TrainState};
use super::config::TrainConfig;
use super::epoch::{EpochDraws, epoch_draws};
use super::shards::{ShardInputs, batch_gradient};
use super::start::{run_info, start_or_resume, write_curve};
pub use super::step::{clip_global_norm, training_forward};
use crate::data::{Protocol, Recording, Window};
use crate::eval::metrics::{ade, fde};
use crate::model::Forecaster;
use crate::model::backend::{self, Device};
use crate::model::batch::{GraphWindow, plan_batches};
use crate::model::predict::{PredictConfig, predict};

/// Run-time options that are not part of the config.
#[derive(Debug, Clone, Default)]
pub struct TrainOptions {
    /// Continue the run found in the output directory.
    pub resume: bool,
    /// Stop after this many epochs in total (as if interrupted; for tests of `--resume`).
    pub stop_after_epochs: Option<usize>,
    /// Show a progress bar (only honoured on a terminal).
    pub progress: bool,
    /// Draw the bar inside this container (several runs side by side, `bench run`); its
    /// prefix then names the dataset and scene.
    pub bars: Option<indicatif::MultiProgress>,
    /// Dataset and scene, recorded in `run.json`.
    pub dataset: String,
    pub scene: String,
    /// The datasets whose train parts were added to the training recordings (`bench train
    /// --augment`), recorded in `run.json`; empty for a run on its split alone.
    pub augment: Vec<String>,
    /// Threads for the shards of a batch (`TrainConfig::shards`): 0 for the machine's available
    /// parallelism, 1 when runs already go side by side. The weights do not depend on it.
    pub threads: usize,
}

/// What a finished (or stopped) run produced.
#[derive(Debug, Clone)]
pub struct TrainOutcome {
    pub run: PathBuf,
    pub state: TrainState,
    /// Training windows processed per second of training (excluding validation), this session.
    pub windows_per_s: Option<f64>,
    pub model: Forecaster,
}

fn validation_subset(n: usize, k: Option<usize>) -> Vec<usize> {
    match k {
        Some(k) if k < n => (0..k).map(|i| i * n / k).collect(),
        _ => (0..n).collect(),
    }
}

/// Deterministic-rollout ADE/FDE of `model` on `windows`.
pub fn validate(
    model: &Forecaster,
    cfg: &TrainConfig,
    recs: &[Recording],
    windows: &[Window],
    protocol: &Protocol,
    device: &Device,
) -> Result<(Option<f64>, Option<f64>), TrainError> {
    if windows.is_empty() {
        return Ok((None, None));
    }
    let pc = PredictConfig {
        samples: 0,
        batch_size: 64,
        max_pairs: 4 * cfg.max_pairs,
        ..PredictConfig::default()
    };
    let p = predict(model, &cfg.forecaster, recs, windows, protocol, &pc, device)?;
    let (mut a, mut f, mut n) = (0.0, 0.0, 0usize);
    for (w, wp) in windows.iter().zip(&p.windows) {
        for (agent, m) in w.agents.iter().zip(&wp.mean) {
            a += ade(m, agent.future(protocol));
            f += fde(m, agent.future(protocol));
            n += 1;
        }
    }
    Ok(((n > 0).then(|| a / n as f64), (n > 0).then(|| f / n as f64)))
}

/// Trains `cfg.model` on the windows of `train` (validating on `val`) into `run`.
pub fn train(
    cfg: &TrainConfig,
    train_recs: &[Recording],
    val_recs: &[Recording],
    run: &Path,
    opts: &TrainOptions,
) -> Result<TrainOutcome, TrainError> {
    let protocol = Protocol::default();
    let train_w = crate::data::windows_of(train_recs, &protocol);
    let val_all = crate::data::windows_of(val_recs, &protocol);
    if train_w.is_empty() {
        return Err(TrainError::NoWindows);
    }
    // NaN or infinite input is refused here, before any training step.
    for w in &train_w {
        GraphWindow::new(w, train_recs, &protocol, protocol.len(), 0.0)?;
    }
    for w in &val_all {
        GraphWindow::new(w, val_recs, &protocol, protocol.len(), 0.0)?;
    }
    let val_w: Vec<Window> = validation_subset(val_all.len(), cfg.val_windows)
        .into_iter()
        .map(|i| val_all[i].clone())
        .collect();

    let device = backend::train_device();
    let infer = backend::device();
    let info = run_info(cfg, &train_w, train_recs, val_recs, &protocol, opts)?;
    let info_path = run.join("run.json");
    if opts.resume && !info_path.is_file() {
        return Err(TrainError::NothingToResume {
            path: run.display().to_string(),
        });
    }
    // Held until this function returns: a second `bench train` into the same run stops here.
    let _lock = super::lock::lock_run(run)?;
    let (mut model, mut optim, mut state, resumed) =
        start_or_resume(cfg, &info, run, opts, &device)?;
    // The moving average of the weights starts at the initial weights (`train::average`).
    let mut average = resumed.or_else(|| cfg.weight_average.map(|_| model.valid()));

    let show = opts.progress && std::io::stderr().is_terminal();
    let threads = crate::parallel::worker_count(opts.threads, cfg.shards);
    let (mut trained_windows, mut train_secs) = (0usize, 0.0f64);
    let end = cfg.epochs.min(opts.stop_after_epochs.unwrap_or(usize::MAX));
    while state.finished.is_none() && state.epochs_done < end {
        let epoch = state.epochs_done;
        let t0 = Instant::now();
        let EpochDraws {
            order,
            angles,
            free,
        } = epoch_draws(cfg, epoch, train_w.len());
        let batches = plan_batches(
            &order,
            |i| train_w[i].agents.len(),
            cfg.batch_size,
            cfg.max_pairs,
        );
        let bar = show.then(|| epoch_bar(cfg, opts, epoch, batches.len()));
        let inputs = ShardInputs {
            windows: &train_w,
            recs: train_recs,
            angles: &angles,
            free: &free,
            obstacles: cfg.forecaster.obstacles,
            lambda_m: cfg.forecaster.lambda_m,
            displacement_loss: cfg.displacement_loss,
            obstacle_loss: cfg.obstacle_loss,
            protocol: &protocol,
            device: &device,
        };
        let (mut loss_sum, mut loss_n) = (0.0f64, 0.0f64);
        let mut windows_done = 0usize;
        for (bi, idx) in batches.iter().enumerate() {
            let Some(step) = batch_gradient(&model, idx, cfg.shards, threads, &inputs)? else {
                continue;
            };
            let value = step.loss;
            if !value.is_finite() {
                if let Some(b) = &bar {
                    b.abandon();
                }
                return Err(non_finite(run, epoch, bi, value));
            }
            let mut gp = step.grads;
            clip_global_norm(&model, &mut gp, cfg.clip_global_norm);
            model = optim.step(cfg.lr_at(epoch, bi, batches.len()), model, gp);
            if let (Some(decay), Some(avg)) = (cfg.weight_average, average.take()) {
                average = Some(super::average::blend(avg, &model.valid(), decay));
            }
            let agents = step.agents;
            loss_sum += value as f64 * agents;
            loss_n += agents;
            windows_done += idx.len();
            if let Some(b) = &bar {
                b.set_message(format!("NLL {:.3}", loss_sum / loss_n.max(1.0)));
                b.inc(1);
            }
        }
        let train_time = t0.elapsed().as_secs_f64();
        trained_windows += windows_done;
        train_secs += train_time;
        // A run that averages its weights is scored, and kept as `best`, by the average.
        let scored = average.clone().unwrap_or_else(|| model.valid());
        let (val_ade, val_fde) = validate(&scored, cfg, val_recs, &val_w, &protocol, &infer)?;
        if let Some(b) = &bar {
            finish_bar(b, opts, loss_sum / loss_n.max(1.0), val_ade);
        }
        state.history.push(EpochRecord {
            epoch: epoch + 1,
            train_nll: loss_sum / loss_n.max(1.0),
            val_ade_m: val_ade,
            val_fde_m: val_fde,
            train_windows: windows_done,
            seconds: t0.elapsed().as_secs_f64(),
        });
        state.epochs_done = epoch + 1;
        let better = note_epoch(&mut state, val_ade, cfg);
        if better {
            checkpoint::save(run, "best", &scored, None, None, &state, cfg)?;
        }
        let avg = average.as_ref();
        checkpoint::save(run, "last", &model, Some(&optim), avg, &state, cfg)?;
        write_curve(run, &state.history)?;
    }
    Ok(TrainOutcome {
        run: run.to_path_buf(),
        state,
        windows_per_s: (train_secs > 0.0).then(|| trained_windows as f64 / train_secs),
        model,
    })
}

/// The error of a non-finite loss at batch `bi` of `epoch` (both 0-based), naming the last good
/// checkpoint, which stays on disk.
fn non_finite(run: &Path, epoch: usize, bi: usize, value: f32) -> TrainError {
    let kept = checkpoint::resolve(run, "last")
        .map(|d| d.display().to_string())
        .unwrap_or_else(|| "(none: no epoch had finished)".into());
    TrainError::NonFiniteLoss {
        epoch: epoch + 1,
        batch: bi + 1,
        value,
        kept,
    }
}

/// Ends an epoch's bar: with the epoch's NLL and validation ADE, or cleared when it runs beside
/// other runs' bars (the summary then goes to the run's log line).
fn finish_bar(b: &indicatif::ProgressBar, opts: &TrainOptions, nll: f64, val_ade: Option<f64>) {
    if opts.bars.is_some() {
        b.finish_and_clear();
    } else {
        b.finish_with_message(format!(
            "NLL {nll:.3} val ADE {}",
            val_ade
                .map(|v| format!("{v:.3} m"))
                .unwrap_or_else(|| "-".into())
        ));
    }
}

/// The progress bar of one epoch's `batches`.
fn epoch_bar(
    cfg: &TrainConfig,
    opts: &TrainOptions,
    epoch: usize,
    batches: usize,
) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(batches as u64);
    let b = match &opts.bars {
        Some(m) => m.add(b),
        None => b,
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} batches {msg} ({elapsed})",
    ) {
        b.set_style(style);
    }
    let on = if opts.bars.is_some() {
        format!(" on {}/{}", opts.dataset, opts.scene)
    } else {
        String::new()
    };
    b.set_prefix(format!(
        "{}{on} epoch {}/{}",
        cfg.model.name(),
        epoch + 1,
        cfg.epochs
    ));
    b
}

/// Records an epoch's validation ADE in `state` (the best so far, the epochs since, whether the
/// run is finished); returns whether it is the best so far.
fn note_epoch(state: &mut TrainState, val_ade: Option<f64>, cfg: &TrainConfig) -> bool {
    let better = match (val_ade, state.best_val_ade_m) {
        (Some(v), Some(b)) => v < b,
        (Some(_), None) => true,
        (None, _) => state.best_epoch.is_none(),
    };
    if better {
        state.best_epoch = Some(state.epochs_done);
        state.best_val_ade_m = val_ade;
        state.epochs_since_best = 0;
    } else {
        state.epochs_since_best += 1;
    }
    if state.epochs_since_best >= cfg.patience {
        state.finished = Some(format!(
            "early stop: no better validation ADE for {} epochs",
            cfg.patience
        ));
    } else if state.epochs_done >= cfg.epochs {
        state.finished = Some(format!("all {} epochs", cfg.epochs));
    }
    better
}
