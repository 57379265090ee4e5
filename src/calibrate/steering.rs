//! The steering of a calibrated scene that walks with the elliptical repulsion: the driving
//! term's relaxation time τ and the repulsion's strength V0, chosen per scene by simulation.
//!
//! Why: with the arrival waves fitted, hotel_like's last distance past 0.25 was the
//! straightness over 8 s (W1/σ 0.29 / 0.21 / 0.36 over seeds 7–9). Its bent sub-tracks pass
//! close to someone and turn (median heading change 22.1° against 5.5° on straight ones),
//! where real walkers pass as close without bending (README, "Tried next, and what closed
//! it"): at Helbing & Molnár's τ 0.5 s and V0 2.1 m²/s² a passer-by pushes the walker off
//! its line and the walker takes long to come back. Copies of the shipped hotel_like (not
//! refitted, seeds 7, 8, 9, 2026-12-24, W1/σ sum of the eight `bench stats` distances, and
//! the worst band's median turn per step off the real one):
//!
//! | τ s | V0 m²/s² | sum of the eight | past 0.25 | straightness | worst band |
//! | --- | --- | --- | --- | --- | --- |
//! | 0.5 | 2.1 | 0.906 / 0.892 / 0.955 | 1 / 0 / 1 | 0.29 / 0.21 / 0.36 | 0.59 / 0.38 / 0.46° |
//! | 0.5 | 1.0 | 0.758 / 0.755 / 0.721 | 0 / 0 / 0 | 0.16 / 0.20 / 0.13 | 1.87 / 1.43 / 1.56° |
//! | 0.3 | 2.1 | 0.739 / 0.663 / 0.679 | 0 / 0 / 0 | 0.14 / 0.17 / 0.15 | 1.44 / 0.78 / 1.48° |
//! | 0.3 | 2.5 | 0.670 / 0.849 / 0.787 | 0 / 0 / 0 | 0.15 / 0.16 / 0.19 | 0.75 / 0.61 / 0.77° |
//!
//! A weaker repulsion alone, or a quicker return alone, straightens the paths but leaves
//! walkers within 0.5 m of someone turning 1–2° less than real ones; the two together keep
//! that band within 1°. Other knobs tried on the same copies did worse: the range σ 0.2 or
//! 0.15 m (straightness 0.23–0.41, the closest band 0.96–1.74° under), the look-ahead 1 or
//! 0.5 s (that band 1.67–5.73° over), a weaker push from behind (0.1; the band 0.99–1.63°
//! under), τ 1 s (straightness 0.84–1.25).
//!
//! With `bench calibrate --steering`, every pair of [`TAUS_S`] × [`V0S_M2_S2`] other than the
//! defaults is simulated at the fitted factors over [`super::fit::SCORE_SEEDS`] seeds, and of
//! those whose band medians stay as close as the defaults' ([`super::wander::eligible`], on
//! the seeds' mean excess), the one with the smallest mean motion miss, if below the
//! defaults', is written (refitted if that comes closer at the scenario's seed). The weak repulsion with anticipation (the
//! UCY scenes and eth) is not searched: its V0 is part of that avoidance, and τ 0.3 or 0.4 s on
//! copies of zara_like and calibrated/zara1 raised the sum of the eight on most seeds
//! (zara_like 1.318–1.512 → 1.361–1.791 at 0.3 s; zara1 1.060–1.129 → 1.297–1.311).
//!
//! **Hotel's crowd is written with it; why it is off by default.** Calibrated with it, hotel
//! took τ 0.3 s and V0 2.5 m²/s²: every distance within 0.25 on seeds 7, 8 and 9. At the
//! preset's 1200 synthetic windows per epoch H-H and H-H-O trained on that crowd did worse on
//! real data (`bench run --seeds 5`, deterministic ADE on the real hotel test set, median of
//! the five draws: H-H 0.416 m against 0.261 m on the crowd before, H-H-O 0.293 against
//! 0.255 m; on the hotel split's validation parts, the other scenes, the same runs' H-H 1.234
//! against 0.587 m and H-H-O 0.917 against 0.600 m), and so did the crowds at τ 0.5 s with V0
//! 1.5 and at τ 0.4 s with V0 1.5. That was the budget, not the crowd: its windows hold a
//! quarter of the real split's agents, and with the synthetic epoch raised to the real run's
//! agents (`pipeline::budget`, 2026-12-24) the steered crowd's models score 0.238 (H-H) and
//! 0.230 m (H-H-O), the crowd before 0.233 and 0.237 m; so `hotel_like` is written with it
//! (docs/calibration.md, "The repulsion's steering"). It stays off by default because it
//! searches only scenes that walk with the repulsion, and of the shipped ones that is hotel's.

