//! One flow's measurements: the tracks between one entry and one exit region, read into the
//! flow's rate, desired speeds, walking groups, dwells and pauses (module doc of [`super`]).

use serde::Serialize;

use super::regions::cluster;
use super::tracks::{Arrivals, DWELL_FROM_S, Stop, Track, arrivals_of, stops_of, walking_speed};
use super::{p10_p90, round_to};
use crate::data::stats::STANDING_BELOW_M_S;
use crate::geometry::Point;

/// What calibration read from one flow's tracks.
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredFlow {
    pub origin: [f64; 4],
    pub destination: [f64; 4],
    pub tracks: usize,
    /// Arrivals (a walking group counts once).
    pub arrivals: usize,
    /// Arrivals per minute, scaled for the walkers of no kept flow (see [`measure`]).
    pub rate_per_min: f64,
    pub speed_mean_m_s: f64,
    pub speed_std_m_s: f64,
    /// Share of arrivals that are groups, and the largest group.
    pub group_fraction: f64,
    pub group_max: u32,
    /// Share of tracks with a dwell, their places and [p10, p90] durations.
    pub dwell_fraction: f64,
    pub dwell_spots: Vec<Point>,
    pub dwell_s: [f64; 2],
    /// Short stops per minute of walking, and their [p10, p90] durations.
    pub pause_rate_per_min: f64,
    pub pause_s: [f64; 2],
}

/// The measurements of the flow whose walkers are `members` (indices into `walkers`), entering
/// at `origin`; its exit is where they were last seen inside `view` ([`super::exit_of`]).
pub fn measure_flow(
    tracks: &[Track],
    walkers: &[usize],
    members: &[usize],
    group_of: &[usize],
    origin: [f64; 4],
    view: [f64; 4],
    recorded_s: f64,
) -> MeasuredFlow {
    let ts: Vec<&Track> = members.iter().map(|&w| &tracks[walkers[w]]).collect();
    // Groups: members sharing a companion group id within this flow.
    let Arrivals {
        arrivals,
        group_fraction,
        group_max,
    } = arrivals_of(members, group_of);
    let speeds: Vec<f64> = ts.iter().filter_map(|t| walking_speed(t)).collect();
    let n = speeds.len().max(1) as f64;
    let mean = speeds.iter().sum::<f64>() / n;
    let std = (speeds.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n).sqrt();
    let destination = super::exit_of(&ts, mean, view);
    let stops: Vec<Vec<Stop>> = ts.iter().map(|t| stops_of(t)).collect();
    let dwells: Vec<Stop> = stops
        .iter()
        .flatten()
        .filter(|s| s.duration_s >= DWELL_FROM_S)
        .copied()
        .collect();
    let pauses: Vec<f64> = stops
        .iter()
        .flatten()
        .filter(|s| s.duration_s < DWELL_FROM_S)
        .map(|s| s.duration_s)
        .collect();
    let with_dwell = stops
        .iter()
        .filter(|s| s.iter().any(|x| x.duration_s >= DWELL_FROM_S))
        .count();
    let walking_min: f64 = ts
        .iter()
        .map(|t| {
            t.speeds()
                .iter()
                .filter(|&&v| v >= STANDING_BELOW_M_S)
                .count() as f64
                * t.dt_s
        })
        .sum::<f64>()
        / 60.0;
    let mut spots: Vec<(usize, Point)> =
        cluster(&dwells.iter().map(|s| s.at).collect::<Vec<_>>(), 1.0)
            .into_iter()
            .map(|c| (c.members.len(), c.center.map(|x| round_to(x, 0.01))))
            .collect();
    spots.sort_by_key(|s| std::cmp::Reverse(s.0));
    spots.truncate(8);
    MeasuredFlow {
        origin,
        destination,
        tracks: ts.len(),
        arrivals,
        rate_per_min: arrivals as f64 / recorded_s.max(1.0) * 60.0,
        speed_mean_m_s: mean,
        speed_std_m_s: std.max(0.05),
        group_fraction,
        group_max,
        dwell_fraction: with_dwell as f64 / ts.len().max(1) as f64,
        dwell_spots: spots.into_iter().map(|s| s.1).collect(),
        dwell_s: p10_p90(dwells.iter().map(|s| s.duration_s).collect(), DWELL_FROM_S),
        pause_rate_per_min: pauses.len() as f64 / walking_min.max(1e-9),
        pause_s: p10_p90(pauses, 0.8),
    }
}
