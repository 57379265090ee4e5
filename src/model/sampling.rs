//! How sampled rollouts are drawn ([`Sampling`]), and the samples around a mean rollout
//! ([`around_mean`]); the step-by-step sampling itself is [`super::predict::continue_rollout`]
//! with [`super::predict::Feed::Sample`].

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::predict::Rollout;
use crate::geometry::Point;

/// How the sampled rollouts are drawn.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
#[value(rename_all = "snake_case")]
pub enum Sampling {
    /// The paper's: at every step a displacement is drawn from the predicted Gaussian and fed
    /// back, so the next step's Gaussian is conditioned on the sample. Right for a model trained
    /// teacher-forced, whose Gaussian is that of the next step given the true past.
    #[default]
    Sequential,
    /// Around the mean rollout: the model runs once, feeding back its mean, and sample `s` of an
    /// agent is the mean path plus `L_k·z_s` at every step `k` (`L_k` the Cholesky factor of
    /// step k's predicted covariance, `z_s` one standard-normal pair per agent and sample, shared
    /// by its 12 steps). Right for a model trained under scheduled sampling with P = 1: there
    /// the Gaussian of step k is fitted to the true position minus the model's own mean
    /// position, i.e. it is already the spread of the whole rollout's error at that step, and
    /// feeding a sample back would add that spread again at every step (the compounding seen in
    /// the sampled protocols of the scheduled-sampling runs). The mean over samples of the ADE
    /// depends only on each step's marginal, which this draws exactly; sharing `z_s` over the
    /// steps keeps every sample a smooth path, which is what best-of-K compares.
    AroundMean,
}

impl Sampling {
    /// How the samples are drawn, in words (for the rules printed beside the results).
    pub fn describe(&self) -> &'static str {
        match self {
            Sampling::Sequential => "each step's sample fed back",
            Sampling::AroundMean => "drawn around the mean rollout",
        }
    }

    /// The sampling of serialized evaluation settings (`settings.sampling` in a report's
    /// rules): absent, as the paper's is, or unreadable reads as the paper's.
    pub fn of_settings(settings: &serde_json::Value) -> Sampling {
        serde_json::from_value(settings["sampling"].clone()).unwrap_or_default()
    }

    /// Whether this is the paper's (left out of serialized settings, so that the cache keys of
    /// evaluations made before the choice existed stay the same).
    pub fn is_sequential(&self) -> bool {
        *self == Sampling::Sequential
    }
}

/// `samples` rollouts around `mean` ([`Sampling::AroundMean`]), copy-major like
/// [`super::predict::Observed::replicate`] (rollout `c·B + b` is sample `c` of window `b`):
/// sample `c` of an agent is its mean path plus `L_k·z` at step `k`, one standard-normal pair
/// `z` per agent and sample.
pub fn around_mean(mean: &Rollout, samples: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<Vec<Point>>> {
    let mut out = Vec::with_capacity(samples * mean.positions.len());
    for _ in 0..samples {
        for (path, gauss) in mean.positions.iter().zip(&mean.gaussians) {
            let agents = path
                .iter()
                .zip(gauss)
                .map(|(p, g)| {
                    let z1: f64 = StandardNormal.sample(rng);
                    let z2: f64 = StandardNormal.sample(rng);
                    p.iter()
                        .zip(g)
                        .map(|(q, &[_, _, sx, sy, rho])| {
                            [
                                q[0] + sx * z1,
                                q[1] + sy * (rho * z1 + (1.0 - rho * rho).max(0.0).sqrt() * z2),
                            ]
                        })
                        .collect()
                })
                .collect();
            out.push(agents);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// One window of two agents walking along x, with the Gaussians of `sigma(k)` per step.
    fn rollout(sigma: impl Fn(usize) -> [f64; 3]) -> Rollout {
        let path = |y: f64| (0..12).map(|k| [0.5 * (k + 1) as f64, y]).collect();
        let g = |_: usize| {
            (0..12)
                .map(|k| {
                    let [sx, sy, rho] = sigma(k);
                    [0.5, 0.0, sx, sy, rho]
                })
                .collect()
        };
        Rollout {
            positions: vec![vec![path(0.0), path(3.0)]],
            gaussians: vec![vec![g(0), g(1)]],
        }
    }

    #[test]
    fn samples_around_the_mean_have_each_steps_spread_and_one_draw_per_path() {
        let mean = rollout(|k| [0.05 * (k + 1) as f64, 0.2, 0.5]);
        let n = 4000;
        let s = around_mean(&mean, n, &mut ChaCha8Rng::seed_from_u64(7));
        assert_eq!(s.len(), n, "copy-major: samples × windows");
        for k in [0, 5, 11] {
            let dx: Vec<f64> = s
                .iter()
                .map(|c| c[0][k][0] - mean.positions[0][0][k][0])
                .collect();
            let dy: Vec<f64> = s
                .iter()
                .map(|c| c[0][k][1] - mean.positions[0][0][k][1])
                .collect();
            let m = |v: &[f64]| v.iter().sum::<f64>() / n as f64;
            let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
            let (sx, sy) = (0.05 * (k + 1) as f64, 0.2);
            assert!(
                m(&dx).abs() < 4.0 * sx / (n as f64).sqrt(),
                "step {k}: mean {}",
                m(&dx)
            );
            assert!(
                (sd(&dx) / sx - 1.0).abs() < 0.05,
                "step {k}: sd x {}",
                sd(&dx)
            );
            assert!(
                (sd(&dy) / sy - 1.0).abs() < 0.05,
                "step {k}: sd y {}",
                sd(&dy)
            );
            let rho = dx.iter().zip(&dy).map(|(a, b)| a * b).sum::<f64>() / n as f64 / (sx * sy);
            assert!((rho - 0.5).abs() < 0.05, "step {k}: correlation {rho}");
        }
        // One draw per agent and sample, shared by its steps: the offset in units of the step's
        // σ is the same at every step (a smooth path, not a jitter), and differs between agents.
        for c in &s[..20] {
            let z: Vec<f64> = (0..12)
                .map(|k| (c[0][k][0] - mean.positions[0][0][k][0]) / (0.05 * (k + 1) as f64))
                .collect();
            assert!(z.iter().all(|v| (v - z[0]).abs() < 1e-9), "{z:?}");
            assert_ne!(c[0][0][0] - 0.5, c[1][0][0] - 0.5);
        }
    }

    #[test]
    fn samples_around_the_mean_depend_on_the_seed_only() {
        let mean = rollout(|_| [0.1, 0.1, 0.0]);
        let a = around_mean(&mean, 5, &mut ChaCha8Rng::seed_from_u64(1));
        let b = around_mean(&mean, 5, &mut ChaCha8Rng::seed_from_u64(1));
        let c = around_mean(&mean, 5, &mut ChaCha8Rng::seed_from_u64(2));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Without spread every sample is the mean path.
        let flat = rollout(|_| [0.0, 0.0, 0.0]);
        let s = around_mean(&flat, 3, &mut ChaCha8Rng::seed_from_u64(1));
        assert!(s.iter().all(|c| *c == flat.positions[0]));
    }
}
