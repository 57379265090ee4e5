//! Arc-length helpers of wall lines (where a door sits, the walls either side of it), and the
//! simple-polygon test of building and car outlines.

use crate::geometry::Point;

/// Length of the segment `a`–`b`.
pub fn seg_len(a: Point, b: Point) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
}

/// The point at arc length `s` along `pts` and the unit tangent there (clamped to the ends).
pub fn at_arc(pts: &[Point], s: f64) -> (Point, Point) {
    let mut acc = 0.0;
    let n = pts.len() - 1;
    for (i, w) in pts.windows(2).enumerate() {
        let l = seg_len(w[0], w[1]);
        if s <= acc + l || i + 1 == n {
            let t = ((s - acc) / l).clamp(0.0, 1.0);
            let p = [
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ];
            return (p, [(w[1][0] - w[0][0]) / l, (w[1][1] - w[0][1]) / l]);
        }
        acc += l;
    }
    (pts[0], [1.0, 0.0])
}

/// The part of `pts` between arc lengths `s0` and `s1` (0 ≤ s0 < s1 ≤ length).
pub fn sub_chain(pts: &[Point], s0: f64, s1: f64) -> Vec<Point> {
    let mut out = vec![at_arc(pts, s0).0];
    let mut acc = 0.0;
    for w in pts.windows(2) {
        acc += seg_len(w[0], w[1]);
        if acc > s0 && acc < s1 {
            out.push(w[1]);
        }
    }
    out.push(at_arc(pts, s1).0);
    out.dedup();
    out
}

fn cross(o: Point, a: Point, b: Point) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Whether segments `a`–`b` and `c`–`d` intersect (touching counts).
fn segments_meet(a: Point, b: Point, c: Point, d: Point) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    let on = |p: Point, q: Point, r: Point| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// The first pair of edges `(i, j)` of the closed polygon `pts` that are not neighbours and
/// meet (edge `i` runs from vertex `i` to `i + 1`); `None` for a simple polygon. O(n²): outlines
/// are drawn by hand and have few vertices.
pub fn crossing_edges(pts: &[Point]) -> Option<(usize, usize)> {
    let n = pts.len();
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue; // the closing edge is the first edge's neighbour
            }
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let (c, d) = (pts[j], pts[(j + 1) % n]);
            if segments_meet(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}
