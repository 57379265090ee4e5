//! The wandering a calibrated scene walks with ([`crate::sim::wander`]), chosen per scene by
//! simulation.
//!
//! The floor fields send synthetic walkers along shortest paths, straighter than the real ones
//! (README, "Calibrated scenes"). How much real paths bend differs by scene (straightness over
//! 8 s, p5: univ 0.75, zara2 0.88, hotel 0.95), and a drift strong enough for univ would make
//! hotel's walkers swerve, so the spread is chosen per scene: the scenario of the chosen
//! avoidance's fit is simulated once with each spread of [`WANDER_DEG`], and the one whose
//! walking motion is closest to the real recording ([`super::avoidance::motion_miss`], which
//! weighs straightness against the turning per step and the acceleration that a drift also
//! raises) is refitted (a drifting walker takes longer to cross, so the rate and speed factors
//! move) and kept if its refitted motion is still closer than without drift.

use serde::Serialize;

use super::avoidance::motion_miss;
use super::fit::{CalibrateError, simulate_stats};
use crate::data::stats::CrowdStats;
use crate::scenario::ScenarioSpec;

/// The spreads tried, degrees (the drift's correlation time is the scenario default, 4 s).
pub const WANDER_DEG: [f64; 4] = [6.0, 12.0, 18.0, 24.0];

/// One spread the calibration simulated.
#[derive(Debug, Clone, Serialize)]
pub struct WanderTrial {
    pub wander_deg: f64,
    /// Motion miss of one simulation at the fitted factors without drift.
    pub motion_miss: f64,
    /// Motion miss after refitting the three factors with this drift (only the spread that
    /// was refitted).
    pub refit_motion_miss: Option<f64>,
    pub chosen: bool,
}

/// `spec` with `wander_deg` set (0: the key left out, as before drifting existed).
pub fn with_wander(mut spec: ScenarioSpec, wander_deg: f64) -> ScenarioSpec {
    spec.social_force.wander_deg = (wander_deg > 0.0).then_some(wander_deg);
    spec
}

/// Simulates `spec` with every spread of [`WANDER_DEG`]; returns the trials, none chosen yet.
pub fn try_spreads(
    spec: &ScenarioSpec,
    real: &CrowdStats,
    path: &std::path::Path,
) -> Result<Vec<WanderTrial>, CalibrateError> {
    WANDER_DEG
        .iter()
        .map(|&w| {
            let stats = simulate_stats(&with_wander(spec.clone(), w), path)?;
            Ok(WanderTrial {
                wander_deg: w,
                motion_miss: motion_miss(real, &stats),
                refit_motion_miss: None,
                chosen: false,
            })
        })
        .collect()
}

/// The trial with the smallest motion miss, if it is below `without` (strictly: a tie keeps
/// the straight walkers).
pub fn best_spread(trials: &[WanderTrial], without: f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (k, t) in trials.iter().enumerate() {
        if t.motion_miss < best.map_or(without, |b| b.1) {
            best = Some((k, t.motion_miss));
        }
    }
    best.map(|b| b.0)
}

#[cfg(test)]
mod tests {
    use super::{WanderTrial, best_spread};

    #[test]
    fn the_closest_spread_wins_only_if_it_beats_walking_straight() {
        let t = |w: f64, m: f64| WanderTrial {
            wander_deg: w,
            motion_miss: m,
            refit_motion_miss: None,
            chosen: false,
        };
        let trials = [t(6.0, 2.0), t(12.0, 1.5), t(18.0, 1.7)];
        assert_eq!(best_spread(&trials, 3.0), Some(1));
        assert_eq!(best_spread(&trials, 1.5), None);
        assert_eq!(best_spread(&trials, 1.0), None);
        assert_eq!(best_spread(&[], 1.0), None);
    }
}
