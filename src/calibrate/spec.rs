//! The scenario file a calibration writes: the measured flows, stops and visits with
//! the fit's factors applied.

use super::avoidance::Avoidance;
use super::{CalibrateRequest, Measured, NOISE_FROM_M, Targets, round_to};
use crate::geometry::ObstacleSpec;
use crate::scenario::spec::{
    BoundsSpec, BurstSpec, DwellSpec, FlowSpec, GroupSpec, PauseSpec, RegionSpec, ScenarioSpec,
    SimulationSpec, SpeedSpec,
};

/// Walking flows arrive in bursts when the fit's mean burst size is at least this (below, the
/// key is left out: plain Poisson arrivals).
pub const BURSTS_FROM: f64 = 1.05;

/// What the fit's dwelling factor scales to bring the synthetic standing share to the real one
/// (`bench calibrate --dwell-by`).
///
/// - `share` (the default, every shipped scene but `zara_like`): the share of a flow's arrivals
///   who stop and the visits' rates: more people stop, each for the stays measured;
/// - `duration`: the stays of the dwellers and the visitors: as many people stop as were seen
///   stopping, each for longer. Why it exists: the measured stays are the p10–p90 range of the
///   stops seen, drawn log-uniformly, so the long stays of the recording's tail (and the stays
///   cut by its start and end) are missing from them, and the standing share falls short. On
///   zara2 the share fit then sent 1.75 times as many walkers to a dwell spot (16 % of the test
///   part's tracks stopped for 4 s or more and ended 3 m or more from where they began, against
///   the real 9 %), and each one's detour to its spot bent its 8 s sub-tracks: straightness
///   W1/σ 0.48–0.53 on seeds 7–9; with its stops left out 0.18–0.25 (docs/calibration.md,
///   "Stays, not stoppers").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum DwellFit {
    /// The share of walkers who stop at a dwell spot, and the visits' rates.
    #[default]
    Share,
    /// The stays of the dwellers and visitors (both ends of each range).
    Duration,
}

impl DwellFit {
    /// What a factor `f` did, for the description: to the flows' stops and to the visits.
    pub fn describe(self, f: f64) -> (String, String) {
        match self {
            DwellFit::Share => (
                format!("dwelling share × {f:.3}"),
                format!("rates × {f:.3}"),
            ),
            DwellFit::Duration => (
                format!("stays × {f:.3}, the dwelling share as seen"),
                format!("stays × {f:.3}"),
            ),
        }
    }

    /// The factor's name in the fit's printed rounds.
    pub fn factor_name(self) -> &'static str {
        match self {
            DwellFit::Share => "dwelling share",
            DwellFit::Duration => "stays",
        }
    }
}

/// A stay range `[min, max]` scaled by `f` (within the format's 3600 s), to 0.1 s.
fn scaled_stay(d: [f64; 2], f: f64) -> [f64; 2] {
    // Divided rather than multiplied by the step, so the file reads 70.1, not 70.10000000000001.
    let s = |x: f64| ((x * f * 10.0).round() / 10.0).clamp(0.1, 3600.0);
    [s(d[0]), s(d[1]).max(s(d[0]))]
}

