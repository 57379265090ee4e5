//! The arrival waves a calibrated scene gets ([`crate::sim::waves`]), chosen per scene by
//! simulation.
//!
//! Poisson arrivals leave the count of people in view too steady where the real one comes in
//! waves: variance / mean of the people per frame, real hotel 4.06 and eth 4.81 against
//! 1.2–1.8 synthetic (people per frame W1/σ 0.31–0.36). So when the fitted scene's dispersion
//! is below the real one, its scenario is simulated once with each of [`WAVES`] (log-normal
//! waves of four spreads, on/off waves of four on-shares) at [`WAVE_TAU_S`], and the waves with
//! the smallest [`score`] (the walking motion's miss plus the people per frame's W1/σ: waves
//! crowd the view at times, and the motion has to stay as close), if below the scene's without
//! waves, are written: refitted (the rates, speeds and dwelling move a little) if the refit
//! comes closer still, else at the factors fitted without waves (the refit's first round is
//! that very scenario).
//!
//! Why on/off waves too: log-normal waves raise the count's variance with open-ended peaks, and
//! real hotel's count is lulls and moderate crowds instead (its view empty in 35.4 % of frames,
//! one or two people in 10.2 %; hotel_like with log-normal waves of sd 0.75: 13.3 % and 33.5 %,
//! whole runs). Copies of hotel_like with on/off waves at share 0.5 and τ 10 s (not refitted,
//! seeds 7, 8 and 9, 2026-12-24): empty 33.4 % and one or two people 13.3 % (seed 7), and
//! W1/σ of the neighbour distance 0.08–0.18 against 0.27–0.35 with the log-normal waves, people
//! per frame 0.07–0.11 against 0.19–0.22, straightness over 8 s 0.20–0.39 against 0.21–0.38.
//!
//! The correlation time is not fitted: 10 s gives the synthetic count real hotel's
//! autocorrelation (measured: real 0.66 at 4 s and 0.32 at 10 s, hotel_like with waves of
//! sd 0.8 at τ 10 s 0.69 and 0.32, at τ 30 s 0.73 and 0.42; on/off waves at share 0.5 and
//! τ 10 s 0.74 and 0.42).

use serde::Serialize;

use super::avoidance::{MOTION_STATS, closest_below, w1_sum};
use super::fit::{CalibrateError, SCORE_SEEDS, at_next_seeds, simulate_stats};
use crate::data::stats::CrowdStats;
use crate::scenario::spec::ArrivalWavesSpec;
use crate::scenario::{ScenarioSpec, WaveShape};

/// The waves tried: log-normal at four spreads of the log rate, on/off at four on-shares.
pub const WAVES: [WaveShape; 8] = [
    WaveShape::LogNormal { sd: 0.25 },
    WaveShape::LogNormal { sd: 0.5 },
    WaveShape::LogNormal { sd: 0.75 },
    WaveShape::LogNormal { sd: 1.0 },
    WaveShape::OnOff { on_share: 0.8 },
    WaveShape::OnOff { on_share: 0.65 },
    WaveShape::OnOff { on_share: 0.5 },
    WaveShape::OnOff { on_share: 0.4 },
];
/// The waves' correlation time, s.
pub const WAVE_TAU_S: f64 = 10.0;
/// One shape of waves the calibration simulated.
#[derive(Debug, Clone, Serialize)]
pub struct WaveTrial {
    /// The waves (written as their key: `sd` for log-normal, `on_share` for on/off).
    #[serde(flatten)]
    pub shape: WaveShape,
    /// Mean [`score`] of [`SCORE_SEEDS`] simulations with these waves, at the factors fitted
    /// without them.
    pub score: f64,
    /// [`score`] of the one at the scenario's own seed (what a refit is compared with).
    pub first_score: f64,
    /// Variance / mean of its people per frame.
    pub dispersion: f64,
    /// [`score`] after refitting the factors with these waves (only the chosen one refitted).
    pub refit_score: Option<f64>,
    pub chosen: bool,
}

/// How the waves are written in the calibration's printout and the scenario's description.
pub fn describe(shape: WaveShape) -> String {
    match shape {
        WaveShape::LogNormal { sd } => format!("log-normal, spread {sd}"),
        WaveShape::OnOff { on_share } => format!("on/off, on {on_share} of the time"),
    }
}

/// How far a simulation's crowd is from the real one for the waves' choice: the motion miss
/// ([`super::avoidance::motion_miss`]) plus the people per frame's W1/σ (1 if missing), from one
/// comparison.
pub fn score(real: &CrowdStats, got: &CrowdStats) -> f64 {
    let mut names = MOTION_STATS.to_vec();
    names.push("people_per_frame");
    w1_sum(real, got, &names)
}

/// `spec` with arrival waves of `shape` at [`WAVE_TAU_S`] (`None`: the key left out).
pub fn with_waves(mut spec: ScenarioSpec, shape: Option<WaveShape>) -> ScenarioSpec {
    spec.arrival_waves = shape.map(|shape| {
        let (sd, on_share) = match shape {
            WaveShape::LogNormal { sd } => (Some(sd), None),
            WaveShape::OnOff { on_share } => (None, Some(on_share)),
        };
        ArrivalWavesSpec {
            sd,
            on_share,
            tau_s: Some(WAVE_TAU_S),
        }
    });
    spec
}

/// The mean [`score`] of `spec` over [`SCORE_SEEDS`] seeds from its own, given the score at
/// its own seed (`first`, already simulated).
pub fn mean_score(
    spec: &ScenarioSpec,
    first: f64,
    real: &CrowdStats,
    path: &std::path::Path,
) -> Result<f64, CalibrateError> {
    let rest = at_next_seeds(spec, path, |st| score(real, st))?;
    // Summed in seed order, as before the helper existed.
    Ok(rest.iter().fold(first, |sum, x| sum + x) / SCORE_SEEDS as f64)
}

/// Simulates `spec` with each of [`WAVES`] at [`SCORE_SEEDS`] seeds; returns the trials in that
/// order, none chosen yet, and each trial's crowd statistics at the scenario's own seed.
pub fn try_waves(
    spec: &ScenarioSpec,
    real: &CrowdStats,
    path: &std::path::Path,
) -> Result<(Vec<WaveTrial>, Vec<CrowdStats>), CalibrateError> {
    let mut trials = Vec::new();
    let mut stats = Vec::new();
    for shape in WAVES {
        let waved = with_waves(spec.clone(), Some(shape));
        let st = simulate_stats(&waved, path)?;
        let first_score = score(real, &st);
        trials.push(WaveTrial {
            shape,
            score: mean_score(&waved, first_score, real, path)?,
            first_score,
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
    use crate::scenario::WaveShape;

    #[test]
    fn the_closest_waves_win_only_if_they_beat_steady_rates() {
        let t = |sd: f64, score: f64| WaveTrial {
            shape: WaveShape::LogNormal { sd },
            score,
            first_score: score,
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
        assert_eq!(with_waves(spec.clone(), None).arrival_waves, None);
        let w = with_waves(spec.clone(), Some(WaveShape::LogNormal { sd: 0.5 }))
            .arrival_waves
            .expect("waves");
        assert_eq!((w.sd, w.on_share, w.tau_s), (Some(0.5), None, Some(10.0)));
        let w = with_waves(spec, Some(WaveShape::OnOff { on_share: 0.5 }))
            .arrival_waves
            .expect("waves");
        assert_eq!((w.sd, w.on_share, w.tau_s), (None, Some(0.5), Some(10.0)));
    }
}
