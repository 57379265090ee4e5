//! Time estimates printed before long commands start, from rates measured on the project's
//! 2-core development machine (README, "Measured figures"). They are estimates: a slower or
//! busier machine takes longer; cached stages take seconds.

use super::PipelineError;
use super::cache::EvalCache;
use super::evaluate::EvalSettings;
use super::job::{finished_run, locate};
use super::predictor::Predictor;
use super::table::{TableRequest, member_job};
use crate::data::{Part, WindowSet};
use crate::eval::MetricConfig;
use crate::model::ModelName;
use crate::model::predict::Sampling;
use crate::train::checkpoint::data_digest;
use crate::train::{Preset, TrainConfig};

/// Seconds per training window of one run while another runs beside it, at `default`: a fixed
/// part (the 20 steps of per-op overhead) plus a part per squared node count (the pairwise
/// edges). Least-squares fits (of the relative error of the whole runs' seconds, validation
/// included) to the trainings of 2026-12-24 on the 2-core development machine, two side by side
/// on one thread each, nothing else running: all 30 of the eight-model table from empty runs
/// (`bench table --models srnn,social_attention,hh,hho,hh_cv,hho_cv,cvm,linear`, 23 min 15 s;
/// 4 epochs × 1200 windows of the five leave-one-out splits, mean nodes² 154.8 (univ) to
/// 1363.4 (zara2)), and for H-H and H-H-O also the 24 of that day's `bench run`s of hotel_like
/// and zara_like (the real hotel and zara2 splits, and synthetic crowds at 2019–5621 windows per
/// epoch, nodes² 175–273). The CV-origin heads share their plain head's rates (within 9 % of
/// them in the table). Against the table's runs the fit is within 6 % for S-RNN and Social
/// Attention and within −3…+9 % for the others on the four dense splits (univ's short runs
/// +17…+28 %); the `bench run`s' real-split runs took 18–30 % longer than it says, beside a
/// synthetic run. The fit before, of 2026-12-17 scaled by the H-H/H-H-O runs of 2026-12-24, had
/// Social Attention at twice its time and said about 39 min for that table.
fn s_per_window(model: ModelName, preset: Preset, mean_nodes_sq: f64) -> f64 {
    let (fixed, per_node_sq) = match model {
        ModelName::Srnn => (0.0002, 1.19e-5),
        ModelName::SocialAttention => (0.0008, 1.29e-5),
        ModelName::Hh | ModelName::HhCv => (0.0022, 1.32e-5),
        _ => (0.0037, 1.43e-5),
    };
    let s = fixed + per_node_sq * mean_nodes_sq;
    match preset {
        // Tiny models, one shard, teacher-forced: per-op overhead dominates.
        Preset::Quick => s / 4.0,
        Preset::Default | Preset::Long => s,
        // LSTM 256: about 8× the work per window.
        Preset::Paper => s * 8.0,
    }
}

/// What a split's training windows cost (see [`s_per_window`]): how many there are, and the
/// mean over them of the squared node count (counted pedestrians plus everyone else in the
/// window).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainCrowd {
    pub windows: usize,
    pub mean_nodes_sq: f64,
}

impl TrainCrowd {
    pub fn of(recordings: &[crate::data::Recording]) -> TrainCrowd {
        let windows = crate::data::windows_of(recordings, &crate::data::Protocol::default());
        let sum: f64 = windows
            .iter()
            .map(|w| ((w.agents.len() + w.others.len()) as f64).powi(2))
            .sum();
        TrainCrowd {
            windows: windows.len(),
            mean_nodes_sq: sum / windows.len().max(1) as f64,
        }
    }
}

