//! Where people appear, vanish and stop: points grouped into regions.
//!
//! Leader clustering (a point joins the first cluster whose centre is within the radius, else
//! founds one), then a few k-means rounds to move the centres to their members; deterministic
//! for a given point order. We chose it over DBSCAN or a mixture fit because the radius is a
//! length a user can read (people appearing within ~2 m of each other enter at the same place)
//! and the result needs no tuning of a cluster count.

use super::tracks::mean;
use crate::geometry::{Point, dist};

/// A cluster: its centre and the indices of its members (into the clustered points).
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    pub center: Point,
    pub members: Vec<usize>,
}

/// Clusters `points` with leader radius `radius_m` and five k-means rounds.
pub fn cluster(points: &[Point], radius_m: f64) -> Vec<Cluster> {
    let mut centers: Vec<Point> = Vec::new();
    for &p in points {
        if !centers.iter().any(|&c| dist(c, p) <= radius_m) {
            centers.push(p);
        }
    }
    let mut assign = vec![0usize; points.len()];
    for _ in 0..5 {
        for (i, &p) in points.iter().enumerate() {
            assign[i] = nearest(&centers, p);
        }
        for (ci, c) in centers.iter_mut().enumerate() {
            let members: Vec<Point> = points
                .iter()
                .zip(&assign)
                .filter(|&(_, &a)| a == ci)
                .map(|(&p, _)| p)
                .collect();
            if !members.is_empty() {
                *c = mean(&members);
            }
        }
    }
    let mut out: Vec<Cluster> = centers
        .iter()
        .map(|&center| Cluster {
            center,
            members: Vec::new(),
        })
        .collect();
    for (i, &p) in points.iter().enumerate() {
        out[nearest(&centers, p)].members.push(i);
    }
    out.retain(|c| !c.members.is_empty());
    out
}

/// Index of the centre nearest to `p` (the first on ties).
pub fn nearest(centers: &[Point], p: Point) -> usize {
    let mut best = (0, f64::INFINITY);
    for (i, &c) in centers.iter().enumerate() {
        let d = dist(c, p);
        if d < best.1 {
            best = (i, d);
        }
    }
    best.0
}

/// The rectangle `[min_x, min_y, max_x, max_y]` holding the middle 80 % of `points` on each axis,
/// grown to at least `min_side_m` per side around its centre and clipped to `inside` (shrunk by
/// `margin_m`).
pub fn rect_of(points: &[Point], min_side_m: f64, inside: [f64; 4], margin_m: f64) -> [f64; 4] {
    let axis = |c: usize| {
        let v = sorted_axis(points, c);
        let (mut lo, mut hi) = (nearest_rank(&v, 0.1), nearest_rank(&v, 0.9));
        if hi - lo < min_side_m {
            let m = 0.5 * (lo + hi);
            lo = m - 0.5 * min_side_m;
            hi = m + 0.5 * min_side_m;
        }
        let (a, b) = (inside[c] + margin_m, inside[c + 2] - margin_m);
        // Keep the side's length when clipping pushes it off an edge.
        let len = (hi - lo).min(b - a);
        if lo < a {
            (a, a + len)
        } else if hi > b {
            (b - len, b)
        } else {
            (lo, hi)
        }
    };
    let (x0, x1) = axis(0);
    let (y0, y1) = axis(1);
    [x0, y0, x1, y1]
}

/// Coordinate `c` of `points`, sorted.
fn sorted_axis(points: &[Point], c: usize) -> Vec<f64> {
    let mut v: Vec<f64> = points.iter().map(|p| p[c]).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The value of `sorted` (not empty) at share `f`, nearest rank (an even count's median is the
/// upper middle value).
fn nearest_rank(sorted: &[f64], f: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * f).round() as usize]
}

/// A flow's exit: the middle 80 % of its walkers' last points across the way they arrive, and
/// along it from where they were last seen (the median, plus `lead_m`) to the far side of those
/// points (at least [`EXIT_MIN_DEPTH_M`] deep), clipped to `inside` shrunk by `margin_m`.
///
/// A walker vanishes on the step it enters its destination. The entry/exit region shared by
/// every flow (`rect_of` over all the cluster's end points) put that step at the region's near
/// side, so synthetic tracks ended about 1 m before the real ones did (zara2 start-to-end
/// displacement p50 14.1 m against 15.1 m, W1/σ 0.41). Starting the exit at the median last
/// point, plus half a recording step's walk (`lead_m`: the last recorded sample is on average
/// that far before the crossing), ends them where the real ones end.
pub fn exit_rect(
    last: &[Point],
    approach: Point,
    lead_m: f64,
    inside: [f64; 4],
    margin_m: f64,
) -> [f64; 4] {
    let mut r = rect_of(last, super::REGION_MIN_SIDE_M, inside, margin_m);
    if last.is_empty() || (approach[0] == 0.0 && approach[1] == 0.0) {
        return r;
    }
    let c = if approach[0].abs() >= approach[1].abs() {
        0
    } else {
        1
    };
    let v = sorted_axis(last, c);
    let q = |f: f64| nearest_rank(&v, f);
    let (a, b) = (inside[c] + margin_m, inside[c + 2] - margin_m);
    let (lo, hi) = if approach[c] > 0.0 {
        let lo = q(0.5) + lead_m;
        let hi = q(0.9).max(lo + EXIT_MIN_DEPTH_M).min(b);
        (lo.min(hi - EXIT_MIN_DEPTH_M), hi)
    } else {
        let hi = q(0.5) - lead_m;
        let lo = q(0.1).min(hi - EXIT_MIN_DEPTH_M).max(a);
        (lo, hi.max(lo + EXIT_MIN_DEPTH_M))
    };
    r[c] = lo.max(a);
    r[c + 2] = hi.min(b);
    r
}

