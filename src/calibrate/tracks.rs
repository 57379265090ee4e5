//! What a real recording's tracks say about its crowd: who stands, who walks from where to
//! where, how fast, where and how long walkers stop, who walks together, and how noisy the
//! annotated positions are.

use crate::data::Recording;
use crate::data::stats::STANDING_BELOW_M_S;
use crate::geometry::{Point, dist};

/// A track that moves less than this far from its mean position is a stander, m.
pub const STANDER_RADIUS_M: f64 = 0.75;
/// Samples at least this fast count as walking (the desired-speed samples), m/s.
pub const WALKING_ABOVE_M_S: f64 = 0.5;
/// A stop at least this long is a dwell (a drawn stay at a spot); shorter ones are pauses, s.
pub const DWELL_FROM_S: f64 = 4.0;
/// Two walkers are companions when they share at least this many samples …
pub const COMPANION_MIN_SAMPLES: usize = 5;
/// … and their mean distance over them is below this, m.
pub const COMPANION_MAX_DIST_M: f64 = 1.2;

/// One gap-free track: consecutive samples `dt_s` apart.
#[derive(Debug, Clone)]
pub struct Track {
    /// Index of the recording it comes from.
    pub recording: usize,
    pub first_frame: i64,
    pub frame_step: i64,
    pub dt_s: f64,
    pub points: Vec<Point>,
}

impl Track {
    pub fn duration_s(&self) -> f64 {
        (self.points.len().saturating_sub(1)) as f64 * self.dt_s
    }

    /// Speed between consecutive samples, m/s.
    pub fn speeds(&self) -> Vec<f64> {
        self.points
            .windows(2)
            .map(|w| dist(w[0], w[1]) / self.dt_s)
            .collect()
    }

    /// The largest distance of a sample from the track's mean position, m.
    pub fn radius_m(&self) -> f64 {
        let c = mean(&self.points);
        self.points.iter().map(|&p| dist(p, c)).fold(0.0, f64::max)
    }

    pub fn is_stander(&self) -> bool {
        self.radius_m() < STANDER_RADIUS_M
    }

    /// The frame of sample `k`.
    pub fn frame(&self, k: usize) -> i64 {
        self.first_frame + k as i64 * self.frame_step
    }
}

pub fn mean(points: &[Point]) -> Point {
    let n = points.len().max(1) as f64;
    let (x, y) = points
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p[0], y + p[1]));
    [x / n, y / n]
}

/// Every gap-free track of `recordings` (a pedestrian missing from a frame starts a new track),
/// in recording and pedestrian order; tracks of one sample are dropped.
pub fn tracks_of(recordings: &[Recording]) -> Vec<Track> {
    let mut out = Vec::new();
    for (ri, rec) in recordings.iter().enumerate() {
        for samples in rec.tracks().into_values() {
            let mut start = 0;
            for k in 1..=samples.len() {
                let gap = k == samples.len() || samples[k].0 - samples[k - 1].0 != rec.frame_step;
                if gap {
                    if k - start >= 2 {
                        out.push(Track {
                            recording: ri,
                            first_frame: samples[start].0,
                            frame_step: rec.frame_step,
                            dt_s: rec.dt_s,
                            points: samples[start..k].iter().map(|s| s.1).collect(),
                        });
                    }
                    start = k;
                }
            }
        }
    }
    out
}

/// A stop: consecutive steps below the standing speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    pub at: Point,
    pub duration_s: f64,
}

/// The stops of a walking track: maximal runs of steps slower than the standing speed
/// ([`STANDING_BELOW_M_S`], the rule of the standing share), at least two steps long.
pub fn stops_of(t: &Track) -> Vec<Stop> {
    let v = t.speeds();
    let mut out = Vec::new();
    let mut k = 0;
    while k < v.len() {
        if v[k] >= STANDING_BELOW_M_S {
            k += 1;
            continue;
        }
        let start = k;
        while k < v.len() && v[k] < STANDING_BELOW_M_S {
            k += 1;
        }
        if k - start >= 2 {
            out.push(Stop {
                at: mean(&t.points[start..=k]),
                duration_s: (k - start) as f64 * t.dt_s,
            });
        }
    }
    out
}

