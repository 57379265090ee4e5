//! Field checks of the JSON formats (obstacle files and scenarios): each pushes a
//! [`Problem`] (field path, value found, what was expected) and returns the value when it is
//! good, so a validator reports every problem of a file at once.

use super::ObstacleSpec;
use crate::error::{MISSING, Problem, num};
use crate::geometry::{ObstacleKind, Point};

/// The largest coordinate an obstacle or a point may have, metres (as trajectory files).
pub const MAX_COORD_M: f64 = crate::data::ethucy::MAX_COORD_M;

/// The largest size of one obstacle (a radius, a bench's length), metres.
pub const MAX_SIZE_M: f64 = 1000.0;

/// `x` is finite.
pub fn finite(at: &str, x: f64, problems: &mut Vec<Problem>) -> bool {
    if x.is_finite() {
        true
    } else {
        problems.push(Problem::new(at, num(x), "a finite number"));
        false
    }
}

/// `x` is present, finite, > 0 and at most [`MAX_SIZE_M`].
pub fn positive(
    at: String,
    x: Option<f64>,
    what: &str,
    problems: &mut Vec<Problem>,
) -> Option<f64> {
    match x {
        None => {
            problems.push(Problem::new(at, MISSING, format!("{what} (> 0)")));
            None
        }
        Some(x) if !(x.is_finite() && x > 0.0) => {
            problems.push(Problem::new(at, num(x), format!("{what} (> 0)")));
            None
        }
        Some(x) if x > MAX_SIZE_M => {
            problems.push(Problem::new(
                at,
                num(x),
                format!("{what}, at most {} m", num(MAX_SIZE_M)),
            ));
            None
        }
        Some(x) => Some(x),
    }
}

/// A coordinate is finite and within [`MAX_COORD_M`] of the origin.
pub fn coordinate(at: &str, x: f64, problems: &mut Vec<Problem>) -> bool {
    if !finite(at, x, problems) {
        return false;
    }
    if x.abs() > MAX_COORD_M {
        problems.push(Problem::new(
            at,
            num(x),
            "a coordinate in metres, at most 100 km (1e5) from the origin",
        ));
        return false;
    }
    true
}

/// A point is present and both its coordinates are good ([`coordinate`]).
pub fn point(at: String, p: Option<[f64; 2]>, problems: &mut Vec<Problem>) -> Option<Point> {
    match p {
        None => {
            problems.push(Problem::new(at, MISSING, "a point [x, y] in metres"));
            None
        }
        Some(p) => {
            let ok = coordinate(&format!("{at}[0]"), p[0], problems)
                & coordinate(&format!("{at}[1]"), p[1], problems);
            ok.then_some(p)
        }
    }
}

/// A chain of at least `min` good points, no point repeating the one before it.
pub fn chain(
    at: String,
    pts: Option<&Vec<[f64; 2]>>,
    min: usize,
    what: &str,
    problems: &mut Vec<Problem>,
) -> Option<Vec<Point>> {
    let Some(pts) = pts else {
        problems.push(Problem::new(at, MISSING, what.to_string()));
        return None;
    };
    if pts.len() < min {
        problems.push(Problem::new(
            at,
            format!(
                "{} point{}",
                pts.len(),
                if pts.len() == 1 { "" } else { "s" }
            ),
            what.to_string(),
        ));
        return None;
    }
    let mut ok = true;
    for (i, p) in pts.iter().enumerate() {
        ok &= coordinate(&format!("{at}[{i}][0]"), p[0], problems);
        ok &= coordinate(&format!("{at}[{i}][1]"), p[1], problems);
    }
    for (i, w) in pts.windows(2).enumerate() {
        if w[0] == w[1] {
            problems.push(Problem::new(
                format!("{at}[{}]", i + 1),
                format!("[{}, {}]", num(w[1][0]), num(w[1][1])),
                "a point different from the one before it",
            ));
            ok = false;
        }
    }
    ok.then(|| pts.clone())
}

/// A field that `kind` does not take is there.
pub fn forbid(
    at: &str,
    name: &str,
    present: bool,
    kind: ObstacleKind,
    problems: &mut Vec<Problem>,
) {
    if present {
        problems.push(Problem::new(
            format!("{at}.{name}"),
            "a value",
            format!("no `{name}` for kind {}", kind.name()),
        ));
    }
}

/// Chain-shaped kinds (walls, polygons, shop entrances) take no centre, radius or size.
pub fn forbid_disc_and_bench_fields(at: &str, s: &ObstacleSpec, problems: &mut Vec<Problem>) {
    forbid(at, "center", s.center.is_some(), s.kind, problems);
    forbid(at, "radius_m", s.radius_m.is_some(), s.kind, problems);
    forbid(at, "size_m", s.size_m.is_some(), s.kind, problems);
}