/// Least depth of an exit along the way its walkers arrive, m: a walker moves about 7 cm per
/// simulation step, so it cannot step over it.
pub const EXIT_MIN_DEPTH_M: f64 = 0.5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_separate_entrances_make_two_clusters_with_their_members() {
        let mut pts: Vec<Point> = (0..10).map(|k| [0.1 * k as f64, 0.0]).collect();
        pts.extend((0..5).map(|k| [10.0, 0.1 * k as f64]));
        let c = cluster(&pts, 2.0);
        assert_eq!(c.len(), 2, "{c:?}");
        assert_eq!(c[0].members.len(), 10);
        assert_eq!(c[1].members.len(), 5);
        assert!(dist(c[1].center, [10.0, 0.2]) < 1e-9);
    }

    #[test]
    fn a_region_is_at_least_its_minimum_side_and_stays_inside_the_bounds() {
        let pts = vec![[0.0, 5.0], [0.1, 5.0], [0.05, 5.1]];
        let r = rect_of(&pts, 1.0, [0.0, 0.0, 10.0, 10.0], 0.2);
        assert!((r[2] - r[0] - 1.0).abs() < 1e-9, "{r:?}");
        assert!((r[3] - r[1] - 1.0).abs() < 1e-9, "{r:?}");
        assert!(r[0] >= 0.2 - 1e-12, "{r:?}");
    }

    #[test]
    fn an_exit_starts_at_the_median_last_point_on_the_way_in() {
        // Walkers arriving eastwards, last seen at x 8.0–9.8 (the middle one of ten: 9.0).
        let last: Vec<Point> = (0..10)
            .map(|k| [8.0 + 0.2 * k as f64, 5.0 + 0.1 * k as f64])
            .collect();
        let view = [0.0, 0.0, 10.0, 10.0];
        let r = exit_rect(&last, [1.0, 0.1], 0.25, view, 0.25);
        assert!((r[0] - (9.0 + 0.25)).abs() < 1e-9, "{r:?}");
        assert!(
            r[2] <= 9.75 + 1e-12 && r[2] - r[0] >= EXIT_MIN_DEPTH_M - 1e-9,
            "{r:?}"
        );
        // Across the way in: the middle 80 %, as the shared region.
        let shared = rect_of(&last, 1.0, view, 0.25);
        assert_eq!((r[1], r[3]), (shared[1], shared[3]));
        // Westwards: last seen at x 0.2–2.0; the upper middle one of ten (1.2) starts it, the
        // 10 % point (0.4) ends it. (With an even count the quantile takes the upper middle
        // value, so the two directions differ by half the gap between the middle two.)
        let west: Vec<Point> = last.iter().map(|p| [10.0 - p[0], p[1]]).collect();
        let w = exit_rect(&west, [-1.0, 0.0], 0.25, view, 0.25);
        assert!((w[2] - (1.2 - 0.25)).abs() < 1e-9, "{w:?}");
        assert!((w[0] - 0.4).abs() < 1e-9, "{w:?}");
        // Away from the view's edge the far side is the 90 % point of the last positions.
        let inner: Vec<Point> = (0..11).map(|k| [4.0 + 0.2 * k as f64, 5.0]).collect();
        let i = exit_rect(&inner, [1.0, 0.0], 0.1, view, 0.25);
        assert!(
            (i[0] - 5.1).abs() < 1e-9 && (i[2] - 5.8).abs() < 1e-9,
            "{i:?}"
        );
        // No way in to go by: the shared rule's rectangle.
        assert_eq!(
            exit_rect(&inner, [0.0, 0.0], 0.1, view, 0.25),
            rect_of(&inner, 1.0, view, 0.25)
        );
        assert!(
            w[0] >= 0.25 - 1e-12 && w[2] - w[0] >= EXIT_MIN_DEPTH_M - 1e-9,
            "{w:?}"
        );
    }
}
