//! Time estimates printed before long commands start, from rates measured on the project's
//! 2-core development machine (README, "Measured figures"). They are estimates: a slower or
//! busier machine takes longer; cached stages take seconds.

use super::cache::EvalCache;
use super::job::{finished_run, locate, run_dir};
use super::predictor::Predictor;
use super::table::TableRequest;
use super::{During, PipelineError};
use crate::data::{Part, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::train::checkpoint::data_digest;
use crate::train::{Preset, TrainConfig};

/// Training windows per second of one run while another runs beside it (measured; `bench
/// table` timing at each preset).
fn windows_per_s(model: ModelName, preset: Preset) -> f64 {
    let base = match model {
        ModelName::Srnn => 33.0,
        ModelName::SocialAttention => 30.0,
        ModelName::Hh | ModelName::HhCv => 25.0,
        _ => 23.0,
    };
    match preset {
        // Tiny models: per-op overhead dominates.
        Preset::Quick => base * 4.0,
        Preset::Default => base,
        // LSTM 256: about 8× the work per window.
        Preset::Paper => base / 8.0,
    }
}

/// Seconds of one training run (plus its validations), before early stopping.
pub fn train_s(cfg: &TrainConfig, train_windows: usize) -> f64 {
    let per_epoch = cfg
        .train_windows_per_epoch
        .unwrap_or(train_windows)
        .min(train_windows.max(1));
    let val = cfg.val_windows.unwrap_or(200) as f64 * 0.01;
    cfg.epochs as f64 * (per_epoch as f64 / windows_per_s(cfg.model, cfg.preset) + val) + 2.0
}

/// Seconds to evaluate a learned model on `set` with `samples` rollouts, one thread: the
/// rollouts cost about the padded agent pairs times the rollouts (univ's 947 windows at 30
/// samples took 532–650 s).
pub fn eval_s(set: &WindowSet, samples: usize, learned: bool) -> f64 {
    if !learned {
        return 0.05 + set.agents() as f64 * 2e-5;
    }
    let pairs: usize = set.windows.iter().map(|w| w.agents.len().pow(2)).sum();
    let rollouts = (samples + 2) as f64;
    1.0 + pairs as f64 * rollouts * 2.6e-5 + set.windows.len() as f64 * rollouts * 2e-3
}

/// Minutes and seconds, for people.
pub fn human(s: f64) -> String {
    if s < 90.0 {
        format!("{:.0} s", s.max(1.0))
    } else {
        format!("{:.0} min", (s / 60.0).round())
    }
}

/// `estimated time: …` for a table request: the trainings that are missing and the evaluations
/// the cache does not hold.
pub fn table_line(req: &TableRequest) -> Result<String, PipelineError> {
    let workers = crate::parallel::worker_count(req.workers, usize::MAX) as f64;
    let mut total = 0.0;
    let mut to_train = 0;
    let mut to_eval = 0;
    let cfg = MetricConfig::default();
    let cache = EvalCache::new(&req.runs);
    for scene in &req.scenes {
        let set = WindowSet::load(&req.dataset, scene, Part::Test, &cfg.protocol)?
            .subsample(req.settings.max_windows, req.settings.max_pairs);
        // A run is found by its config and data (as `TrainJob::plan` does), so an old-config
        // run in the canonical directory does not count as done; the split's digest is the same
        // for every model, so its recordings are read once per scene.
        let digest = if req.models.iter().any(|m| m.is_learned()) {
            let what = || format!("estimating the table's {scene} split");
            let train = req.dataset.load(scene, Part::Train).during(what)?;
            let val = req.dataset.load(scene, Part::Val).during(what)?;
            Some(data_digest(&train, &val))
        } else {
            None
        };
        for &m in &req.models {
            let predictor = match &digest {
                Some(digest) if m.is_learned() => {
                    let train_cfg = TrainConfig::preset(req.preset, m)?;
                    let canonical =
                        run_dir(&req.runs, &req.dataset.card.name, scene, m, req.preset);
                    let dir = locate(&canonical, &train_cfg, digest);
                    if finished_run(&dir).is_none() {
                        to_train += 1;
                        total += train_s(&train_cfg, usize::MAX);
                        None
                    } else {
                        Predictor::open(&dir).ok()
                    }
                }
                _ => Predictor::baseline(m).ok(),
            };
            let cached = predictor.is_some_and(|p| {
                cache.exists(&EvalCache::key(&p.digest(), &set, &cfg, &req.settings))
            });
            if !cached {
                to_eval += 1;
                total += eval_s(&set, req.settings.samples, m.is_learned());
            }
        }
    }
    Ok(format!(
        "estimated time: about {} on {} core{} ({to_train} training run{} and {to_eval} of {} evaluations to do; rates of the 2-core development machine)",
        human(total / workers),
        workers,
        if workers > 1.0 { "s" } else { "" },
        if to_train == 1 { "" } else { "s" },
        req.scenes.len() * req.models.len()
    ))
}
