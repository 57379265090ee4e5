//! Starting a run: its `run.json` ([`run_info`]: the config, the data digest, the inputs'
//! spreads when the config normalises them), a fresh model or, with `--resume`, the one of the
//! last checkpoint ([`start_or_resume`]), and the loss curve files ([`write_curve`]). Split from
//! `loop` (the epochs) when the input scale grew it.

use std::path::Path;

use burn::optim::{AdamConfig, ModuleOptimizer};

use super::TrainError;
use super::checkpoint::{self, EpochRecord, RunInfo, TrainState};
use super::config::TrainConfig;
use super::r#loop::TrainOptions;
use crate::data::{Protocol, Recording, Window};
use crate::model::backend::{self, Device};
use crate::model::{Forecaster, InputScale};

/// The `run.json` of a run of `cfg` on `train_w` (the windows of `train_recs` under
/// `protocol`) and `val_recs`. The inputs' spreads, if the config normalises them, are measured
/// on the training part only, before any step.
pub(super) fn run_info(
    cfg: &TrainConfig,
    train_w: &[Window],
    train_recs: &[Recording],
    val_recs: &[Recording],
    protocol: &Protocol,
    opts: &TrainOptions,
) -> Result<RunInfo, TrainError> {
    let input_scale = cfg
        .forecaster
        .normalise_inputs
        .then(|| {
            InputScale::measure(
                train_w,
                train_recs,
                protocol,
                cfg.forecaster.obstacles,
                cfg.forecaster.lambda_m,
            )
        })
        .transpose()?;
    Ok(RunInfo {
        crowdbench_version: crate::VERSION.to_string(),
        backend: backend::BACKEND.to_string(),
        config: cfg.clone(),
        data_digest: checkpoint::data_digest(train_recs, val_recs),
        dataset: opts.dataset.clone(),
        scene: opts.scene.clone(),
        input_scale,
        training_revision: super::REVISION,
        augment: opts.augment.clone(),
        cpu: Some(crate::machine::Cpu::this_machine()),
    })
}

/// A fresh run (its `run.json` written) or, with `--resume`, the run found in `run`: same
/// config and data, checkpoints verified against their digests, the loss curve rewritten from
/// the last checkpoint. The fourth value is the resumed moving average of the weights (on the
/// inference device), when the config averages them and a checkpoint was found.
pub(super) fn start_or_resume(
    cfg: &TrainConfig,
    info: &RunInfo,
    run: &Path,
    opts: &TrainOptions,
    device: &Device,
) -> Result<(Forecaster, ModuleOptimizer, TrainState, Option<Forecaster>), TrainError> {
    let info_path = run.join("run.json");
    let fresh = || {
        cfg.forecaster
            .init(device)
            .with_input_scale(info.input_scale.as_ref())
    };
    let mut optim: ModuleOptimizer = AdamConfig::new().with_epsilon(cfg.adam_epsilon).init();
    let (model, state, average) = if info_path.is_file() {
        if !opts.resume {
            return Err(TrainError::Exists {
                path: run.display().to_string(),
            });
        }
        let old: RunInfo = checkpoint::read_json(&info_path)?;
        for (differs, what) in [
            (old.config != info.config, "config"),
            (old.input_scale != info.input_scale, "input scale"),
            (
                old.augment != info.augment,
                "added training data (`bench train --augment`)",
            ),
            (old.data_digest != info.data_digest, "data (digest)"),
            (
                old.training_revision != info.training_revision,
                "training revision (of the training code, `train::REVISION`)",
            ),
        ] {
            if differs {
                return Err(TrainError::Mismatch {
                    path: run.display().to_string(),
                    what,
                });
            }
        }
        match checkpoint::resolve(run, "last") {
            Some(dir) => {
                checkpoint::verify(&dir, cfg, true)?;
                let model = checkpoint::load_model(&dir, cfg, info.input_scale.as_ref(), device)?;
                optim = checkpoint::load_optimizer(&dir, optim)?;
                let scale = info.input_scale.as_ref();
                let average = cfg
                    .weight_average
                    .map(|_| {
                        checkpoint::load_weights(
                            &dir,
                            "average.bpk",
                            cfg,
                            scale,
                            &backend::device(),
                        )
                    })
                    .transpose()?;
                let state: TrainState = checkpoint::read_json(&dir.join("state.json"))?;
                if let Some(best) = checkpoint::resolve(run, "best") {
                    checkpoint::verify(&best, cfg, false)?;
                }
                // A kill after the checkpoint but before the curve leaves the curve an epoch
                // short: the checkpoint's history is the truth, so the curve is rewritten.
                write_curve(run, &state.history)?;
                (model, state, average)
            }
            None => (fresh(), TrainState::default(), None),
        }
    } else {
        checkpoint::write_json(&info_path, info)?;
        (fresh(), TrainState::default(), None)
    };
    Ok((model, optim, state, average))
}

/// Writes the loss curve so far as `loss_curve.csv` and `loss_curve.json` (each atomically).
pub(super) fn write_curve(run: &Path, history: &[EpochRecord]) -> Result<(), TrainError> {
    let mut csv = String::from("epoch,train_nll,val_ade_m,val_fde_m,train_windows,seconds\n");
    let o = |v: Option<f64>| v.map(|x| format!("{x:.6}")).unwrap_or_default();
    for r in history {
        csv += &format!(
            "{},{:.6},{},{},{},{:.3}\n",
            r.epoch,
            r.train_nll,
            o(r.val_ade_m),
            o(r.val_fde_m),
            r.train_windows,
            r.seconds
        );
    }
    let p = run.join("loss_curve.csv");
    crate::fsutil::write_atomic(&p, csv.as_bytes()).map_err(|cause| TrainError::Io {
        path: p.display().to_string(),
        cause,
    })?;
    checkpoint::write_json(&run.join("loss_curve.json"), &history)
}
