//! Crowd statistics of recordings (stage: `Recording[]` → [`CrowdStats`]), and the distance
//! between two sets of them ([`compare`]).
//!
//! Real and synthetic recordings are measured by the same rules, each a distribution of samples
//! with its unit and rule written beside it ([`Stat`]): walking speed, standing share,
//! acceleration, turning rate (overall and by nearest-neighbour distance band), straightness over
//! 8 s, nearest-neighbour distance, people per frame, track duration, start-to-end displacement
//! and clearance to obstacles. Every statistic keeps its sorted samples in memory, so two sets
//! can be compared by the exact Wasserstein-1 distance of their empirical distributions
//! ([`wasserstein1`]) and drawn as histograms over any bins ([`Stat::histogram`]).
//!
//! Time enters only through each recording's `dt_s` and `frame_step`: consecutive samples of a
//! pedestrian are `frame_step` frames and `dt_s` seconds apart.

mod distribution;
mod input;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use distribution::{
    Histogram, Stat, StatDistance, Summary, compare, quantile_sorted, wasserstein1,
};
pub use input::{StatsInput, StatsPart, is_synthetic, load_stats_input};

use super::dataset::recording_of;
use super::recording::{Recording, Row};
use crate::geometry::{Point, dist};

/// Below this speed a sample counts as standing, m/s.
pub const STANDING_BELOW_M_S: f64 = 0.1;
/// A turn is measured only where both steps around it are at least this fast, m/s (a walker,
/// not someone shuffling on the spot, whose step direction is annotation noise).
pub const TURN_MIN_SPEED_M_S: f64 = 0.5;
/// Length of the sub-tracks whose straightness is measured, s.
pub const STRAIGHTNESS_WINDOW_S: f64 = 8.0;
/// Sub-tracks shorter than this path length are left out of the straightness (someone standing
/// for most of the 8 s has no meaningful direction), m.
pub const STRAIGHTNESS_MIN_PATH_M: f64 = 2.0;
/// Upper edges of the nearest-neighbour bands of the turning rate, m (the last band is open).
pub const NN_BANDS_M: [f64; 4] = [0.5, 0.75, 1.0, 2.0];

/// One recording that went into a [`CrowdStats`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingUsed {
    pub name: String,
    pub dt_s: f64,
    pub frame_step: i64,
    pub rows: usize,
    pub pedestrians: usize,
    pub obstacles: usize,
}

/// The crowd statistics of a set of recordings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrowdStats {
    pub recordings: Vec<RecordingUsed>,
    /// In a fixed order (see [`crowd_stats`]).
    pub stats: Vec<Stat>,
}

impl CrowdStats {
    /// The statistic called `name`.
    pub fn get(&self, name: &str) -> Option<&Stat> {
        self.stats.iter().find(|s| s.name == name)
    }
}

/// The key of the turning-rate band `k` (0-based) of [`NN_BANDS_M`] (`turn_deg_nn_lt_0.5`,
/// `turn_deg_nn_0.5_0.75`, …, `turn_deg_nn_gt_2`).
pub fn nn_band_name(k: usize) -> String {
    match k {
        0 => format!("turn_deg_nn_lt_{}", NN_BANDS_M[0]),
        k if k >= NN_BANDS_M.len() => {
            format!("turn_deg_nn_gt_{}", NN_BANDS_M[NN_BANDS_M.len() - 1])
        }
        k => format!("turn_deg_nn_{}_{}", NN_BANDS_M[k - 1], NN_BANDS_M[k]),
    }
}

fn nn_band(d: f64) -> usize {
    NN_BANDS_M.partition_point(|&e| e <= d)
}

/// Samples gathered from the recordings, one vector per statistic.
#[derive(Default)]
struct Samples {
    speed: Vec<f64>,
    accel: Vec<f64>,
    turn: Vec<f64>,
    turn_band: [Vec<f64>; NN_BANDS_M.len() + 1],
    straight: Vec<f64>,
    nn: Vec<f64>,
    per_frame: Vec<f64>,
    duration: Vec<f64>,
    displacement: Vec<f64>,
    clearance: Vec<f64>,
}