use serde::Serialize;

use super::avoidance::{closest_below, motion_miss};
use super::fit::{CalibrateError, at_next_seeds, simulate_stats};
use super::wander::{band_p50_excess, eligible};
use crate::data::stats::CrowdStats;
use crate::scenario::{ScenarioSpec, SocialForce};

/// Relaxation times of the driving term tried, s (Helbing & Molnár's 0.5 among them).
pub const TAUS_S: [f64; 3] = [0.3, 0.4, 0.5];
/// Repulsion strengths tried, m²/s² (Helbing & Molnár's 2.1 among them).
pub const V0S_M2_S2: [f64; 4] = [1.5, 2.1, 2.5, 3.0];

/// The relaxation time and repulsion strength a scene walks with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Steering {
    pub tau_s: f64,
    pub v0_m2_s2: f64,
}

impl Steering {
    /// Helbing & Molnár's, the simulator's defaults.
    pub fn defaults() -> Steering {
        let d = SocialForce::default();
        Steering {
            tau_s: d.tau_s,
            v0_m2_s2: d.ped_v0_m2_s2,
        }
    }

    /// Every pair of the grid but the defaults, τ major.
    pub fn tried() -> impl Iterator<Item = Steering> {
        TAUS_S
            .into_iter()
            .flat_map(|tau_s| V0S_M2_S2.map(|v0_m2_s2| Steering { tau_s, v0_m2_s2 }))
            .filter(|s| *s != Steering::defaults())
    }

    pub fn describe(self) -> String {
        format!(
            "relaxation time {} s, repulsion V0 {} m²/s²",
            self.tau_s, self.v0_m2_s2
        )
    }
}

/// `spec` with the steering `s` (a value at the simulator's default: its key left out).
pub fn with_steering(mut spec: ScenarioSpec, s: Steering) -> ScenarioSpec {
    let d = Steering::defaults();
    let f = &mut spec.social_force;
    f.tau_s = (s.tau_s != d.tau_s).then_some(s.tau_s);
    f.ped_v0_m2_s2 = (s.v0_m2_s2 != d.v0_m2_s2).then_some(s.v0_m2_s2);
    spec
}

/// The mean motion miss and band excess of a scenario over the scoring seeds.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SeedsScore {
    /// Mean [`motion_miss`].
    pub motion_miss: f64,
    /// Mean [`band_p50_excess`], degrees.
    pub band_p50_excess_deg: f64,
}

/// One steering the calibration simulated.
#[derive(Debug, Clone, Serialize)]
pub struct SteeringTrial {
    #[serde(flatten)]
    pub steering: Steering,
    #[serde(flatten)]
    pub score: SeedsScore,
    /// [`motion_miss`] at the scenario's own seed (what a refit is compared with).
    pub first_motion_miss: f64,
    /// Whether its band medians allow it (as close as the defaults', or within 1°).
    pub eligible: bool,
    /// Motion miss after refitting (only the chosen one).
    pub refit_motion_miss: Option<f64>,
    pub chosen: bool,
    /// Written refitted (the refit came closer at the scenario's seed and stayed eligible);
    /// chosen and not refitted: written at the factors fitted before.
    pub refitted: bool,
}

/// The motion miss and band excess of one run (`got`).
pub fn motion_and_band(real: &CrowdStats, got: &CrowdStats) -> (f64, f64) {
    (motion_miss(real, got), band_p50_excess(real, got))
}

