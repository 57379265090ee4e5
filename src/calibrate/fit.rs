//! The fit: simulate the calibrated scenario and correct the three factors that the raw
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
/// three (four with `bursts`: the dispersion of the people per frame too), each ratio kept within 1/100 and 100, so a missing figure counts as far as a
/// hundredfold miss (it counted 1, less than a 0.3 % standing share against a real 5.5 %,
/// and such a round could win).
fn miss(real: &Targets, got: &Targets, bursts: bool) -> f64 {
    let mut pairs = vec![
        (real.walking_p50_m_s, got.walking_p50_m_s),
        (real.people_per_frame, got.people_per_frame),
        (real.standing_share, got.standing_share),
    ];
    if bursts {
        pairs.push((real.people_dispersion, got.people_dispersion));
    }
    pairs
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

/// What [`fit`] kept: the closest round's scenario, statistics and factors, and every round.
pub struct Fitted {
    pub spec: ScenarioSpec,
    pub stats: CrowdStats,
    pub rounds: Vec<FitRound>,
    /// [speed, rate, dwell, burst] of the kept round (a refit starts from them).
    pub factors: [f64; 4],
}

/// The crowd statistics of one simulation of `spec` (validated as the file `path` would be).
pub fn simulate_stats(spec: &ScenarioSpec, path: &Path) -> Result<CrowdStats, CalibrateError> {
    let bytes = serde_json::to_vec(spec).unwrap_or_default();
    let sc = parse_scenario_with(path, &bytes, &limits_of(false))?;
    let sim = simulate(&sc, &mut |_, _| {})?;
    Ok(crowd_stats(&[sim.recording]))
}

/// How many seeds a choice after the fit scores each candidate with (the waves, the
/// steering): the scenario's and the next ones. Why: one run's straightness and neighbour
/// distance move by chance more than the candidates differ (hotel_like at its shipped waves,
/// seeds 7, 8, 9: straightness W1/σ 0.21, 0.38, 0.26), and with one seed the waves' choice
/// followed that chance: on/off at 0.65 scored 1.133 and at 0.5 1.250 on seed 7, 1.256 and
/// 1.211 over the three.
pub const SCORE_SEEDS: u64 = 3;

/// `f` of the crowd statistics of `spec` simulated at each of the [`SCORE_SEEDS`] − 1 seeds
/// after its own, in order (its own seed's run the caller has already).
pub fn at_next_seeds<T>(
    spec: &ScenarioSpec,
    path: &Path,
    f: impl Fn(&CrowdStats) -> T,
) -> Result<Vec<T>, CalibrateError> {
    (1..SCORE_SEEDS)
        .map(|k| {
            let mut other = spec.clone();
            other.seed = spec.seed.wrapping_add(k);
            Ok(f(&simulate_stats(&other, path)?))
        })
        .collect()
}

/// Runs `rounds` rounds from the factors `start` ((1, 1, 1, 1) for a first fit): each
/// simulates `build([speed, rate, dwell, burst])` and scales the speed factor by real /
/// synthetic median walking speed, the rate factor by real / synthetic walkers per frame
/// (people per frame less the `standing` people, who do not depend on it), the dwelling factor
/// by real / synthetic standing share and, with `bursts`, the mean burst size by
/// [`burst_update`] (without, it stays at `start`'s). Returns the
/// scenario of the round that came closest ([`miss`]): a scenario that was simulated and
/// measured, never an extrapolation (a correction can overshoot in a crowded scene), that
/// round's crowd statistics and factors, and every round's figures.
pub fn fit(
    build: &dyn Fn([f64; 4]) -> ScenarioSpec,
    real: Targets,
    standing: f64,
    rounds: usize,
    bursts: bool,
    path: &Path,
    start: [f64; 4],
) -> Result<Fitted, CalibrateError> {
    let mut f = start;
    let mut out: Vec<FitRound> = Vec::new();
    let mut best: Option<(f64, [f64; 4], CrowdStats)> = None;
    let clamp = |x: f64| x.clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    for _ in 0..rounds.max(1) {
        let stats = simulate_stats(&build(f), path)?;
        let got = targets_of(&stats);
        let m = miss(&real, &got, bursts);
        if best.as_ref().is_none_or(|b| m < b.0) {
            best = Some((m, f, stats));
        }
        out.push(FitRound {
            speed_scale: f[0],
            rate_scale: f[1],
            dwell_scale: f[2],
            burst_size: f[3],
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
        if bursts {
            f[3] = burst_update(f[3], real.people_dispersion, got.people_dispersion);
        }
    }
    let (_, factors, stats) = best.expect("at least one round");
    Ok(Fitted {
        spec: build(factors),
        stats,
        rounds: out,
        factors,
    })
}

/// Largest mean burst size the fit writes.
const BURST_MAX: f64 = 8.0;

/// The next mean burst size `m` from the real and synthetic dispersion of the people per frame.
/// A geometric burst of mean m has E[size²]/E[size] = 2m − 1, and the dispersion of a count of
/// independently arriving bursts grows in proportion to it, so 2m − 1 is scaled by real /
/// synthetic dispersion: m' = ((2m − 1)·D_real/D_syn + 1)/2, within [1, 8]. Unmeasurable
/// dispersion leaves m as it is.
pub fn burst_update(m: f64, real: f64, got: f64) -> f64 {
    if !(real > 0.0 && got > 0.0) {
        return m;
    }
    (((2.0 * m - 1.0) * real / got + 1.0) / 2.0).clamp(1.0, BURST_MAX)
}

#[cfg(test)]
mod tests {
    use super::{Targets, burst_update, miss};

    #[test]
    fn burst_size_follows_the_dispersion() {
        // Poisson-like synthetic crowd (1.24) against bursty real hotel (4.06): bursts of 2.14.
        assert!((burst_update(1.0, 4.06, 1.24) - 2.137).abs() < 1e-3);
        // Matched: unchanged; too dispersed at size 1: stays at 1 (no "negative" bursts).
        assert_eq!(burst_update(2.0, 3.0, 3.0), 2.0);
        assert_eq!(burst_update(1.0, 1.5, 2.0), 1.0);
        assert_eq!(burst_update(1.7, 0.0, 2.0), 1.7);
        assert_eq!(burst_update(3.0, 40.0, 1.0), 8.0);
    }

    #[test]
    fn a_missing_figure_counts_as_a_hundredfold_miss() {
        let t = |w: f64, p: f64, s: f64| Targets {
            walking_p50_m_s: w,
            people_per_frame: p,
            standing_share: s,
            people_dispersion: 2.0,
        };
        let real = t(1.5, 4.6, 0.055);
        assert_eq!(miss(&real, &real, true), 0.0);
        // The dispersion counts only when bursts are fitted.
        let bursty = Targets {
            people_dispersion: 4.0,
            ..real
        };
        assert_eq!(miss(&real, &bursty, false), 0.0);
        assert!((miss(&real, &bursty, true) - 2f64.ln()).abs() < 1e-12);
        let none = miss(&real, &t(1.5, 4.6, 0.0), false);
        let few = miss(&real, &t(1.5, 4.6, 0.003), false);
        assert!((none - 100f64.ln()).abs() < 1e-12, "{none}");
        assert!(few < none, "{few} vs {none}");
        assert!((miss(&t(1.5, 4.6, 0.0), &t(1.5, 4.6, 0.2), false) - 100f64.ln()).abs() < 1e-12);
        assert!((miss(&real, &t(f64::NAN, 4.6, 0.055), true) - 100f64.ln()).abs() < 1e-12);
    }
}
