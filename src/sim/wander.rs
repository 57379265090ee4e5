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
//!
//! **By turns** (`social_force.wander_turns`): each walker holds a heading (absolute, not an
//! offset from its floor field's direction) and walks straight along it; on each step, with
//! probability 1 − a (so on average every τ), or when the held heading has come more than
//! [`REAIM_DEG`] off the field's direction (a corner, an obstacle, the goal passed), it re-aims:
//! the field's direction turned by a draw from N(0, `wander_deg`), clamped at ±[`REAIM_DEG`].
//! Why: real walkers mostly go straight and turn now and then. On zara2 the real median turn
//! per 0.4 s step is 0.4° (mean 2.7°) and the straightness over 8 s 0.988, against 0.8° and
//! 0.996 for zara_like: synthetic walkers turn more per step and less over seconds. An offset
//! held from the field's direction does not give straight legs: the field's waypoint is a few
//! metres ahead, so a walker off its line sees the direction to it turn at every step (sd 10°,
//! τ 4 s on zara_like: median turn per step 1.6°), as the smooth drift did. A re-aim takes the
//! steering's relaxation time (about a second).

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
    /// By turns (module doc): a held heading, re-aimed with probability `1 − a` per step.
    turns: bool,
}

/// By turns, a walker whose held heading is this far off its floor field's direction re-aims
/// at once, degrees: past a corner or an obstacle the field turns, and a walker holding its
/// old heading would walk into the wall.
pub const REAIM_DEG: f64 = 45.0;

/// `a` wrapped into (−π, π], radians.
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let x = a.rem_euclid(t);
    if x > std::f64::consts::PI { x - t } else { x }
}

impl WanderStep {
    pub fn new(dt_s: f64, tau_s: f64, sd_deg: f64) -> WanderStep {
        let a = (-dt_s / tau_s).exp();
        WanderStep {
            a,
            kick: (1.0 - a * a).sqrt(),
            norm: (1.0 + a) / (1.0 + a * a).sqrt(),
            sd_rad: sd_deg.to_radians(),
            turns: false,
        }
    }

    /// The drift by turns (module doc): a held heading, re-aimed on average every `tau_s`.
    pub fn turns(dt_s: f64, tau_s: f64, sd_deg: f64) -> WanderStep {
        WanderStep {
            turns: true,
            ..WanderStep::new(dt_s, tau_s, sd_deg)
        }
    }

    /// Whether the walkers wander by turns ([`WanderStep::turn`]) rather than smoothly.
    pub fn by_turns(&self) -> bool {
        self.turns
    }

    /// By turns: the heading a walker holds after this step (`x1`, radians, absolute), given
    /// the direction of its floor field `field_rad`, a standard normal draw `z` and a uniform
    /// draw `u` in [0, 1); `w` is `None` on its first walking step (it aims then).
    pub fn turn(&self, w: Option<Wander>, field_rad: f64, z: f64, u: f64) -> Wander {
        // Aims are clamped at the re-aim limit: an aim past it would be held for one step only.
        let max = REAIM_DEG.to_radians();
        let held = match w {
            Some(w) if u >= 1.0 - self.a && wrap(w.x1 - field_rad).abs() <= max => w.x1,
            _ => field_rad + (self.sd_rad * z).clamp(-max, max),
        };
        Wander { x1: held, x2: 0.0 }
    }

    /// By turns: the offset of the held heading from the field's direction, radians.
    pub fn turn_offset(&self, w: Wander, field_rad: f64) -> f64 {
        wrap(w.x1 - field_rad)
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

    /// By turns the heading is held (whatever the field's direction does, up to `REAIM_DEG`)
    /// and re-aimed with probability 1 − a per step, at the field's direction plus the draw.
    #[test]
    fn by_turns_the_heading_is_held_until_a_turn() {
        let st = WanderStep::turns(0.04, 8.0, 10.0);
        let a = (-0.04f64 / 8.0).exp();
        // The first step aims: field direction + 10° × z.
        let w = st.turn(None, 0.3, 1.0, 0.99);
        assert!((st.turn_offset(w, 0.3) - 10f64.to_radians()).abs() < 1e-12);
        // Held while the field turns by 30° (offset now 40°), even with a new draw.
        let held = st.turn(Some(w), 0.3 - 30f64.to_radians(), -2.0, 1.0 - a);
        assert_eq!(held, w);
        // Past 45° off the field it re-aims at once.
        let reaimed = st.turn(Some(w), 0.3 - 40f64.to_radians(), 0.5, 0.99);
        assert!(
            (st.turn_offset(reaimed, 0.3 - 40f64.to_radians()) - 5f64.to_radians()).abs() < 1e-12
        );
        // A turn: u below 1 − a.
        let turned = st.turn(Some(w), 0.3, -1.0, 0.0);
        assert!((st.turn_offset(turned, 0.3) + 10f64.to_radians()).abs() < 1e-12);
        // The offset wraps: a held heading of +179° is 2° clockwise of a field at −179°.
        let w = st.turn(None, 179f64.to_radians(), 0.0, 0.99);
        assert!((st.turn_offset(w, -179f64.to_radians()) + 2f64.to_radians()).abs() < 1e-9);
    }

    /// Turns come on average every τ: over 10⁵ steps of 0.04 s at τ 8 s, 500 ± 10 %.
    #[test]
    fn by_turns_the_mean_time_between_turns_is_tau() {
        use rand::Rng;
        let st = WanderStep::turns(0.04, 8.0, 10.0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut w = st.turn(None, 0.0, z(&mut rng), 0.5);
        let mut turns = 0;
        for _ in 0..100_000 {
            let u = rng.random::<f64>();
            let v = st.turn(Some(w), 0.0, z(&mut rng), u);
            turns += usize::from(v != w);
            w = v;
        }
        assert!((450..=550).contains(&turns), "{turns} turns");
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
