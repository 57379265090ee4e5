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
//! The factor is `m(t) = exp(sd·x(t) − sd²/2)` with `x` a stationary Ornstein–Uhlenbeck
//! process of unit variance and correlation time τ (exact discrete step, `a = exp(−dt/τ)`,
//! `x ← a·x + √(1 − a²)·z`), so `E[m] = 1` and the mean rates stay the flows'. The arrival
//! process runs on the clock `t' = Σ m·dt`: a Poisson process in `t'` is one with rate
//! `λ·m(t)` in `t`, so the flows' exponential gaps (and their bursts) are drawn as before and
//! only compared against `t'`.

/// The wave factor's state and per-step constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveClock {
    a: f64,
    /// √(1 − a²): the innovation's weight.
    kick: f64,
    sd: f64,
    dt_s: f64,
    /// The OU state, unit stationary variance.
    x: f64,
    /// The arrivals' clock t', s.
    clock_s: f64,
}

impl WaveClock {
    /// A clock at t' = 0 whose state `x` starts at the standard normal draw `z0` (the
    /// stationary distribution: the first arrivals already ride a wave).
    pub fn new(dt_s: f64, tau_s: f64, sd: f64, z0: f64) -> WaveClock {
        let a = (-dt_s / tau_s).exp();
        WaveClock {
            a,
            kick: (1.0 - a * a).sqrt(),
            sd,
            dt_s,
            x: z0,
            clock_s: 0.0,
        }
    }

    /// The current rate factor `exp(sd·x − sd²/2)`.
    pub fn factor(&self) -> f64 {
        (self.sd * self.x - 0.5 * self.sd * self.sd).exp()
    }

    /// Advances one step: the clock by the current factor times dt, then the state with the
    /// standard normal draw `z`. Returns the new clock.
    pub fn advance(&mut self, z: f64) -> f64 {
        self.clock_s += self.factor() * self.dt_s;
        self.x = self.a * self.x + self.kick * z;
        self.clock_s
    }

    pub fn clock_s(&self) -> f64 {
        self.clock_s
    }
}

#[cfg(test)]
mod tests {
    use super::WaveClock;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    fn run(sd: f64, tau: f64, steps: usize, seed: u64) -> (WaveClock, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut w = WaveClock::new(0.04, tau, sd, StandardNormal.sample(&mut rng));
        let xs = (0..steps)
            .map(|_| {
                w.advance(StandardNormal.sample(&mut rng));
                w.x
            })
            .collect();
        (w, xs)
    }

    #[test]
    fn the_clock_keeps_the_mean_rate() {
        // 4 hours at dt 0.04 s, τ 20 s: ~720 correlation times, so the clock's relative error
        // is about sd·√(2τ/T)·… ≈ 5 %; checked over four seeds together.
        let t = 4.0 * 3600.0;
        let steps = (t / 0.04) as usize;
        let mean: f64 = (0..4)
            .map(|s| run(0.8, 20.0, steps, s).0.clock_s() / t)
            .sum::<f64>()
            / 4.0;
        assert!((mean - 1.0).abs() < 0.05, "{mean}");
        // No spread: the clock is the time itself.
        let (w, _) = run(0.0, 20.0, 1000, 1);
        assert!((w.clock_s() - 40.0).abs() < 1e-9);
    }

    #[test]
    fn the_state_is_stationary_with_the_set_correlation_time() {
        let (_, xs) = run(1.0, 10.0, 2_000_000, 7);
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
        assert!(
            m.abs() < 0.05 && (v - 1.0).abs() < 0.05,
            "mean {m}, var {v}"
        );
        // Autocorrelation at one τ (250 steps) is e^{-1}.
        let lag = 250;
        let c = xs
            .windows(lag + 1)
            .map(|w| (w[0] - m) * (w[lag] - m))
            .sum::<f64>()
            / (n - lag as f64)
            / v;
        assert!((c - (-1f64).exp()).abs() < 0.05, "{c}");
    }
}