/// The median walking speed of a track (samples of at least [`WALKING_ABOVE_M_S`]), if it has
/// at least three.
pub fn walking_speed(t: &Track) -> Option<f64> {
    let mut v: Vec<f64> = t
        .speeds()
        .into_iter()
        .filter(|&s| s >= WALKING_ABOVE_M_S)
        .collect();
    if v.len() < 3 {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// Union-find companions among `walkers` (indices into `tracks`): pairs in the same recording
/// sharing at least [`COMPANION_MIN_SAMPLES`] frames with a mean distance under
/// [`COMPANION_MAX_DIST_M`]. Returns a group id per walker (the smallest member's position).
pub fn companion_groups(tracks: &[Track], walkers: &[usize]) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..walkers.len()).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for a in 0..walkers.len() {
        for b in a + 1..walkers.len() {
            let (ta, tb) = (&tracks[walkers[a]], &tracks[walkers[b]]);
            if ta.recording != tb.recording || ta.frame_step != tb.frame_step {
                continue;
            }
            let start = ta.first_frame.max(tb.first_frame);
            let end = ta
                .frame(ta.points.len() - 1)
                .min(tb.frame(tb.points.len() - 1));
            if end < start {
                continue;
            }
            let n = ((end - start) / ta.frame_step + 1) as usize;
            if n < COMPANION_MIN_SAMPLES {
                continue;
            }
            let ia = ((start - ta.first_frame) / ta.frame_step) as usize;
            let ib = ((start - tb.first_frame) / tb.frame_step) as usize;
            let d: f64 = (0..n)
                .map(|k| dist(ta.points[ia + k], tb.points[ib + k]))
                .sum::<f64>()
                / n as f64;
            if d < COMPANION_MAX_DIST_M {
                let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
    }
    (0..walkers.len()).map(|i| root(&mut parent, i)).collect()
}

/// How the people `members` (indices into the `group_of` of [`companion_groups`]) arrive:
/// companions count as one arrival.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrivals {
    pub arrivals: usize,
    /// Share of arrivals that are groups of two or more.
    pub group_fraction: f64,
    /// The largest group, kept within the scenario's group sizes 2–4.
    pub group_max: u32,
}

/// The [`Arrivals`] of `members`.
pub fn arrivals_of(members: &[usize], group_of: &[usize]) -> Arrivals {
    let mut sizes: std::collections::BTreeMap<usize, u32> = Default::default();
    for &m in members {
        *sizes.entry(group_of[m]).or_default() += 1;
    }
    let arrivals = sizes.len();
    Arrivals {
        arrivals,
        group_fraction: sizes.values().filter(|&&s| s >= 2).count() as f64 / arrivals.max(1) as f64,
        group_max: sizes.values().copied().max().unwrap_or(1).clamp(2, 4),
    }
}

/// Annotation noise per coordinate, m, from the second differences `a` of walking samples (both
/// steps around at least [`WALKING_ABOVE_M_S`]): white noise σ adds 6σ² to Var(a) and −4σ² to
/// the covariance of consecutive `a`, while smooth walking contributes nearly equally to both,
/// so σ² ≈ (Var(a) − Cov(aₖ, aₖ₊₁)) / 10. Returns the estimate and the samples used.
pub fn annotation_noise_m(tracks: &[Track]) -> (f64, usize) {
    let (mut var, mut cov, mut n_var, mut n_cov) = (0.0, 0.0, 0usize, 0usize);
    for t in tracks {
        let v = t.speeds();
        let p = &t.points;
        let a = |k: usize, c: usize| p[k + 1][c] - 2.0 * p[k][c] + p[k - 1][c];
        for k in 1..p.len().saturating_sub(1) {
            if v[k - 1] < WALKING_ABOVE_M_S || v[k] < WALKING_ABOVE_M_S {
                continue;
            }
            for c in 0..2 {
                var += a(k, c).powi(2);
                n_var += 1;
                if k + 2 < p.len() && v[k + 1] >= WALKING_ABOVE_M_S {
                    cov += a(k, c) * a(k + 1, c);
                    n_cov += 1;
                }
            }
        }
    }
    if n_var == 0 || n_cov == 0 {
        return (0.0, 0);
    }
    let s2 = (var / n_var as f64 - cov / n_cov as f64) / 10.0;
    (s2.max(0.0).sqrt(), n_var / 2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    fn track(points: Vec<Point>) -> Track {
        Track {
            recording: 0,
            first_frame: 0,
            frame_step: 10,
            dt_s: 0.4,
            points,
        }
    }

    #[test]
    fn a_stop_in_the_middle_of_a_walk_is_found_with_its_place_and_length() {
        let mut p: Vec<Point> = (0..10).map(|k| [k as f64 * 0.5, 0.0]).collect();
        p.extend((0..6).map(|_| [4.5, 0.0]));
        p.extend((1..10).map(|k| [4.5 + k as f64 * 0.5, 0.0]));
        let stops = stops_of(&track(p));
        assert_eq!(stops.len(), 1, "{stops:?}");
        assert!((stops[0].duration_s - 6.0 * 0.4).abs() < 1e-9, "{stops:?}");
        assert!(dist(stops[0].at, [4.5, 0.0]) < 1e-9);
    }

    #[test]
    fn the_noise_estimate_recovers_white_noise_on_a_curved_walk_and_is_zero_without() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let noise = Normal::new(0.0, 0.03).expect("normal");
        let curve = |k: usize| {
            let s = k as f64 * 0.4;
            [8.0 * (s / 12.0).sin(), 8.0 * (1.0 - (s / 12.0).cos())]
        };
        let clean: Vec<Track> = (0..40)
            .map(|_| track((0..60).map(curve).collect()))
            .collect();
        let noisy: Vec<Track> = clean
            .iter()
            .map(|t| {
                track(
                    t.points
                        .iter()
                        .map(|p| [p[0] + noise.sample(&mut rng), p[1] + noise.sample(&mut rng)])
                        .collect(),
                )
            })
            .collect();
        let (s_clean, n) = annotation_noise_m(&clean);
        assert!(n > 1000 && s_clean < 0.002, "clean {s_clean} from {n}");
        let (s_noisy, _) = annotation_noise_m(&noisy);
        assert!((s_noisy - 0.03).abs() < 0.004, "noisy {s_noisy}");
    }

    #[test]
    fn walkers_side_by_side_are_companions_and_a_passer_by_is_not() {
        let walk = |y: f64, t0: i64| Track {
            first_frame: t0,
            ..track((0..12).map(|k| [k as f64 * 0.5, y]).collect())
        };
        let tracks = vec![walk(0.0, 0), walk(0.6, 0), walk(0.0, 200), walk(5.0, 0)];
        let g = companion_groups(&tracks, &[0, 1, 2, 3]);
        assert_eq!(g[0], g[1]);
        assert_ne!(g[0], g[2]);
        assert_ne!(g[0], g[3]);
    }
}
