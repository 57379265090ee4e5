//! The arrival waves a calibrated scene gets ([`crate::sim::waves`]), chosen per scene by
//! simulation.
//!
//! Poisson arrivals leave the count of people in view too steady where the real one comes in
//! waves: variance / mean of the people per frame, real hotel 4.06 and eth 4.81 against
//! 1.2–1.8 synthetic (people per frame W1/σ 0.31–0.36). So when the fitted scene's dispersion
//! is below the real one, its scenario is simulated once with each spread of [`WAVE_SD`] at
//! [`WAVE_TAU_S`], and the spread with the smallest [`score`] (the walking motion's miss plus
//! the people per frame's W1/σ: waves crowd the view at times, and the motion has to stay as
//! close), if below the scene's without waves, is written: refitted (the rates, speeds and
//! dwelling move a little) if the refit comes closer still, else at the factors fitted without
//! waves (the refit's first round is that very scenario).
//!
//! The correlation time is not fitted: 10 s gives the synthetic count real hotel's
//! autocorrelation (measured: real 0.66 at 4 s and 0.32 at 10 s, hotel_like with waves of
//! sd 0.8 at τ 10 s 0.69 and 0.32, at τ 30 s 0.73 and 0.42).

use serde::Serialize;

use super::avoidance::{MOTION_STATS, closest_below, w1_sum};
use super::fit::{CalibrateError, simulate_stats};
use crate::data::stats::CrowdStats;
use crate::scenario::ScenarioSpec;
use crate::scenario::spec::ArrivalWavesSpec;

/// The spreads of the log arrival rate tried.
pub const WAVE_SD: [f64; 4] = [0.25, 0.5, 0.75, 1.0];
/// The waves' correlation time, s.
pub const WAVE_TAU_S: f64 = 10.0;

/// One spread the calibration simulated.
#[derive(Debug, Clone, Serialize)]
pub struct WaveTrial {
    pub sd: f64,
    /// [`score`] of one simulation with these waves, at the factors fitted without them.
    pub score: f64,
    /// Variance / mean of its people per frame.
    pub dispersion: f64,
    /// [`score`] after refitting the factors with these waves (only the spread refitted).
    pub refit_score: Option<f64>,
    pub chosen: bool,
}

/// How far a simulation's crowd is from the real one for the waves' choice: the motion miss
/// ([`super::avoidance::motion_miss`]) plus the people per frame's W1/σ (1 if missing), from one
/// comparison.
pub fn score(real: &CrowdStats, got: &CrowdStats) -> f64 {
    let mut names = MOTION_STATS.to_vec();
    names.push("people_per_frame");
    w1_sum(real, got, &names)
}

/// `spec` with arrival waves of spread `sd` at [`WAVE_TAU_S`] (0: the key left out).
pub fn with_waves(mut spec: ScenarioSpec, sd: f64) -> ScenarioSpec {
    spec.arrival_waves = (sd > 0.0).then_some(ArrivalWavesSpec {
        sd,
        tau_s: Some(WAVE_TAU_S),
    });
    spec
}

/// Simulates `spec` with every spread of [`WAVE_SD`]; returns the trials, none chosen yet,
/// and each simulation's crowd statistics.
pub fn try_waves(
    spec: &ScenarioSpec,
    real: &CrowdStats,
    path: &std::path::Path,
) -> Result<(Vec<WaveTrial>, Vec<CrowdStats>), CalibrateError> {
    let mut trials = Vec::new();
    let mut stats = Vec::new();
    for &sd in &WAVE_SD {
        let st = simulate_stats(&with_waves(spec.clone(), sd), path)?;
        trials.push(WaveTrial {
            sd,
            score: score(real, &st),
            dispersion: super::targets_of(&st).people_dispersion,
            refit_score: None,
            chosen: false,
        });
        stats.push(st);
    }
    Ok((trials, stats))
}

/// The trial with the smallest score, if it is below `without` (a tie keeps steady rates).
pub fn best_waves(trials: &[WaveTrial], without: f64) -> Option<usize> {
    closest_below(trials.iter().map(|t| Some(t.score)), without)
}

#[cfg(test)]
mod tests {
    use super::{WaveTrial, best_waves, with_waves};

    #[test]
    fn the_closest_waves_win_only_if_they_beat_steady_rates() {
        let t = |sd: f64, score: f64| WaveTrial {
            sd,
            score,
            dispersion: 2.0,
            refit_score: None,
            chosen: false,
        };
        let trials = [t(0.25, 1.4), t(0.5, 1.1), t(0.75, 1.3), t(1.0, 1.2)];
        assert_eq!(best_waves(&trials, 1.44), Some(1));
        assert_eq!(best_waves(&trials, 1.1), None);
        assert_eq!(best_waves(&[], 1.0), None);
    }

    #[test]
    fn no_spread_leaves_the_key_out() {
        let spec: crate::scenario::ScenarioSpec = serde_json::from_str(
            r#"{"name": "w", "seed": 1, "bounds": {"min": [0, 0], "max": [10, 10]}}"#,
        )
        .expect("spec");
        assert_eq!(with_waves(spec.clone(), 0.0).arrival_waves, None);
        let w = with_waves(spec, 0.5).arrival_waves.expect("waves");
        assert_eq!((w.sd, w.tau_s), (0.5, Some(10.0)));
    }
}