/// The scenario of `measured` with the fit's factors (speed, rate, dwelling, burst size), the
/// avoidance and what the dwelling factor scales ([`DwellFit`]) applied.
pub fn scenario_spec(
    name: &str,
    description: String,
    real: &str,
    seed: u64,
    measured: &Measured,
    obstacles: Vec<ObstacleSpec>,
    ([speed_scale, rate_scale, dwell_scale, burst_size], avoidance, dwell_by): (
        [f64; 4],
        Avoidance,
        DwellFit,
    ),
) -> ScenarioSpec {
    let v = measured.view;
    let r3 = |x: f64| round_to(x, 0.001);
    // The factor goes to the share of stoppers (and the visits' rates) or to their stays; a
    // factor of 1 (the fit's first round) leaves the measured stays unrounded.
    let share_scale = match dwell_by {
        DwellFit::Share => dwell_scale,
        DwellFit::Duration => 1.0,
    };
    let stays = |d: [f64; 2]| match dwell_by {
        DwellFit::Duration if dwell_scale != 1.0 => scaled_stay(d, dwell_scale),
        _ => d,
    };
    let flows = measured
        .flows
        .iter()
        .enumerate()
        .map(|(i, f)| FlowSpec {
            label: Some(format!("flow_{i}")),
            origin: RegionSpec {
                rect: Some(f.origin),
                door: None,
            },
            destination: RegionSpec {
                rect: Some(f.destination),
                door: None,
            },
            rate_per_min: Some(r3(f.rate_per_min * rate_scale)),
            initial_count: None,
            initial_region: None,
            speed: Some(SpeedSpec {
                mean_m_s: Some(r3((f.speed_mean_m_s * speed_scale).clamp(0.4, 2.4))),
                // Within the format's limit of 1 m/s: a flow of a few tracks can spread by more
                // (three of the benchmark's too-fast eth walkers: 1.389 m/s).
                std_m_s: Some(r3(f.speed_std_m_s.min(1.0))),
            }),
            radius_m: None,
            groups: (f.group_fraction > 0.0).then(|| GroupSpec {
                fraction: r3(f.group_fraction),
                size: [2, f.group_max],
            }),
            dwell: (f.dwell_fraction > 0.0 && !f.dwell_spots.is_empty()).then(|| DwellSpec {
                fraction: r3((f.dwell_fraction * share_scale).min(1.0)),
                spots: f.dwell_spots.clone(),
                spread_m: None,
                duration_s: stays(f.dwell_s),
            }),
            pauses: (f.pause_rate_per_min > 0.0).then(|| PauseSpec {
                rate_per_min: r3(f.pause_rate_per_min),
                duration_s: f.pause_s,
            }),
            bursts: (burst_size >= BURSTS_FROM).then(|| BurstSpec {
                mean_size: r3(burst_size),
                within_s: None,
            }),
        })
        .chain(measured.visits.iter().enumerate().map(|(i, v)| {
            let square = RegionSpec {
                rect: Some(v.region),
                door: None,
            };
            FlowSpec {
                label: Some(format!("visit_{i}")),
                origin: square.clone(),
                destination: square,
                rate_per_min: Some(r3(v.rate_per_min * share_scale)),
                initial_count: None,
                initial_region: None,
                speed: None,
                radius_m: None,
                groups: (v.group_fraction > 0.0).then(|| GroupSpec {
                    fraction: r3(v.group_fraction),
                    size: [2, v.group_max],
                }),
                dwell: Some(DwellSpec {
                    fraction: 1.0,
                    spots: vec![v.place],
                    spread_m: None,
                    duration_s: stays(v.stay_s),
                }),
                pauses: None,
                bursts: None,
            }
        }))
        .collect();
    ScenarioSpec {
        // Where the file is written decides it (`cli::calibrate`).
        schema: None,
        name: name.to_string(),
        description: Some(description),
        seed,
        bounds: BoundsSpec {
            min: [v[0], v[1]],
            max: [v[2], v[3]],
        },
        // A scene of another dataset than ETH/UCY's names no benchmark scene to run beside.
        real: crate::scenario::REAL_SCENES
            .contains(&real)
            .then(|| real.to_string()),
        obstacles,
        flows,
        standing_groups: Vec::new(),
        arrival_waves: None,
        social_force: avoidance.social_force(),
        simulation: SimulationSpec {
            dt_s: None,
            warmup_s: Some(60.0),
            duration_s: Some(round_to(measured.recorded_s, 1.0).clamp(60.0, 3600.0)),
            record_step_s: None,
            stuck_after_s: None,
            position_noise_m: (measured.noise_m >= NOISE_FROM_M)
                .then(|| round_to(measured.noise_m, 0.001)),
            position_noise_spread: None,
        },
        split: Default::default(),
        protocol: Default::default(),
    }
}

/// The written scenario's description: where it came from, what was measured and fitted.
pub fn description(
    req: &CalibrateRequest<'_>,
    measured: &Measured,
    real: &Targets,
    [speed, rate, dwell, burst]: [f64; 4],
    avoidance: Avoidance,
    (wander, waves, steering, noise_spread): (
        super::wander::Drift,
        Option<crate::scenario::WaveShape>,
        Option<super::steering::Steering>,
        f64,
    ),
) -> String {
    let (stops, visits) = req.dwell_by.describe(dwell);
    let text = format!(
        "Calibrated by `{}` (crowdbench {}) from {}: {} flows from the regions where the real walkers appear to where each flow's walkers were last seen ({} of {} walkers; the rates cover the others' time in view), desired speeds the flows' median walking speeds × {speed:.3}, arrival rates × {rate:.3}, stops and pauses from the real walkers' stops ({}), {} places where {} people appeared, stood a while and vanished (visits, their {}), {}, annotation noise {:.3} m{}; the {} fitted by simulation to the real median walking speed {:.3} m/s, {:.2} people per frame{} and standing share {:.3}; avoidance: {} (of the two fitted, the one whose walking motion is closer to the real); wandering: {} (tried smooth at 6, 12, 18 and 24° and by turns at 5, 10, 15 and 20°: the drift whose walking motion is closest among those that keep the median turn per step in every neighbour band within 1° of the real one or no further off than straight walkers, written if closer than walking straight after its refit); arrival waves: {} (tried log-normal at spreads of 0.25, 0.5, 0.75 and 1 and on/off at on-shares of 0.8, 0.65, 0.5 and 0.4 when the fitted crowd's people per frame vary less than the real ones: the closest in walking motion and people per frame, written if closer than steady rates, refitted if that comes closer still).",
        req.command,
        crate::VERSION,
        req.source,
        measured.flows.len(),
        measured.walkers - measured.walkers_left_out,
        measured.walkers,
        stops,
        measured.visits.len(),
        measured.standers,
        visits,
        if burst >= BURSTS_FROM {
            format!("walkers arriving in bursts of {burst:.3} on average")
        } else {
            "walkers arriving one at a time (Poisson)".to_string()
        },
        measured.noise_m,
        if noise_spread > 0.0 {
            format!(
                ", each walker's scaled by a log-normal factor of log-spread {noise_spread} (tried at 0.25, 0.5 and 0.75: the closest in walking motion and speed, written if closer than one level for all)"
            )
        } else {
            String::new()
        },
        if req.bursts {
            "four factors (with the burst size)"
        } else {
            "three factors"
        },
        real.walking_p50_m_s,
        real.people_per_frame,
        if req.bursts {
            format!(" (variance / mean {:.2})", real.people_dispersion)
        } else {
            String::new()
        },
        real.standing_share,
        avoidance.describe(),
        wander.describe(),
        match waves {
            Some(w) => format!(
                "every flow's rate varying together, {}, correlation time {} s",
                super::waves::describe(w),
                super::waves::WAVE_TAU_S
            ),
            None => "none".to_string(),
        },
    );
    // The steering is searched only on request and only for the repulsion
    // ([`super::steering`]); every other scene keeps the description it had.
    if !req.steering || avoidance != Avoidance::Repulsion {
        return text;
    }
    let steered = match steering {
        Some(s) => s.describe(),
        None => format!(
            "Helbing–Molnár's, {}",
            super::steering::Steering::defaults().describe()
        ),
    };
    let list = |v: &[f64]| {
        let v: Vec<String> = v.iter().map(f64::to_string).collect();
        format!("{} and {}", v[..v.len() - 1].join(", "), v[v.len() - 1])
    };
    format!(
        "{text} Steering: {steered} (tried relaxation times of {} s with V0 of {} m²/s², {} seeds each: the closest in walking motion among those that keep the neighbour bands' median turns as close as the defaults do, written if closer than the defaults, refitted if that comes closer still).",
        list(&super::steering::TAUS_S),
        list(&super::steering::V0S_M2_S2),
        super::fit::SCORE_SEEDS,
    )
}

