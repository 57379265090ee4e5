//! Arrival waves: one slowly varying factor on every flow's arrival rate.
//!
//! Why: the people in view of a real scene come and go in waves. Real hotel's count per frame
//! has a variance 4.06 times its mean, eth's 4.81; Poisson arrivals give about 1.2–1.8 (groups
//! and crowding add a little), and `bench stats` measured the people-per-frame distance at
//! W1/σ 0.31–0.36 on those scenes. At hotel's peaks several groups cross in both directions
//! within seconds: the waves are shared by the flows, not one route's queue (per-flow
//! `bursts` matched hotel's variance but raised CVM's test error there from 0.338 to 0.603 m,
//! README "Calibrated scenes").
//!
//! Two shapes of the factor `m(t)`, both of mean 1:
//!
//! - **log-normal** (`sd`): `m = exp(sd·x − sd²/2)` with `x` a stationary Ornstein–Uhlenbeck
//!   process of unit variance and correlation time τ (exact discrete step, `a = exp(−dt/τ)`,
//!   `x ← a·x + √(1 − a²)·z`). Its peaks are open-ended: at sd 1.25 some seconds bring several
//!   times the mean rate, and the crowded peaks made hotel_like's walkers swerve (straightness
//!   over 8 s W1/σ 0.28–1.35 over three seeds, against 0.21–0.38 at the shipped sd 0.75).
//! - **on/off** (`on_share` p): `m = 1/p` while on, 0 while off, the state a two-state Markov
//!   process switching on at rate `p/τ` and off at rate `(1 − p)/τ`. It is on a share p of
//!   the time and its autocorrelation is `exp(−t/τ)` (as the OU's `x`); mean lulls last
//!   `τ/p`. Why: real hotel's view is empty in 35.4 % of its frames (lulls of 6–44 s), where
//!   hotel_like's arrivals under log-normal waves leave it empty in 13.3 % and put one or two
//!   people in view in 33.5 % of frames (real 10.2 %): lone walkers far apart, the neighbour
//!   distance's W1/σ 0.35. Lulls without higher peaks are what the real count shows, and a
//!   bounded factor (at most 1/p) gives them ([`crate::calibrate::waves`] has the figures).
//!
//! The arrival process runs on the clock `t' = Σ m·dt`: a Poisson process in `t'` is one with
//! rate `λ·m(t)` in `t`, so the flows' exponential gaps (and their bursts) are drawn as before
//! and only compared against `t'`.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::scenario::WaveShape;

/// The wave factor's state and per-step constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveClock {
    shape: Shape,
    dt_s: f64,
    /// The arrivals' clock t', s.
    clock_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    LogNormal {
        a: f64,
        /// √(1 − a²): the innovation's weight.
        kick: f64,
        sd: f64,
        /// The OU state, unit stationary variance.
        x: f64,
    },
    OnOff {
        on_share: f64,
        /// Probability of switching on while off, and off while on, in one step.
        p_on: f64,
        p_off: f64,
        on: bool,
    },
}

impl WaveClock {
    /// A clock at t' = 0 whose state starts from the stationary distribution (the first
    /// arrivals already ride a wave), drawn from `rng`: one standard normal (log-normal waves,
    /// the draw every step as well) or one uniform (on/off waves, likewise).
    pub fn new(dt_s: f64, tau_s: f64, shape: WaveShape, rng: &mut impl Rng) -> WaveClock {
        let shape = match shape {
            WaveShape::LogNormal { sd } => {
                let a = (-dt_s / tau_s).exp();
                Shape::LogNormal {
                    a,
                    kick: (1.0 - a * a).sqrt(),
                    sd,
                    x: StandardNormal.sample(rng),
                }
            }
            WaveShape::OnOff { on_share } => Shape::OnOff {
                on_share,
                p_on: -(-on_share * dt_s / tau_s).exp_m1(),
                p_off: -(-(1.0 - on_share) * dt_s / tau_s).exp_m1(),
                on: rng.random::<f64>() < on_share,
            },
        };
        WaveClock {
            shape,
            dt_s,
            clock_s: 0.0,
        }
    }

    /// The current rate factor.
    pub fn factor(&self) -> f64 {
        match self.shape {
            Shape::LogNormal { sd, x, .. } => (sd * x - 0.5 * sd * sd).exp(),
            Shape::OnOff { on_share, on, .. } => {
                if on {
                    1.0 / on_share
                } else {
                    0.0
                }
            }
        }
    }

