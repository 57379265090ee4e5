//! The fit: simulate the calibrated scenario and correct the two factors that the raw
//! measurements get wrong (see the module doc of [`super`]).

use std::path::Path;

use super::{FitRound, Targets, targets_of};
use crate::data::stats::{CrowdStats, crowd_stats};
use crate::scenario::{ScenarioError, ScenarioSpec, limits_of, parse_scenario_with};
use crate::sim::{SimError, simulate};

/// Why a calibration failed.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// The fitted scenario does not validate (a region or spot the real tracks put inside an
    /// obstacle, for instance): a bug of the calibration, or a scene it cannot describe.
    #[error("the calibrated scenario is invalid: {0}")]
    Scenario(#[from] ScenarioError),
    #[error("simulating the calibrated scenario: {0}")]
    Sim(#[from] SimError),
    #[error("{0}: no walking pedestrian to calibrate from")]
    NoWalkers(String),
}

impl CalibrateError {
    /// A scene without walkers is bad input (exit 2); the others are failures (exit 1).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, CalibrateError::NoWalkers(_))
    }
}

/// Factors are kept within these bounds (a fit that wants more says the model cannot match).
const SCALE_RANGE: (f64, f64) = (0.5, 3.0);

/// How far a round landed from the real figures: the sum of |ln(synthetic / real)| over the
/// three, each ratio kept within 1/100 and 100, so a missing figure counts as far as a
/// hundredfold miss (it counted 1, less than a 0.3 % standing share against a real 5.5 %,
/// and such a round could win).
fn miss(real: &Targets, got: &Targets) -> f64 {
    [
        (real.walking_p50_m_s, got.walking_p50_m_s),
        (real.people_per_frame, got.people_per_frame),
        (real.standing_share, got.standing_share),
    ]
    .iter()
    .map(|&(r, g)| match (r > 0.0, g > 0.0) {
        (false, false) => 0.0,
        (true, _) | (_, true) => {
            let ratio = if r > 0.0 { g / r } else { f64::INFINITY };
            if ratio.is_nan() {
                // A figure that could not be measured is as far as it gets.
                100f64.ln()
            } else {
                ratio.clamp(0.01, 100.0).ln().abs()
            }
        }
    })
    .sum()
}

/// Runs `rounds` rounds from factors (1, 1, 1): each simulates `build([speed, rate, dwell])`
/// and scales the speed factor by real / synthetic median walking speed, the rate factor by
/// real / synthetic walkers per frame (people per frame less the `standing` people, who do not
/// depend on it) and the dwelling factor by real / synthetic standing share. Returns the
/// scenario of the round that came closest ([`miss`]): a scenario that was simulated and
/// measured, never an extrapolation (a correction can overshoot in a crowded scene), that
/// round's crowd statistics, and every round's figures.
pub fn fit(
    build: &dyn Fn([f64; 3]) -> ScenarioSpec,
    real: Targets,
    standing: f64,
    rounds: usize,
    path: &Path,
) -> Result<(ScenarioSpec, CrowdStats, Vec<FitRound>), CalibrateError> {
    let mut f = [1.0f64; 3];
    let mut out: Vec<FitRound> = Vec::new();
    let mut best: Option<(f64, [f64; 3], CrowdStats)> = None;
    let clamp = |x: f64| x.clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    for _ in 0..rounds.max(1) {
        let spec = build(f);
        let bytes = serde_json::to_vec(&spec).unwrap_or_default();
        let sc = parse_scenario_with(path, &bytes, &limits_of(false))?;
        let sim = simulate(&sc, &mut |_, _| {})?;
        let stats = crowd_stats(&[sim.recording]);
        let got = targets_of(&stats);
        let m = miss(&real, &got);
        if best.as_ref().is_none_or(|b| m < b.0) {
            best = Some((m, f, stats));
        }
        out.push(FitRound {
            speed_scale: f[0],
            rate_scale: f[1],
            dwell_scale: f[2],
            got,
            miss: m,
        });
        if got.walking_p50_m_s > 0.0 {
            f[0] = clamp(f[0] * real.walking_p50_m_s / got.walking_p50_m_s);
        }
        let (want, have) = (
            real.people_per_frame - standing,
            got.people_per_frame - standing,
        );
        if want > 0.0 && have > 0.0 {
            f[1] = clamp(f[1] * want / have);
        }
        if got.standing_share > 0.0 {
            f[2] = clamp(f[2] * real.standing_share / got.standing_share);
        }
    }
    let (_, chosen, stats) = best.expect("at least one round");
    Ok((build(chosen), stats, out))
}

#[cfg(test)]
mod tests {
    use super::{Targets, miss};

    #[test]
    fn a_missing_figure_counts_as_a_hundredfold_miss() {
        let t = |w: f64, p: f64, s: f64| Targets {
            walking_p50_m_s: w,
            people_per_frame: p,
            standing_share: s,
        };
        let real = t(1.5, 4.6, 0.055);
        assert_eq!(miss(&real, &real), 0.0);
        let none = miss(&real, &t(1.5, 4.6, 0.0));
        let few = miss(&real, &t(1.5, 4.6, 0.003));
        assert!((none - 100f64.ln()).abs() < 1e-12, "{none}");
        assert!(few < none, "{few} vs {none}");
        assert!((miss(&t(1.5, 4.6, 0.0), &t(1.5, 4.6, 0.2)) - 100f64.ln()).abs() < 1e-12);
        assert!((miss(&real, &t(f64::NAN, 4.6, 0.055)) - 100f64.ln()).abs() < 1e-12);
    }
}
