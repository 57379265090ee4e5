//! The wandering a calibrated scene walks with ([`crate::sim::wander`]), chosen per scene by
//! simulation.
//!
//! The floor fields send synthetic walkers along shortest paths, straighter than the real ones
//! (README, "Calibrated scenes"). How much real paths bend differs by scene (straightness over
//! 8 s, p5: univ 0.75, zara2 0.88, hotel 0.95), and a drift strong enough for univ would make
//! hotel's walkers swerve, so the spread is chosen per scene: the scenario of the chosen
//! avoidance's fit is simulated once with each drift of [`Drift::tried`], and the one whose
//! walking motion is closest to the real recording ([`super::avoidance::motion_miss`], which
//! weighs straightness against the turning per step and the acceleration that a drift also
//! raises) is refitted (a drifting walker takes longer to cross, so the rate and speed factors
//! move) and kept if its refitted motion is still closer than without drift.
//!
//! The drifts tried are the smooth spreads of [`WANDER_DEG`] and the spreads of [`TURN_DEG`]
//! *by turns* (`wander_turns`: a held heading, re-aimed on average every [`TURN_TAU_S`];
//! `sim::wander`), whose paths run straight between turns as real ones do. On univ_like
//! (smooth 6° shipped before), turns of 10° at τ 8 s took the W1/σ of the turn per step from
//! 0.29 to 0.13, straightness from 0.42 to 0.25 and acceleration from 0.26 to 0.16, 15° to
//! 0.08, 0.18 and 0.13 (one simulation each, 2026-12-17); the calibration chose 10°, 15° moved
//! a band median past the tolerance.
//!
//! A spread is only eligible if it keeps the median turn per step in every nearest-neighbour
//! band within [`BAND_P50_TOL_DEG`] of the real one, or no further off than the straight
//! walkers are ([`band_p50_excess`]): the issue's own target, which W1 (dominated by the tails)
//! does not see. Without this, univ took 24° at an hour and its band medians went from within
//! 1° everywhere to 2.0–3.1° against the real 0.6–1.3°.

use serde::Serialize;

use super::avoidance::{closest_below, motion_miss};
use super::fit::{CalibrateError, simulate_stats};
use crate::data::stats::{CrowdStats, NN_BANDS_M, nn_band_name};
use crate::scenario::ScenarioSpec;

/// The spreads tried, degrees (the smooth drift's correlation time is the scenario default,
/// 4 s).
pub const WANDER_DEG: [f64; 4] = [6.0, 12.0, 18.0, 24.0];
/// The spreads tried by turns, degrees.
pub const TURN_DEG: [f64; 4] = [5.0, 10.0, 15.0, 20.0];
/// The mean time between turns, s: not fitted (on univ_like 6 s and 8 s scored alike, 4 s
/// raised the turn per step on zara_like).
pub const TURN_TAU_S: f64 = 8.0;

/// A wandering: its spread and kind (0°: walking straight).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Drift {
    pub wander_deg: f64,
    /// By turns (`social_force.wander_turns`, at [`TURN_TAU_S`]) rather than smooth.
    pub turns: bool,
}

impl Drift {
    pub const NONE: Drift = Drift {
        wander_deg: 0.0,
        turns: false,
    };

    /// Every drift tried: the smooth spreads, then the spreads by turns.
    pub fn tried() -> impl Iterator<Item = Drift> {
        let smooth = WANDER_DEG.iter().map(|&w| Drift {
            wander_deg: w,
            turns: false,
        });
        smooth.chain(TURN_DEG.iter().map(|&w| Drift {
            wander_deg: w,
            turns: true,
        }))
    }

    /// How the scenario's description names it.
    pub fn describe(self) -> String {
        match (self.wander_deg > 0.0, self.turns) {
            (false, _) => "none".to_string(),
            (true, false) => format!(
                "a smooth drift of the walking direction, spread {}°",
                self.wander_deg
            ),
            (true, true) => format!(
                "by turns: a held heading, re-aimed on average every {TURN_TAU_S} s at a spread of {}°",
                self.wander_deg
            ),
        }
    }
}

/// A band's median turn may differ from the real one by this much, degrees.
pub const BAND_P50_TOL_DEG: f64 = 1.0;
/// Slack on the straight walkers' own excess (a seed's noise), degrees.
const EXCESS_SLACK_DEG: f64 = 0.1;