/// Nearest-neighbour distance of every row (same frame), `INFINITY` for someone alone.
fn nearest_neighbours(rec: &Recording) -> BTreeMap<(i64, i64), f64> {
    let mut out = BTreeMap::new();
    for (frame, range) in rec.frame_ranges() {
        let rows = &rec.rows[range];
        for a in rows {
            let d = rows
                .iter()
                .filter(|b| b.ped != a.ped)
                .map(|b| dist([a.x, a.y], [b.x, b.y]))
                .fold(f64::INFINITY, f64::min);
            out.insert((frame, a.ped), d);
        }
    }
    out
}

/// People per frame over every frame of the recording's span on its frame step (frames with
/// nobody in view count 0). Every annotated frame counts with its people, and a gap between two
/// annotated frames adds one empty frame per whole frame step missing; so a recording whose
/// frames change phase after a gap (the true-rate ETH file: frames ≡ 0, 3 and 5 mod 6 in
/// different stretches) is counted whole, not only the frames on the first frame's grid.
fn people_per_frame(rec: &Recording, out: &mut Vec<f64>) {
    let step = rec.frame_step.max(1);
    let mut prev: Option<i64> = None;
    for (f, r) in rec.frame_ranges() {
        if let Some(p) = prev {
            for _ in 1..(f - p) / step {
                out.push(0.0);
            }
        }
        out.push(r.len() as f64);
        prev = Some(f);
    }
}

/// The angle between two step vectors, degrees in [0, 180].
pub fn turn_angle_deg(d1: Point, d2: Point) -> f64 {
    let cross = d1[0] * d2[1] - d1[1] * d2[0];
    let dot = d1[0] * d2[0] + d1[1] * d2[1];
    cross.abs().atan2(dot).to_degrees()
}

fn track_samples(
    rec: &Recording,
    ped: i64,
    track: &[(i64, Point)],
    nn: &BTreeMap<(i64, i64), f64>,
    s: &mut Samples,
) {
    let dt = rec.dt_s;
    let step = rec.frame_step;
    let (Some(first), Some(last)) = (track.first(), track.last()) else {
        return;
    };
    s.duration
        .push((last.0 - first.0) as f64 / step as f64 * dt);
    s.displacement.push(dist(first.1, last.1));
    // Runs of consecutive samples (a track with a gap is measured piece by piece).
    let mut runs: Vec<&[(i64, Point)]> = Vec::new();
    let mut start = 0;
    for k in 1..=track.len() {
        if k == track.len() || track[k].0 - track[k - 1].0 != step {
            runs.push(&track[start..k]);
            start = k;
        }
    }
    let win = (STRAIGHTNESS_WINDOW_S / dt).round().max(1.0) as usize;
    for run in runs {
        let d: Vec<Point> = run
            .windows(2)
            .map(|w| [w[1].1[0] - w[0].1[0], w[1].1[1] - w[0].1[1]])
            .collect();
        let len: Vec<f64> = d
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt())
            .collect();
        s.speed.extend(len.iter().map(|l| l / dt));
        for k in 1..d.len() {
            let dv = [d[k][0] - d[k - 1][0], d[k][1] - d[k - 1][1]];
            s.accel
                .push((dv[0] * dv[0] + dv[1] * dv[1]).sqrt() / (dt * dt));
            if len[k - 1] / dt >= TURN_MIN_SPEED_M_S && len[k] / dt >= TURN_MIN_SPEED_M_S {
                let a = turn_angle_deg(d[k - 1], d[k]);
                s.turn.push(a);
                let near = nn.get(&(run[k].0, ped)).copied().unwrap_or(f64::INFINITY);
                s.turn_band[nn_band(near)].push(a);
            }
        }
        // Straightness of every `win`-step sub-track (stride one step).
        if d.len() >= win {
            let mut path: f64 = len[..win].iter().sum();
            for k in 0..=d.len() - win {
                if k > 0 {
                    path += len[k + win - 1] - len[k - 1];
                }
                if path >= STRAIGHTNESS_MIN_PATH_M {
                    s.straight.push(dist(run[k].1, run[k + win].1) / path);
                }
            }
        }
    }
}