/// Seconds of one training run (plus its validations), before early stopping, on a split of
/// `crowd`'s training windows: an epoch is all of them unless the config sets its size, and a
/// set smaller than that size is passed over again until the epoch is full
/// (`train::epoch`). Until 2026-12-24 this capped the epoch at the set's size, a leftover from
/// before the fill: the eight trainings on four draws of the steered hotel_like (their epochs
/// raised to 5 235–5 621 windows by `pipeline::budget`) were estimated at about 5 min and took
/// 11 min 41 s.
pub fn train_s(cfg: &TrainConfig, crowd: &TrainCrowd) -> f64 {
    let per_epoch = if crowd.windows == 0 {
        0
    } else {
        cfg.train_windows_per_epoch.unwrap_or(crowd.windows)
    };
    let val = cfg.val_windows.unwrap_or(200) as f64 * 0.01;
    let per_window = s_per_window(cfg.model, cfg.preset, crowd.mean_nodes_sq);
    cfg.epochs as f64 * (per_epoch as f64 * per_window + val) + 2.0
}

/// Seconds to evaluate a learned model on `set` under `settings`, one thread: the rollouts
/// cost about the padded agent pairs times the rollouts (the mean rollout, the teacher-forced
/// NLL pass, and the sampled ones when they are drawn step by step; samples drawn around the
/// mean rollout cost next to nothing). The coefficients were fitted on 2026-12-12 (univ's 947
/// windows at 30 samples drawn step by step took 532–650 s), and on 2026-12-24 the
/// around-the-mean evaluations of the eight-model table took what they say: univ (723 596
/// agent pairs) 36.1–41.6 s, estimated 42 s; zara2 2.4–3.4 s, estimated 7 s. Until then they
/// were scaled by 4 for the slow machine of 2026-12-17 (univ then 95–167 s, estimated 170 s),
/// four times what the machine of 2026-12-24 takes.
pub fn eval_s(set: &WindowSet, settings: &EvalSettings, learned: bool) -> f64 {
    members_eval_s(set, settings, usize::from(learned))
}