#[cfg(test)]
mod tests {
    use super::{DwellFit, scaled_stay, scenario_spec};
    use crate::calibrate::avoidance::Avoidance;
    use crate::calibrate::visits::MeasuredVisit;
    use crate::calibrate::{Measured, MeasuredFlow};

    fn measured() -> Measured {
        let flow = MeasuredFlow {
            origin: [0.0, 0.0, 1.0, 4.0],
            destination: [19.0, 0.0, 20.0, 4.0],
            tracks: 20,
            arrivals: 20,
            rate_per_min: 3.0,
            speed_mean_m_s: 1.2,
            speed_std_m_s: 0.2,
            group_fraction: 0.0,
            group_max: 1,
            dwell_fraction: 0.2,
            dwell_spots: vec![[10.0, 2.0]],
            dwell_s: [8.0, 40.0],
            pause_rate_per_min: 0.0,
            pause_s: [0.8, 0.8],
        };
        let visit = MeasuredVisit {
            place: [5.0, 3.0],
            region: [4.25, 2.25, 5.75, 3.75],
            tracks: 2,
            arrivals: 2,
            rate_per_min: 0.5,
            group_fraction: 0.0,
            group_max: 1,
            stay_s: [10.0, 20.0],
            mean_standing: 0.1,
        };
        Measured {
            view: [0.0, 0.0, 20.0, 4.0],
            recorded_s: 600.0,
            tracks: 22,
            walkers: 20,
            standers: 2,
            walkers_left_out: 0,
            flows: vec![flow],
            visits: vec![visit],
            noise_m: 0.0,
            noise_samples: 0,
        }
    }

    #[test]
    fn the_dwelling_factor_scales_the_stoppers_or_their_stays() {
        let m = measured();
        let spec = |by| {
            let factors = [1.0, 1.0, 1.5, 1.0];
            let s = scenario_spec(
                "s",
                String::new(),
                "x",
                7,
                &m,
                vec![],
                (factors, Avoidance::Repulsion, by),
            );
            let (f, v) = (&s.flows[0], &s.flows[1]);
            let (fd, vd) = (f.dwell.as_ref().unwrap(), v.dwell.as_ref().unwrap());
            (
                fd.fraction,
                fd.duration_s,
                v.rate_per_min.unwrap(),
                vd.duration_s,
            )
        };
        // Share: 1.5 times the stoppers and visitors, each for the stays seen.
        assert_eq!(
            spec(DwellFit::Share),
            (0.3, [8.0, 40.0], 0.75, [10.0, 20.0])
        );
        // Duration: the stoppers and visitors seen, each staying 1.5 times as long.
        assert_eq!(
            spec(DwellFit::Duration),
            (0.2, [12.0, 60.0], 0.5, [15.0, 30.0])
        );
    }

    #[test]
    fn a_scaled_stay_keeps_to_the_format() {
        assert_eq!(scaled_stay([8.0, 40.0], 1.753), [14.0, 70.1]);
        // Within the format's 3600 s, and min ≤ max.
        assert_eq!(scaled_stay([1000.0, 2000.0], 3.0), [3000.0, 3600.0]);
        assert_eq!(scaled_stay([2000.0, 2400.0], 3.0), [3600.0, 3600.0]);
    }
}