    /// Advances one step: the clock by the current factor times dt, then the state with one
    /// draw from `rng`. Returns the new clock.
    pub fn advance(&mut self, rng: &mut impl Rng) -> f64 {
        self.clock_s += self.factor() * self.dt_s;
        match &mut self.shape {
            Shape::LogNormal { a, kick, x, .. } => {
                let z: f64 = StandardNormal.sample(rng);
                *x = *a * *x + *kick * z;
            }
            Shape::OnOff {
                p_on, p_off, on, ..
            } => {
                let u = rng.random::<f64>();
                *on = if *on { u >= *p_off } else { u < *p_on };
            }
        }
        self.clock_s
    }

    pub fn clock_s(&self) -> f64 {
        self.clock_s
    }
}

#[cfg(test)]
mod tests {
    use super::{Shape, WaveClock};
    use crate::scenario::WaveShape;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The clock after `steps` steps of 0.04 s, and the state at every step: the OU's `x`, or
    /// 1/0 for on/off.
    fn run(shape: WaveShape, tau: f64, steps: usize, seed: u64) -> (WaveClock, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut w = WaveClock::new(0.04, tau, shape, &mut rng);
        let xs = (0..steps)
            .map(|_| {
                w.advance(&mut rng);
                match w.shape {
                    Shape::LogNormal { x, .. } => x,
                    Shape::OnOff { on, .. } => f64::from(u8::from(on)),
                }
            })
            .collect();
        (w, xs)
    }

    fn mean_var(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        (m, xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n)
    }

    fn autocorrelation(xs: &[f64], lag: usize) -> f64 {
        let (m, v) = mean_var(xs);
        xs.windows(lag + 1)
            .map(|w| (w[0] - m) * (w[lag] - m))
            .sum::<f64>()
            / (xs.len() - lag) as f64
            / v
    }

    #[test]
    fn the_clock_keeps_the_mean_rate() {
        // 4 hours at dt 0.04 s, τ 20 s: ~720 correlation times, so the clock's relative error
        // is about sd·√(2τ/T)·… ≈ 5 %; checked over four seeds together.
        let t = 4.0 * 3600.0;
        let steps = (t / 0.04) as usize;
        for shape in [
            WaveShape::LogNormal { sd: 0.8 },
            WaveShape::OnOff { on_share: 0.5 },
        ] {
            let mean: f64 = (0..4)
                .map(|s| run(shape, 20.0, steps, s).0.clock_s() / t)
                .sum::<f64>()
                / 4.0;
            assert!((mean - 1.0).abs() < 0.05, "{shape:?}: {mean}");
        }
        // No spread, or always on: the clock is the time itself.
        for shape in [
            WaveShape::LogNormal { sd: 0.0 },
            WaveShape::OnOff { on_share: 1.0 },
        ] {
            let (w, _) = run(shape, 20.0, 1000, 1);
            assert!((w.clock_s() - 40.0).abs() < 1e-9, "{shape:?}");
        }
    }

    #[test]
    fn the_state_is_stationary_with_the_set_correlation_time() {
        let (_, xs) = run(WaveShape::LogNormal { sd: 1.0 }, 10.0, 2_000_000, 7);
        let (m, v) = mean_var(&xs);
        assert!(
            m.abs() < 0.05 && (v - 1.0).abs() < 0.05,
            "mean {m}, var {v}"
        );
        // Autocorrelation at one τ (250 steps) is e^{-1}.
        let c = autocorrelation(&xs, 250);
        assert!((c - (-1f64).exp()).abs() < 0.05, "{c}");
    }

    #[test]
    fn on_off_waves_are_on_their_share_of_the_time_with_the_set_correlation_time() {
        // 2 million steps of 0.04 s at τ 10 s: 8000 correlation times.
        let (_, on) = run(WaveShape::OnOff { on_share: 0.3 }, 10.0, 2_000_000, 5);
        let (share, _) = mean_var(&on);
        assert!((share - 0.3).abs() < 0.02, "on {share}");
        let c = autocorrelation(&on, 250);
        assert!((c - (-1f64).exp()).abs() < 0.05, "{c}");
        // Lulls (runs of off steps) last τ/p = 10/0.3 s on average; about 1700 of them, so the
        // mean is within ±0.8 s (one σ).
        let mut lulls = Vec::new();
        let mut run_len = 0usize;
        for &x in &on {
            if x == 0.0 {
                run_len += 1;
            } else if run_len > 0 {
                lulls.push(run_len as f64 * 0.04);
                run_len = 0;
            }
        }
        let (mean_lull, _) = mean_var(&lulls);
        assert!((mean_lull - 10.0 / 0.3).abs() < 2.5, "{mean_lull}");
    }
}
