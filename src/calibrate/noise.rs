//! The walker-to-walker spread of the annotation noise a calibrated BIWI scene gets
//! ([`crate::scenario::spec::SimulationSpec::position_noise_spread`]), chosen by simulation.
//!
//! One noise level for every walker gives each track about the same roughness, where the
//! hand-clicked BIWI tracks range from clean to rough: real eth at its true rate has a
//! per-track median acceleration of p10 0.35 / p90 0.96 m/s² (coefficient of variation 0.39
//! over 317 tracks), eth_like with one level 0.62 / 1.00 (0.19), and the acceleration's
//! W1/σ stayed at 0.26, its distribution too narrow (p5–p95 0.04–1.65 m/s² against
//! 0.04–2.17). Real hotel varies less (0.31 against 0.23). Post-processing a noise-free
//! simulation of eth_like with per-track log-normal scales (a scratch script, 2026-12-22) took
//! the acceleration's W1/σ from 0.265 to 0.130 at a spread of 0.4 and to 0.065 at 0.55, and
//! the turning's from 0.156 to 0.06, while hotel's moved little either way (README,
//! "Calibrated scenes").
//!
//! The spread does not change the motion (the noise is added to written positions only, from
//! streams of its own), so each spread is one simulation of the written scenario and nothing
//! is refitted. The estimated noise level ([`super::tracks::annotation_noise_m`], a mean over
//! all walking samples) stays the RMS level: the scale keeps `E[scale²] = 1`.

use serde::Serialize;

use super::avoidance::{MOTION_STATS, closest_below, w1_sum};
use super::fit::{CalibrateError, simulate_stats};
use crate::data::stats::CrowdStats;
use crate::scenario::ScenarioSpec;

/// The spreads tried.
pub const NOISE_SPREADS: [f64; 3] = [0.25, 0.5, 0.75];

/// One spread the calibration simulated.
#[derive(Debug, Clone, Serialize)]
pub struct NoiseTrial {
    pub spread: f64,
    /// [`score`] of one simulation with it.
    pub score: f64,
    pub chosen: bool,
}

/// How far a simulation's crowd is from the real one for the spread's choice: the motion miss
/// ([`super::avoidance::motion_miss`]) plus the speed's W1/σ, the statistics the noise on
/// written positions touches.
pub fn score(real: &CrowdStats, got: &CrowdStats) -> f64 {
    let mut names = MOTION_STATS.to_vec();
    names.push("speed_m_s");
    w1_sum(real, got, &names)
}

/// `spec` with the noise spread `spread` (0: the key left out).
pub fn with_noise_spread(mut spec: ScenarioSpec, spread: f64) -> ScenarioSpec {
    spec.simulation.position_noise_spread = (spread > 0.0).then_some(spread);
    spec
}

/// Simulates `spec` with every spread of [`NOISE_SPREADS`]; returns the trials, none chosen,
/// and each simulation's crowd statistics.
pub fn try_spreads(
    spec: &ScenarioSpec,
    real: &CrowdStats,
    path: &std::path::Path,
) -> Result<(Vec<NoiseTrial>, Vec<CrowdStats>), CalibrateError> {
    let mut trials = Vec::new();
    let mut stats = Vec::new();
    for &spread in &NOISE_SPREADS {
        let st = simulate_stats(&with_noise_spread(spec.clone(), spread), path)?;
        trials.push(NoiseTrial {
            spread,
            score: score(real, &st),
            chosen: false,
        });
        stats.push(st);
    }
    Ok((trials, stats))
}

/// The trial with the smallest score, if it is below `without` (a tie keeps one level).
pub fn best_spread(trials: &[NoiseTrial], without: f64) -> Option<usize> {
    closest_below(trials.iter().map(|t| Some(t.score)), without)
}

#[cfg(test)]
mod tests {
    use super::{NoiseTrial, best_spread, with_noise_spread};

    #[test]
    fn the_closest_spread_wins_only_if_it_beats_one_level() {
        let t = |spread: f64, score: f64| NoiseTrial {
            spread,
            score,
            chosen: false,
        };
        let trials = [t(0.25, 1.3), t(0.5, 1.1), t(0.75, 1.2)];
        assert_eq!(best_spread(&trials, 1.4), Some(1));
        assert_eq!(best_spread(&trials, 1.1), None);
        assert_eq!(best_spread(&[], 1.0), None);
    }

    #[test]
    fn no_spread_leaves_the_key_out() {
        let spec: crate::scenario::ScenarioSpec = serde_json::from_str(
            r#"{"name": "n", "seed": 1, "bounds": {"min": [0, 0], "max": [10, 10]},
                "simulation": {"position_noise_m": 0.03}}"#,
        )
        .expect("spec");
        let plain = with_noise_spread(spec.clone(), 0.0);
        assert_eq!(plain.simulation.position_noise_spread, None);
        assert_eq!(
            with_noise_spread(spec, 0.5)
                .simulation
                .position_noise_spread,
            Some(0.5)
        );
    }
}