/// How far past [`BAND_P50_TOL_DEG`] the worst nearest-neighbour band's median turn per step
/// is from the real one, degrees (0: every band within; a band missing on a side is skipped).
pub fn band_p50_excess(real: &CrowdStats, got: &CrowdStats) -> f64 {
    (0..=NN_BANDS_M.len())
        .filter_map(|k| {
            let name = nn_band_name(k);
            let r = real.get(&name)?.summary.p50?;
            let g = got.get(&name)?.summary.p50?;
            Some(((g - r).abs() - BAND_P50_TOL_DEG).max(0.0))
        })
        .fold(0.0, f64::max)
}

/// One drift the calibration simulated.
#[derive(Debug, Clone, Serialize)]
pub struct WanderTrial {
    pub wander_deg: f64,
    /// By turns rather than smooth.
    pub turns: bool,
    /// Motion miss of one simulation with this drift, at the factors fitted without it.
    pub motion_miss: f64,
    /// [`band_p50_excess`] of that simulation, degrees.
    pub band_p50_excess_deg: f64,
    /// Whether its band medians allow it (within the tolerance, or no worse than straight).
    pub eligible: bool,
    /// Motion miss after refitting the fit's factors with this drift (only the spread that
    /// was refitted).
    pub refit_motion_miss: Option<f64>,
    pub chosen: bool,
}

/// `spec` with the drift set (0°: the keys left out, as before drifting existed; smooth: no
/// `wander_turns` key, as before turns existed).
pub fn with_wander(mut spec: ScenarioSpec, d: Drift) -> ScenarioSpec {
    let on = d.wander_deg > 0.0;
    let f = &mut spec.social_force;
    f.wander_deg = on.then_some(d.wander_deg);
    f.wander_tau_s = (on && d.turns).then_some(TURN_TAU_S);
    f.wander_turns = (on && d.turns).then_some(true);
    spec
}

impl WanderTrial {
    pub fn drift(&self) -> Drift {
        Drift {
            wander_deg: self.wander_deg,
            turns: self.turns,
        }
    }
}

/// Whether a drift whose band excess is `excess` may be written, the straight walkers' being
/// `straight`.
pub fn eligible(excess: f64, straight: f64) -> bool {
    excess <= straight.max(0.0) + EXCESS_SLACK_DEG
}

/// Simulates `spec` with every drift of [`Drift::tried`]; returns the trials, none chosen yet.
/// `base` is the straight walkers' [`band_p50_excess`] (the fit's).
pub fn try_spreads(
    spec: &ScenarioSpec,
    real: &CrowdStats,
    base: f64,
    path: &std::path::Path,
) -> Result<Vec<WanderTrial>, CalibrateError> {
    Drift::tried()
        .map(|d| {
            let stats = simulate_stats(&with_wander(spec.clone(), d), path)?;
            let excess = band_p50_excess(real, &stats);
            Ok(WanderTrial {
                wander_deg: d.wander_deg,
                turns: d.turns,
                motion_miss: motion_miss(real, &stats),
                band_p50_excess_deg: excess,
                eligible: eligible(excess, base),
                refit_motion_miss: None,
                chosen: false,
            })
        })
        .collect()
}

/// The eligible trial with the smallest motion miss, if it is below `without` (strictly: a
/// tie keeps the straight walkers).
pub fn best_spread(trials: &[WanderTrial], without: f64) -> Option<usize> {
    closest_below(
        trials.iter().map(|t| t.eligible.then_some(t.motion_miss)),
        without,
    )
}

#[cfg(test)]
mod tests {
    use super::{WanderTrial, best_spread, eligible};

    #[test]
    fn the_closest_spread_wins_only_if_it_beats_walking_straight() {
        let t = |w: f64, m: f64| WanderTrial {
            wander_deg: w,
            turns: false,
            motion_miss: m,
            band_p50_excess_deg: 0.0,
            eligible: w < 24.0,
            refit_motion_miss: None,
            chosen: false,
        };
        let trials = [t(6.0, 2.0), t(12.0, 1.5), t(18.0, 1.7), t(24.0, 1.2)];
        // 24° would be closest but is not eligible.
        assert_eq!(best_spread(&trials, 3.0), Some(1));
        assert_eq!(best_spread(&trials, 1.5), None);
        assert_eq!(best_spread(&trials, 1.0), None);
        assert_eq!(best_spread(&[], 1.0), None);
    }

    #[test]
    fn a_drift_may_not_push_band_medians_past_the_tolerance() {
        // Straight walkers within 1° everywhere: a drift must stay within (plus the slack).
        assert!(eligible(0.0, 0.0));
        assert!(eligible(0.08, 0.0));
        assert!(!eligible(0.7, 0.0));
        // Straight walkers already 0.1° past it: the drift may be as far, not farther.
        assert!(eligible(0.15, 0.1));
        assert!(!eligible(0.4, 0.1));
    }
}
