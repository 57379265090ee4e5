//! The random draws of one training epoch (stage: train), each epoch from its own RNG seeded by
//! the run's seed and the epoch's number, so a resumed run draws what an uninterrupted one did:
//! which windows it trains on and in what order, their rotations, and which are fed the
//! model's own predictions. Split from `loop` when the epoch's fill for small sets came in.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::TrainConfig;

fn epoch_rng(seed: u64, epoch: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ ((epoch as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)))
}

/// The random choices of one epoch over `n` training windows, all from the epoch's own RNG.
pub(super) struct EpochDraws {
    /// The windows trained on, in order: `train_windows_per_epoch` of them when it is set (a
    /// window twice or more when the set is smaller), else every window once.
    pub order: Vec<usize>,
    /// Each window's rotation (0 without augmentation).
    pub angles: Vec<f64>,
    /// Whether each window is fed the model's own prediction (scheduled sampling).
    pub free: Vec<bool>,
}

pub(super) fn epoch_draws(cfg: &TrainConfig, epoch: usize, n: usize) -> EpochDraws {
    let mut rng = epoch_rng(cfg.seed, epoch);
    // Shuffled passes over the set until the epoch holds its k windows (every window once
    // without a cap): the presets are sized in updates, and a synthetic hour of 750 windows
    // had trained for 4 × 750 instead of 4 × 1200 and not converged. A set of k or more takes
    // one pass, as before the fill, and so draws what it drew then.
    let k = cfg.train_windows_per_epoch.unwrap_or(n);
    let mut order: Vec<usize> = Vec::with_capacity(k.max(n));
    loop {
        let mut pass: Vec<usize> = (0..n).collect();
        pass.shuffle(&mut rng);
        order.extend(pass);
        if n == 0 || order.len() >= k {
            break;
        }
    }
    order.truncate(k);
    let angles: Vec<f64> = (0..n)
        .map(|_| {
            if cfg.rotate {
                rng.random_range(0.0..std::f64::consts::TAU)
            } else {
                0.0
            }
        })
        .collect();
    // Drawn after the angles, and only when used, so teacher-forced runs keep their draws.
    let feed = cfg.feed_probability(epoch);
    let free: Vec<bool> = if feed > 0.0 {
        (0..n).map(|_| rng.random_bool(feed)).collect()
    } else {
        vec![false; n]
    };
    EpochDraws {
        order,
        angles,
        free,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelName;
    use crate::train::config::Preset;

    /// The `default` preset's epoch size and the draws of `epoch` over `n` windows.
    fn default_draws(epoch: usize, n: usize) -> (usize, EpochDraws) {
        let cfg = TrainConfig::preset(Preset::Default, ModelName::Hh).expect("preset");
        let k = cfg.train_windows_per_epoch.expect("default caps the epoch");
        (k, epoch_draws(&cfg, epoch, n))
    }

    #[test]
    fn a_set_smaller_than_the_epoch_is_passed_over_again_until_the_epoch_is_full() {
        let (k, d) = default_draws(0, 500);
        assert_eq!(d.order.len(), k);
        // 1200 of 500: two whole passes and 200 of a third, each pass a permutation.
        let mut count = vec![0usize; 500];
        for &i in &d.order {
            count[i] += 1;
        }
        assert!(count.iter().all(|&c| (2..=3).contains(&c)), "{count:?}");
        for pass in d.order.chunks(500).take(2) {
            let mut p = pass.to_vec();
            p.sort_unstable();
            assert_eq!(p, (0..500).collect::<Vec<_>>());
        }
        assert_eq!((d.angles.len(), d.free.len()), (500, 500));
    }

    #[test]
    fn a_set_of_an_epoch_or_more_draws_a_subset_without_repeats() {
        let (k, d) = default_draws(1, 3000);
        assert_eq!(d.order.len(), k);
        let mut seen = d.order.clone();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), k, "no window twice");
        // The same draws every time (the epoch's own RNG).
        assert_eq!(default_draws(1, 3000).1.order, d.order);
    }
}