/// The crowd statistics of `recs` (real or synthetic; each recording's own `dt_s`,
/// `frame_step` and obstacles). The statistics, in this order:
///
/// - `speed_m_s`: |p(t+1) − p(t)| / dt over consecutive samples of a pedestrian, m/s;
/// - `standing`: 1 for a speed sample below [`STANDING_BELOW_M_S`], else 0 (its mean is the
///   standing share);
/// - `accel_m_s2`: |d(t+1) − d(t)| / dt² over consecutive steps d, m/s²;
/// - `turn_deg`: the angle between consecutive steps where both are at least
///   [`TURN_MIN_SPEED_M_S`], degrees per step; and `turn_deg_nn_*`: the same split by the
///   walker's nearest-neighbour distance at the middle sample ([`NN_BANDS_M`]; alone counts as
///   the last band);
/// - `straightness_8s`: displacement / path length of every 8 s sub-track (stride one step)
///   whose path is at least [`STRAIGHTNESS_MIN_PATH_M`];
/// - `nn_dist_m`: distance to the nearest other pedestrian in the same frame, for every row
///   with someone else in its frame, m;
/// - `people_per_frame`: people in each frame of the recording's span (empty frames count 0);
/// - `duration_s`: (last − first frame) of each track, s;
/// - `displacement_m`: |last − first position| of each track, m;
/// - `clearance_m`: distance from every position to the nearest obstacle shape (parry2d; 0
///   inside a solid one), m; empty without obstacles.
pub fn crowd_stats(recs: &[Recording]) -> CrowdStats {
    let mut s = Samples::default();
    for rec in recs {
        let nn = nearest_neighbours(rec);
        s.nn.extend(nn.values().copied().filter(|d| d.is_finite()));
        people_per_frame(rec, &mut s.per_frame);
        for (ped, track) in rec.tracks() {
            track_samples(rec, ped, &track, &nn, &mut s);
        }
        if !rec.obstacles.is_empty() {
            s.clearance.extend(rec.rows.iter().map(|r| {
                rec.obstacles
                    .iter()
                    .map(|o| o.distance([r.x, r.y]))
                    .fold(f64::INFINITY, f64::min)
            }));
        }
    }
    let standing: Vec<f64> = s
        .speed
        .iter()
        .map(|&v| if v < STANDING_BELOW_M_S { 1.0 } else { 0.0 })
        .collect();
    let turn_rule = |band: &str| {
        format!(
            "angle between consecutive steps of a pedestrian, both at least {TURN_MIN_SPEED_M_S} m/s{band}, degrees per step"
        )
    };
    let mut stats = vec![
        Stat::new(
            "speed_m_s",
            "m/s",
            "|p(t+1) - p(t)| / dt over consecutive samples of a pedestrian".into(),
            s.speed,
        ),
        Stat::new(
            "standing",
            "share",
            format!(
                "1 for a speed sample below {STANDING_BELOW_M_S} m/s, else 0; the mean is the standing share"
            ),
            standing,
        ),
        Stat::new(
            "accel_m_s2",
            "m/s²",
            "|d(t+1) - d(t)| / dt² over consecutive steps d of a pedestrian".into(),
            s.accel,
        ),
        Stat::new("turn_deg", "deg/step", turn_rule(""), s.turn),
    ];
    for (k, band) in s.turn_band.into_iter().enumerate() {
        let text = match k {
            0 => format!(", nearest neighbour closer than {} m", NN_BANDS_M[0]),
            k if k == NN_BANDS_M.len() => format!(
                ", nearest neighbour {} m or farther (or alone)",
                NN_BANDS_M[k - 1]
            ),
            k => format!(
                ", nearest neighbour {}–{} m",
                NN_BANDS_M[k - 1],
                NN_BANDS_M[k]
            ),
        };
        stats.push(Stat::new(
            &nn_band_name(k),
            "deg/step",
            turn_rule(&text),
            band,
        ));
    }
    stats.extend([
        Stat::new(
            "straightness_8s",
            "ratio",
            format!(
                "displacement / path length of every {STRAIGHTNESS_WINDOW_S} s sub-track (stride one step) with a path of at least {STRAIGHTNESS_MIN_PATH_M} m"
            ),
            s.straight,
        ),
        Stat::new(
            "nn_dist_m",
            "m",
            "distance to the nearest other pedestrian in the same frame (rows not alone in their frame)".into(),
            s.nn,
        ),
        Stat::new(
            "people_per_frame",
            "people",
            "people in each frame of the recording's span on its frame step (empty frames count 0)".into(),
            s.per_frame,
        ),
        Stat::new(
            "duration_s",
            "s",
            "(last frame - first frame) of each track, in seconds".into(),
            s.duration,
        ),
        Stat::new(
            "displacement_m",
            "m",
            "|last position - first position| of each track".into(),
            s.displacement,
        ),
        Stat::new(
            "clearance_m",
            "m",
            "distance from each position to the nearest obstacle shape (parry2d; 0 inside a solid obstacle)".into(),
            s.clearance,
        ),
    ]);
    CrowdStats {
        recordings: recs
            .iter()
            .map(|r| RecordingUsed {
                name: r.name.clone(),
                dt_s: r.dt_s,
                frame_step: r.frame_step,
                rows: r.rows.len(),
                pedestrians: r.num_peds(),
                obstacles: r.obstacles.len(),
            })
            .collect(),
        stats,
    }
}