/// The [`SeedsScore`] of `spec`, whose run at its own seed gave `first` ([`motion_and_band`]).
pub fn seeds_score(
    spec: &ScenarioSpec,
    first: (f64, f64),
    real: &CrowdStats,
    path: &std::path::Path,
) -> Result<SeedsScore, CalibrateError> {
    let mut runs = vec![first];
    runs.extend(at_next_seeds(spec, path, |st| motion_and_band(real, st))?);
    let n = runs.len() as f64;
    Ok(SeedsScore {
        motion_miss: runs.iter().map(|r| r.0).sum::<f64>() / n,
        band_p50_excess_deg: runs.iter().map(|r| r.1).sum::<f64>() / n,
    })
}

/// Simulates `spec` with every steering of [`Steering::tried`] over the scoring seeds; returns
/// the trials, none chosen yet, and each one's statistics at the scenario's own seed. `base`
/// is the defaults' score.
pub fn try_steering(
    spec: &ScenarioSpec,
    real: &CrowdStats,
    base: SeedsScore,
    path: &std::path::Path,
) -> Result<(Vec<SteeringTrial>, Vec<CrowdStats>), CalibrateError> {
    let mut trials = Vec::new();
    let mut stats = Vec::new();
    for steering in Steering::tried() {
        let steered = with_steering(spec.clone(), steering);
        let st = simulate_stats(&steered, path)?;
        let first = motion_and_band(real, &st);
        let score = seeds_score(&steered, first, real, path)?;
        trials.push(SteeringTrial {
            steering,
            score,
            first_motion_miss: first.0,
            eligible: eligible(score.band_p50_excess_deg, base.band_p50_excess_deg),
            refit_motion_miss: None,
            chosen: false,
            refitted: false,
        });
        stats.push(st);
    }
    Ok((trials, stats))
}

/// The eligible trial with the smallest mean motion miss, if below `without` (a tie keeps
/// the defaults).
pub fn best_steering(trials: &[SteeringTrial], without: f64) -> Option<usize> {
    closest_below(
        trials
            .iter()
            .map(|t| t.eligible.then_some(t.score.motion_miss)),
        without,
    )
}

#[cfg(test)]
mod tests {
    use super::{SeedsScore, Steering, SteeringTrial, best_steering, with_steering};

    #[test]
    fn the_grid_leaves_out_the_defaults() {
        let tried: Vec<Steering> = Steering::tried().collect();
        assert_eq!(tried.len(), 11);
        assert!(!tried.contains(&Steering::defaults()));
        assert_eq!(
            Steering::defaults(),
            Steering {
                tau_s: 0.5,
                v0_m2_s2: 2.1
            }
        );
    }

    #[test]
    fn default_values_leave_their_keys_out() {
        let spec: crate::scenario::ScenarioSpec = serde_json::from_str(
            r#"{"name": "s", "seed": 1, "bounds": {"min": [0, 0], "max": [10, 10]}}"#,
        )
        .expect("spec");
        let d = with_steering(spec.clone(), Steering::defaults()).social_force;
        assert_eq!((d.tau_s, d.ped_v0_m2_s2), (None, None));
        let s = with_steering(
            spec,
            Steering {
                tau_s: 0.3,
                v0_m2_s2: 2.1,
            },
        )
        .social_force;
        assert_eq!((s.tau_s, s.ped_v0_m2_s2), (Some(0.3), None));
    }

    #[test]
    fn the_closest_eligible_steering_wins_only_if_it_beats_the_defaults() {
        let t = |v0: f64, m: f64, eligible: bool| SteeringTrial {
            steering: Steering {
                tau_s: 0.3,
                v0_m2_s2: v0,
            },
            score: SeedsScore {
                motion_miss: m,
                band_p50_excess_deg: 0.0,
            },
            first_motion_miss: m,
            eligible,
            refit_motion_miss: None,
            chosen: false,
            refitted: false,
        };
        let trials = [t(1.5, 0.9, false), t(2.1, 1.1, true), t(2.5, 1.0, true)];
        assert_eq!(best_steering(&trials, 1.2), Some(2));
        assert_eq!(best_steering(&trials, 1.0), None);
        assert_eq!(best_steering(&[], 1.0), None);
    }
}
