//! The avoidance a calibrated scene walks with, chosen per scene by simulation.
//!
//! Helbing & Molnár's elliptical repulsion at its usual strength (V0 = 2.1 m²/s²) pushes
//! companions walking abreast as hard as people about to collide, so in the UCY scenes the
//! synthetic walkers turned 5–10× as much as the real ones when a neighbour was within 0.75 m.
//! A weak repulsion (V0 = 0.1 m²/s²) with the power-law anticipation ([`crate::sim::forces::anticipation`],
//! k = 0.5 m²/s², at most 1 m/s² per neighbour), which leaves walkers on parallel paths alone,
//! brought those turns close to real there (README, "Calibrated scenes"; the constants from a
//! grid of V0 ∈ {0.1, 0.25, 0.5, 2.1}, k ∈ {0, 0.5, 1, 1.5} and caps of 0.5–5 m/s² on the
//! calibrated univ and zara2 against their whole recordings). Until 2026-12-22 the candidate's
//! V0 was 0.25, the grid's best W1 sum; but the closest band (neighbour < 0.5 m) kept a median
//! turn per step 1.0° above real on both, all of it in strangers passing within half a metre
//! (`tools/close_turns.py`): the elliptical repulsion's exp(−b/σ) grows fastest at contact, and
//! a stronger anticipation made it worse. At V0 0.1 every band's median came within 1° on
//! copies of both scenes, and refitted, univ_like had all eight distances within 0.25. The
//! W1-based motion miss barely sees the medians, which is why the grid had preferred 0.25.
//! In the BIWI scenes the annotation
//! noise dominates the turning, and the strong repulsion matched their spacing better. So the
//! calibration fits the scene with each avoidance and keeps the one whose walking motion is
//! closer to the real recording ([`motion_miss`]).

use serde::Serialize;

use crate::data::stats::{CrowdStats, compare};
use crate::scenario::spec::SocialForceSpec;

/// The avoidance of a calibrated scene. Both switch the overlap bound on: real bodies do not
/// overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Avoidance {
    /// Helbing & Molnár's elliptical repulsion at its default strength.
    Repulsion,
    /// A weak repulsion with the power-law anticipation.
    Anticipation,
}

impl Avoidance {
    pub const ALL: [Avoidance; 2] = [Avoidance::Repulsion, Avoidance::Anticipation];

    pub fn name(self) -> &'static str {
        match self {
            Avoidance::Repulsion => "repulsion",
            Avoidance::Anticipation => "anticipation",
        }
    }

    /// The scenario's `social_force` section.
    pub fn social_force(self) -> SocialForceSpec {
        let bound = SocialForceSpec {
            separate_bodies: Some(true),
            ..Default::default()
        };
        match self {
            Avoidance::Repulsion => bound,
            Avoidance::Anticipation => SocialForceSpec {
                ped_v0_m2_s2: Some(0.1),
                anticipation_k_m2_s2: Some(0.5),
                anticipation_max_m_s2: Some(1.0),
                ..bound
            },
        }
    }

    /// For the scenario's description (the constants read from [`Avoidance::social_force`]).
    pub fn describe(self) -> String {
        let f = self.social_force();
        match (f.ped_v0_m2_s2, f.anticipation_k_m2_s2) {
            (Some(v0), Some(k)) => {
                format!("weak repulsion (V0 {v0} m²/s²) with power-law anticipation (k {k} m²/s²)")
            }
            _ => "Helbing–Molnár repulsion".to_string(),
        }
    }
}

/// The statistics of walking motion the avoidance shapes: turning (overall and in every
/// nearest-neighbour band), acceleration, straightness and the nearest neighbour's distance.
pub const MOTION_STATS: [&str; 9] = [
    "turn_deg",
    "turn_deg_nn_lt_0.5",
    "turn_deg_nn_0.5_0.75",
    "turn_deg_nn_0.75_1",
    "turn_deg_nn_1_2",
    "turn_deg_nn_gt_2",
    "accel_m_s2",
    "straightness_8s",
    "nn_dist_m",
];

/// Sum of W1/σ(real) over [`MOTION_STATS`] (a statistic missing on one side counts 1).
pub fn motion_miss(real: &CrowdStats, got: &CrowdStats) -> f64 {
    w1_sum(real, got, &MOTION_STATS)
}

/// Sum of W1/σ(real) over the statistics `names`, in order, from one comparison (a statistic
/// missing on one side counts 1).
pub fn w1_sum(real: &CrowdStats, got: &CrowdStats, names: &[&str]) -> f64 {
    let d = compare(real, got);
    names
        .iter()
        .map(|name| {
            d.iter()
                .find(|x| x.name == *name)
                .and_then(|x| x.w1_over_sigma)
                .unwrap_or(1.0)
        })
        .sum()
}

/// The index of the smallest of `scores` (`None`: not a candidate) if it is strictly below
/// `without`; the first of equal scores wins, and a tie with `without` keeps what there was.
pub fn closest_below(scores: impl IntoIterator<Item = Option<f64>>, without: f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (k, s) in scores.into_iter().enumerate() {
        if let Some(s) = s
            && s < best.map_or(without, |b| b.1)
        {
            best = Some((k, s));
        }
    }
    best.map(|b| b.0)
}

/// One avoidance the calibration fitted: its fit's miss (speed, rate, standing) and its
/// motion's miss; the written scenario is the trial with the smaller motion miss.
#[derive(Debug, Clone, Serialize)]
pub struct AvoidanceTrial {
    pub avoidance: Avoidance,
    pub fit_miss: f64,
    pub motion_miss: f64,
    pub chosen: bool,
}
