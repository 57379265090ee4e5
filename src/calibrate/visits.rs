//! Standing visitors: the real scenes' standers (people whose whole track stays within
//! [`super::tracks::STANDER_RADIUS_M`] of its mean) come and go. In hotel 96 of 389 tracks are
//! standers, standing a median 4.0 s (p90 21.6 s, the longest 40 s); no real scene has anyone
//! standing through the recording. So they are written as *visits*, not as standing groups
//! (which stand from the first frame to the last and gave hotel a few 723-s tracks instead of
//! many short ones): a flow whose origin and destination are the square around the standing
//! place, every arrival dwelling there for a time drawn from the standers' durations, then
//! leaving where it stood (the simulator keeps a walker who still has a dwell to do, see
//! [`crate::sim::dwell::Behaviour::stays`]).

use serde::Serialize;

use super::regions::{cluster, rect_of};
use super::tracks::{self, Track, arrivals_of, companion_groups};
use super::{p10_p90, round_to};
use crate::geometry::Point;

/// Standers whose mean positions lie within this of each other stand at one place, m.
pub const PLACE_RADIUS_M: f64 = 1.5;
/// Side of the square a visitor appears and stands in, m: twice the dwell spot's default
/// half-side, so the square is the spot's.
pub const PLACE_SIDE_M: f64 = 1.5;
/// Shortest stay written, s: one recorded step.
pub const MIN_STAY_S: f64 = 0.4;

/// One place where people stand a while, read from the standers there.
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredVisit {
    pub place: Point,
    /// The square visitors appear in, stand in and vanish from.
    pub region: [f64; 4],
    pub tracks: usize,
    /// Arrivals (standers side by side count once).
    pub arrivals: usize,
    pub rate_per_min: f64,
    pub group_fraction: f64,
    pub group_max: u32,
    /// [p10, p90] of the standers' track durations, s.
    pub stay_s: [f64; 2],
    /// How many stand here on average (their summed time over the recording's length).
    pub mean_standing: f64,
}

/// The visits of `standers` (indices into `tracks`) over `recorded_s`, inside `view`.
pub fn visits(
    tracks: &[Track],
    standers: &[usize],
    recorded_s: f64,
    view: [f64; 4],
) -> Vec<MeasuredVisit> {
    let at: Vec<Point> = standers
        .iter()
        .map(|&i| tracks::mean(&tracks[i].points))
        .collect();
    let group_of = companion_groups(tracks, standers);
    let recorded_s = recorded_s.max(1.0);
    cluster(&at, PLACE_RADIUS_M)
        .into_iter()
        .map(|c| {
            let place = c.center.map(|x| round_to(x, 0.01));
            let a = arrivals_of(&c.members, &group_of);
            let durations: Vec<f64> = c
                .members
                .iter()
                .map(|&m| tracks[standers[m]].duration_s())
                .collect();
            MeasuredVisit {
                place,
                region: rect_of(&[place], PLACE_SIDE_M, view, 0.25).map(|x| round_to(x, 0.01)),
                tracks: c.members.len(),
                arrivals: a.arrivals,
                rate_per_min: a.arrivals as f64 / recorded_s * 60.0,
                group_fraction: a.group_fraction,
                group_max: a.group_max,
                mean_standing: durations.iter().sum::<f64>() / recorded_s,
                stay_s: p10_p90(durations, MIN_STAY_S),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stander(first_frame: i64, samples: usize, at: Point) -> Track {
        Track {
            recording: 0,
            first_frame,
            frame_step: 10,
            dt_s: 0.4,
            points: vec![at; samples],
        }
    }

    #[test]
    fn standers_become_visits_with_their_rate_stays_and_mean_count() {
        // Two places 5 m apart: three people come and stand 2, 4 and 8 s at (1, 1) one after
        // another, two stand 10 s side by side at (6, 1) (one arrival), over 100 s.
        let tracks = vec![
            stander(0, 6, [1.0, 1.0]),
            stander(100, 11, [1.1, 1.0]),
            stander(300, 21, [0.9, 1.0]),
            stander(0, 26, [6.0, 1.0]),
            stander(0, 26, [6.5, 1.0]),
        ];
        let v = visits(&tracks, &[0, 1, 2, 3, 4], 100.0, [0.0, 0.0, 10.0, 5.0]);
        assert_eq!(v.len(), 2, "{v:?}");
        let (a, b) = (&v[0], &v[1]);
        assert_eq!((a.tracks, a.arrivals, b.tracks, b.arrivals), (3, 3, 2, 1));
        assert!((a.rate_per_min - 1.8).abs() < 1e-9, "{a:?}");
        assert!((b.rate_per_min - 0.6).abs() < 1e-9, "{b:?}");
        assert!((a.mean_standing - 0.14).abs() < 1e-9, "{a:?}");
        assert!((b.mean_standing - 0.2).abs() < 1e-9, "{b:?}");
        // p10 and p90 of 2, 4 and 8 s, interpolated.
        assert!(
            (a.stay_s[0] - 2.4).abs() < 1e-9 && (a.stay_s[1] - 7.2).abs() < 1e-9,
            "{a:?}"
        );
        assert_eq!((b.group_fraction, b.group_max), (1.0, 2));
        // The square is centred on the place, 1.5 m a side, inside the view.
        assert_eq!(a.region, [0.25, 0.25, 1.75, 1.75]);
    }
}