/// [`eval_s`] of a predictor of `members` checkpoints (0: a baseline, 1: one run, K: a seed
/// ensemble). An ensemble computes no NLL, and each member rolls out its mean and, drawn step
/// by step, all its samples: around the mean K rollouts against one run's 2 (univ on
/// 2026-12-22, K = 3: 111.7 and 119.2 s against 77.2 and 86.2 s for one run, 1.4–1.5×).
pub fn members_eval_s(set: &WindowSet, settings: &EvalSettings, members: usize) -> f64 {
    if members == 0 {
        return 0.05 + set.agents() as f64 * 2e-5;
    }
    let pairs: usize = set.windows.iter().map(|w| w.agents.len().pow(2)).sum();
    let rollouts = match (settings.sampling, members) {
        (Sampling::Sequential, 1) => settings.samples + 2,
        (Sampling::Sequential, k) => k * (settings.samples + 1),
        (Sampling::AroundMean, 1) => 2,
        (Sampling::AroundMean, k) => k,
    } as f64;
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
        let learned = req.models.iter().copied().find(|m| m.is_learned());
        let digest = if let Some(model) = learned {
            // The runs' data, the augmentation's train parts included.
            let (train, val) = member_job(req, scene, model, 0).training_data()?;
            Some((data_digest(&train, &val), train))
        } else {
            None
        };
        let mut crowd = None;
        for &m in &req.models {
            let predictor = match &digest {
                Some((digest, train)) if m.is_learned() => {
                    // Every member of an ensemble is a run of its own, where the table's job
                    // looks for it (`TrainJob::plan`, without loading the data again).
                    let mut dirs = Vec::new();
                    for k in 0..req.members.max(1) {
                        let job = member_job(req, scene, m, k);
                        let cfg = job.config()?;
                        let dir = locate(&job.home(), &cfg, digest);
                        if finished_run(&dir).is_none() {
                            to_train += 1;
                            let crowd = crowd.get_or_insert_with(|| TrainCrowd::of(train));
                            total += train_s(&cfg, crowd);
                        }
                        dirs.push(dir);
                    }
                    Predictor::open_ensemble(&dirs).ok()
                }
                _ => Predictor::baseline(m).ok(),
            };
            let cached = predictor.is_some_and(|p| {
                cache.exists(&EvalCache::key(&p.digest(), &set, &cfg, &req.settings))
            });
            if !cached {
                to_eval += 1;
                let members = if m.is_learned() {
                    req.members.max(1)
                } else {
                    0
                };
                total += members_eval_s(&set, &req.settings, members);
            }
        }
    }
    Ok(format!(
        "estimated time: about {} on {} core{} ({to_train} training run{} and {to_eval} of {} evaluations to do; training rates of the 2-core development machine on 2026-12-24; a slower or busier machine takes longer)",
        human(total / workers),
        workers,
        if workers > 1.0 { "s" } else { "" },
        if to_train == 1 { "" } else { "s" },
        req.scenes.len() * req.models.len()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_training_split_of_denser_windows_is_estimated_slower() {
        let srnn = TrainConfig::preset(Preset::Default, ModelName::Srnn).unwrap();
        let hho = TrainConfig::preset(Preset::Default, ModelName::Hho).unwrap();
        // univ's split against zara2's (mean nodes² 155 and 1363): in the eight-model table of
        // 2026-12-24 (4 epochs × 1200 windows, beside another run) H-H-O took 32.9 and 123.5 s,
        // S-RNN 19.9 and 88.2 s, so both are about 4× slower on the denser split.
        let crowd = |n2: f64| TrainCrowd {
            windows: 2000,
            mean_nodes_sq: n2,
        };
        let ratio = |c: &TrainConfig| train_s(c, &crowd(1363.0)) / train_s(c, &crowd(155.0));
        assert!((3.5..5.5).contains(&ratio(&srnn)), "{}", ratio(&srnn));
        assert!((3.0..4.5).contains(&ratio(&hho)), "{}", ratio(&hho));
        // H-H-O on zara2's split took 117.5 s (`bench run` of zara_like), 120.7 s (the hh + hho
        // table) and 123.5 s (the eight-model table) on 2026-12-24; the estimate is 121 s.
        let zara2 = train_s(&hho, &crowd(1363.0));
        assert!((110.0..135.0).contains(&zara2), "{zara2}");
        // The paper preset trains on every window: a finite estimate that grows with them.
        let paper = TrainConfig::preset(Preset::Paper, ModelName::Hho).unwrap();
        let (small, large) = (train_s(&paper, &crowd(155.0)), {
            let mut c = crowd(155.0);
            c.windows = 4000;
            train_s(&paper, &c)
        });
        assert!(small.is_finite() && large > 1.9 * small, "{small} {large}");
    }

    #[test]
    fn a_set_smaller_than_the_epoch_is_estimated_at_the_full_epoch() {
        // The epoch fill trains on the config's windows per epoch whatever the set's size.
        let mut hh = TrainConfig::preset(Preset::Default, ModelName::Hh).unwrap();
        hh.train_windows_per_epoch = Some(4800);
        let crowd = |windows| TrainCrowd {
            windows,
            mean_nodes_sq: 20.0,
        };
        assert_eq!(train_s(&hh, &crowd(1100)), train_s(&hh, &crowd(9000)));
        // Nothing to train on: the validations and the fixed part only.
        let val_only = hh.epochs as f64 * (hh.val_windows.unwrap_or(200) as f64 * 0.01) + 2.0;
        assert_eq!(train_s(&hh, &crowd(0)), val_only);
        // Without a size an epoch is every window once.
        hh.train_windows_per_epoch = None;
        assert!(train_s(&hh, &crowd(1100)) < train_s(&hh, &crowd(9000)));
    }

    #[test]
    fn the_crowd_of_a_split_counts_every_window_and_its_squared_nodes() {
        // univ's leave-one-out training part (the other four scenes): 2076 windows, mean
        // (agents + others)² 154.8, measured with a separate probe on 2026-12-17.
        let ds = crate::data::Dataset::open("eth_ucy").unwrap();
        let recs = ds.load("univ", crate::data::Part::Train).unwrap();
        let c = TrainCrowd::of(&recs);
        assert_eq!(c.windows, 2076);
        assert!((c.mean_nodes_sq - 154.8).abs() < 0.05, "{c:?}");
    }
}