/// Joins the parts of each recording (`hotel_like_train`, `hotel_like_val`, `hotel_like` →
/// `hotel_like`; split files cut one recording by frame) back into one, so that tracks cut at a
/// part boundary count as one track. Recordings keep the order of their first part.
pub fn join_parts(recs: Vec<Recording>) -> Vec<Recording> {
    let mut out: Vec<Recording> = Vec::new();
    for rec in recs {
        let base = recording_of(&rec.name).to_string();
        match out.iter_mut().find(|r| r.name == base) {
            Some(r) => {
                let mut rows: Vec<Row> = std::mem::take(&mut r.rows);
                rows.extend(rec.rows);
                rows.sort_by_key(|x| (x.frame, x.ped));
                rows.dedup_by_key(|x| (x.frame, x.ped));
                r.rows = rows;
                r.provenance.lines += rec.provenance.lines;
            }
            None => {
                let mut rec = rec;
                rec.name = base;
                out.push(rec);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(rows: Vec<Row>, dt: f64) -> Recording {
        Recording::new("t".into(), 10, dt, rows)
    }

    fn row(frame: i64, ped: i64, x: f64, y: f64) -> Row {
        Row { frame, ped, x, y }
    }

    #[test]
    fn straight_constant_speed_track() {
        // One walker, 0.5 m per 0.4 s step along x for 30 steps: speed 1.25 m/s everywhere,
        // acceleration 0, turning 0, straightness 1; duration 12 s, displacement 15 m.
        let rows = (0..=30)
            .map(|k| row(10 * k, 1, 0.5 * k as f64, 2.0))
            .collect();
        let st = crowd_stats(&[rec(rows, 0.4)]);
        let s = st.get("speed_m_s").unwrap();
        assert_eq!(s.summary.n, 30);
        assert!(s.sorted.iter().all(|v| (v - 1.25).abs() < 1e-12));
        assert_eq!(st.get("standing").unwrap().summary.mean, Some(0.0));
        assert!(
            st.get("accel_m_s2")
                .unwrap()
                .sorted
                .iter()
                .all(|a| a.abs() < 1e-9)
        );
        let t = st.get("turn_deg").unwrap();
        assert_eq!(t.summary.n, 29);
        assert!(t.sorted.iter().all(|a| a.abs() < 1e-9));
        // Alone: every turn falls in the last band.
        assert_eq!(st.get(&nn_band_name(4)).unwrap().summary.n, 29);
        let sr = st.get("straightness_8s").unwrap();
        assert_eq!(sr.summary.n, 30 - 20 + 1);
        assert!(sr.sorted.iter().all(|x| (x - 1.0).abs() < 1e-12));
        assert_eq!(st.get("duration_s").unwrap().sorted, vec![12.0]);
        assert!((st.get("displacement_m").unwrap().sorted[0] - 15.0).abs() < 1e-12);
        assert_eq!(st.get("nn_dist_m").unwrap().summary.n, 0);
        assert_eq!(st.get("people_per_frame").unwrap().summary.mean, Some(1.0));
        assert_eq!(st.get("clearance_m").unwrap().summary.n, 0);
    }

    #[test]
    fn right_angle_turn_and_standing() {
        // Ped 1: two steps east then two north, 0.4 m each (1 m/s): turns 0°, 90°, 0°.
        // Ped 2 stands 1.5 m away for the same five frames: 4 standing samples of 8.
        let p1 = [[0.0, 0.0], [0.4, 0.0], [0.8, 0.0], [0.8, 0.4], [0.8, 0.8]];
        let mut rows = Vec::new();
        for (k, p) in p1.iter().enumerate() {
            rows.push(row(10 * k as i64, 1, p[0], p[1]));
            rows.push(row(10 * k as i64, 2, 0.8, 2.3));
        }
        let st = crowd_stats(&[rec(rows, 0.4)]);
        let t = &st.get("turn_deg").unwrap().sorted;
        assert_eq!(t.len(), 3);
        assert!((t[2] - 90.0).abs() < 1e-9 && t[0].abs() < 1e-9);
        assert_eq!(st.get("standing").unwrap().summary.mean, Some(0.5));
        // The 90° turn at (0.8, 0): neighbour 2.3 m away → the > 2 m band; the others at
        // (0.4, 0) (√(0.16 + 5.29) = 2.33 m) and (0.8, 0.4) (1.9 m → 1–2 m band).
        assert_eq!(st.get(&nn_band_name(3)).unwrap().summary.n, 1);
        assert_eq!(st.get(&nn_band_name(4)).unwrap().summary.n, 2);
        // Acceleration at the corner: |(0, 0.4) − (0.4, 0)| / 0.16 = 0.5657 / 0.16 = 3.5355.
        let a = st.get("accel_m_s2").unwrap();
        assert!((a.summary.max.unwrap() - 0.4 * 2f64.sqrt() / 0.16).abs() < 1e-9);
        assert_eq!(st.get("people_per_frame").unwrap().summary.mean, Some(2.0));
        let nn = st.get("nn_dist_m").unwrap();
        assert_eq!(nn.summary.n, 10);
        assert!((nn.summary.min.unwrap() - 1.5).abs() < 1e-9);
    }

    #[test]
    fn empty_frames_count_zero_people() {
        // Frames 0 and 30 hold one person each; 10 and 20 nobody: mean 0.5 people per frame.
        let rows = vec![row(0, 1, 0.0, 0.0), row(30, 2, 1.0, 0.0)];
        let st = crowd_stats(&[rec(rows, 0.4)]);
        let p = st.get("people_per_frame").unwrap();
        assert_eq!(p.sorted, vec![0.0, 0.0, 1.0, 1.0]);
    }

    #[test]
    fn frames_that_change_phase_after_a_gap_are_all_counted() {
        // Frames 0, 10, then (after a gap of 3 steps) 43, 53: two people each; the gap holds
        // two empty frames (20, 30 on the old grid). Counting only the grid of frame 0 would
        // see 43 and 53 as empty.
        let rows: Vec<_> = [0, 10, 43, 53]
            .iter()
            .flat_map(|&f| [row(f, 1, 0.0, 0.0), row(f, 2, 5.0, 0.0)])
            .collect();
        let st = crowd_stats(&[rec(rows, 0.4)]);
        let p = st.get("people_per_frame").unwrap();
        assert_eq!(p.sorted, vec![0.0, 0.0, 2.0, 2.0, 2.0, 2.0]);
    }

    #[test]
    fn compare_gives_w1_over_real_sigma() {
        // Real speeds {1, 3} (σ 1), other {2, 4}: W1 = 1, ratio 1.
        let mk = |v: &[f64]| {
            let rows = v
                .iter()
                .enumerate()
                .flat_map(|(p, &s)| {
                    [
                        row(0, p as i64, 0.0, 10.0 * p as f64),
                        row(10, p as i64, 0.4 * s, 10.0 * p as f64),
                    ]
                })
                .collect();
            crowd_stats(&[rec(rows, 0.4)])
        };
        let d = compare(&mk(&[1.0, 3.0]), &mk(&[2.0, 4.0]));
        let sp = d.iter().find(|x| x.name == "speed_m_s").unwrap();
        assert!((sp.w1.unwrap() - 1.0).abs() < 1e-9);
        assert!((sp.w1_over_sigma.unwrap() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn join_parts_makes_one_track_of_a_cut_one() {
        let mut a = rec(vec![row(0, 1, 0.0, 0.0), row(10, 1, 0.5, 0.0)], 0.4);
        a.name = "s_train".into();
        let mut b = rec(vec![row(20, 1, 1.0, 0.0)], 0.4);
        b.name = "s".into();
        let joined = join_parts(vec![a, b]);
        assert_eq!(joined.len(), 1);
        assert_eq!(joined[0].name, "s");
        let st = crowd_stats(&joined);
        assert_eq!(st.get("duration_s").unwrap().sorted, vec![0.8]);
    }
}
