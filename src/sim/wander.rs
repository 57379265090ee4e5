//! Wandering: a slow, smooth drift of each walker's desired direction.
//!
//! Why: the floor fields send every walker along a shortest path, so synthetic walkers were
//! straighter than real ones (straightness over 8 s, W1/σ 0.33 on zara2, 0.44 on univ, README
//! "Calibrated scenes") while they already turned *more* per 0.4 s step than real ones: real
//! paths bend gently over seconds, they do not jitter. So the drift is a smooth process, not
//! white noise on the heading: an Ornstein–Uhlenbeck process `x₁` (correlation time τ) passed
//! through a first-order low-pass filter with the same τ gives `x₂`, whose sample paths are
//! differentiable (the heading changes by O(dt) per step, not O(√dt)). The offset angle is `x₂`
//! scaled to a stationary standard deviation of `wander_deg`. Both filters are the exact
//! discrete-time ones for the step, so the stationary spread is exact at every `dt`:
//!
//! - `a = exp(−dt/τ)`, `x₁ ← a·x₁ + √(1 − a²)·z` (stationary variance 1),
//! - `x₂ ← a·x₂ + (1 − a)·x₁` (stationary variance (1 + a²)/(1 + a)², covariance with `x₁`
//!   1/(1 + a)),
//! - `θ = wander · x₂ · (1 + a)/√(1 + a²)`.
//!
//! A walker's state starts drawn from the stationary distribution, so people enter the view
//! already mid-curve, as real people do.

use super::forces::V2;

/// The largest offset of a walker's direction, degrees.
pub const MAX_ANGLE_DEG: f64 = 60.0;

/// The state of one walker's drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wander {
    x1: f64,
    x2: f64,
}

/// The per-step constants of the drift for one step `dt_s` and correlation time `tau_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WanderStep {
    a: f64,
    /// √(1 − a²): the innovation's weight.
    kick: f64,
    /// (1 + a)/√(1 + a²): `x₂` to unit stationary spread.
    norm: f64,
    /// Stationary standard deviation of the offset angle, radians.
    sd_rad: f64,
}

impl WanderStep {
    pub fn new(dt_s: f64, tau_s: f64, sd_deg: f64) -> WanderStep {
        let a = (-dt_s / tau_s).exp();
        WanderStep {
            a,
            kick: (1.0 - a * a).sqrt(),
            norm: (1.0 + a) / (1.0 + a * a).sqrt(),
            sd_rad: sd_deg.to_radians(),
        }
    }

    /// A state drawn from the stationary distribution, from two standard normal draws.
    pub fn start(&self, z1: f64, z2: f64) -> Wander {
        Wander {
            x1: z1,
            x2: (z1 + self.a * z2) / (1.0 + self.a),
        }
    }

    /// One step, from one standard normal draw.
    pub fn advance(&self, w: Wander, z: f64) -> Wander {
        let x1 = self.a * w.x1 + self.kick * z;
        Wander {
            x1,
            x2: self.a * w.x2 + (1.0 - self.a) * x1,
        }
    }

    /// The offset of the desired direction, radians, within ±[`MAX_ANGLE_DEG`] (the Gaussian
    /// tail would turn a walker away from its goal: at 45° it passes 90° 4.6 % of the time).
    pub fn angle(&self, w: Wander) -> f64 {
        let max = MAX_ANGLE_DEG.to_radians();
        (self.sd_rad * self.norm * w.x2).clamp(-max, max)
    }
}

/// `e` turned by `angle` radians (counter-clockwise).
#[inline]
pub fn rotate(e: V2, angle: f64) -> V2 {
    let (s, c) = angle.sin_cos();
    [c * e[0] - s * e[1], s * e[0] + c * e[1]]
}

#[cfg(test)]
mod tests {
    use super::{WanderStep, rotate};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    fn z(rng: &mut ChaCha8Rng) -> f64 {
        StandardNormal.sample(rng)
    }

    /// The offset's spread is the requested one, at a coarse and a fine step, from the first
    /// step on (the start is stationary).
    #[test]
    fn stationary_spread_is_the_requested_one() {
        for dt in [0.04, 0.4] {
            let st = WanderStep::new(dt, 4.0, 10.0);
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            let (mut first, mut later) = (Vec::new(), Vec::new());
            for _ in 0..4000 {
                let mut w = st.start(z(&mut rng), z(&mut rng));
                first.push(st.angle(w).to_degrees());
                for _ in 0..((8.0 / dt) as usize) {
                    w = st.advance(w, z(&mut rng));
                }
                later.push(st.angle(w).to_degrees());
            }
            for xs in [first, later] {
                let m = xs.iter().sum::<f64>() / xs.len() as f64;
                let sd =
                    (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / xs.len() as f64).sqrt();
                assert!(m.abs() < 0.6, "dt {dt}: mean {m}");
                assert!((sd - 10.0).abs() < 0.5, "dt {dt}: sd {sd}");
            }
        }
    }

    /// The start is the stationary joint distribution: Cov(x₁, x₂) = 1/(1 + a).
    #[test]
    fn the_start_is_stationary_jointly() {
        let st = WanderStep::new(0.4, 2.0, 10.0);
        let a = (-0.4f64 / 2.0).exp();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let n = 40000;
        let (mut c0, mut c1) = (0.0, 0.0);
        for _ in 0..n {
            let w = st.start(z(&mut rng), z(&mut rng));
            let v = st.advance(w, z(&mut rng));
            c0 += w.x1 * w.x2;
            c1 += v.x1 * v.x2;
        }
        for c in [c0 / n as f64, c1 / n as f64] {
            assert!(
                (c - 1.0 / (1.0 + a)).abs() < 0.02,
                "cov {c} vs {}",
                1.0 / (1.0 + a)
            );
        }
    }

    /// Smooth, not jittery: at dt = 0.04 s and τ = 4 s the offset changes by a small fraction
    /// of its spread per step (white noise of the same spread would change by √2·10° ≈ 14°),
    /// and successive changes are strongly correlated (the path bends, it does not zigzag).
    #[test]
    fn the_drift_is_smooth() {
        let st = WanderStep::new(0.04, 4.0, 10.0);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut w = st.start(z(&mut rng), z(&mut rng));
        let mut d = Vec::new();
        let mut prev = st.angle(w);
        for _ in 0..20000 {
            w = st.advance(w, z(&mut rng));
            let now = st.angle(w);
            d.push((now - prev).to_degrees());
            prev = now;
        }
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        assert!(rms < 0.2, "rms change per step {rms}°");
        let lag1: f64 =
            d.windows(2).map(|p| p[0] * p[1]).sum::<f64>() / d.iter().map(|x| x * x).sum::<f64>();
        assert!(lag1 > 0.9, "lag-1 correlation of the changes {lag1}");
    }

    #[test]
    fn rotate_turns_counter_clockwise_and_keeps_length() {
        let r = rotate([1.0, 0.0], std::f64::consts::FRAC_PI_2);
        assert!(r[0].abs() < 1e-12 && (r[1] - 1.0).abs() < 1e-12);
        let q = rotate([0.6, 0.8], 0.3);
        assert!(((q[0] * q[0] + q[1] * q[1]) - 1.0).abs() < 1e-12);
        assert_eq!(rotate([0.6, 0.8], 0.0), [0.6, 0.8]);
    }
}
