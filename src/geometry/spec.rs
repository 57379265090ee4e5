//! The JSON obstacle format, shared by the real scenes (`datasets/eth_ucy/obstacles/*.json`),
//! synthetic datasets and scenario files.
//!
//! ```json
//! {"description": "hotel, world frame of biwi_hotel.txt (metres)",
//!  "obstacles": [
//!    {"kind": "lamp_post", "label": "lamp", "center": [-0.82, -1.76], "radius_m": 0.15},
//!    {"kind": "tree", "center": [-0.86, 1.92], "radius_m": 0.2},
//!    {"kind": "bench", "center": [-0.99, -8.9], "size_m": [2.3, 0.6], "angle_deg": 92.0},
//!    {"kind": "wall", "points": [[0, 0], [10, 0]]},
//!    {"kind": "building", "points": [[0, 8], [9, 8], [9, 13], [0, 13]]},
//!    {"kind": "car", "points": [[1, 0], [6, 0], [6, 2], [1, 2]]},
//!    {"kind": "shop_entrance", "points": [[0, 8], [9, 8]], "door_at_m": 4.0, "door_width_m": 1.5}
//!  ]}
//! ```
//!
//! Which fields a kind takes:
//! - `lamp_post`, `tree`: `center`, `radius_m` (a disc);
//! - `bench`: `center`, `size_m` = [length, depth], `angle_deg` (of the length axis from +x;
//!   default 0) (a rotated rectangle);
//! - `wall`: `points`, an open chain of ≥ 2 points;
//! - `building`, `car`: `points`, a simple polygon of ≥ 3 points (closed implicitly, any
//!   orientation, may be non-convex);
//! - `shop_entrance`: `points`, the wall line (≥ 2 points; `closed: true` closes it into a
//!   building outline), with a door gap of `door_width_m` centred `door_at_m` metres along the
//!   line from its first point. The wall collides; the door is a gap agents use as origin and
//!   destination; the inside of a closed outline is the shop, not an obstacle.
//!
//! `label` (free text) and `note` (curation remarks) are optional on every kind.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::obstacle::{Door, Geometry, Obstacle, ObstacleKind, Point, signed_area2};
use crate::error::{InvalidFile, Problem, num};

/// One obstacle as written in JSON (unvalidated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub kind: ObstacleKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Disc or bench centre, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 2]>,
    /// Disc radius, metres (lamp_post, tree).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Bench [length, depth], metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<[f64; 2]>,
    /// Bench rotation of its length axis from +x, degrees counter-clockwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
    /// Wall chain, polygon vertices or shop-entrance wall line, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 2]>>,
    /// shop_entrance only: close the wall line into a building outline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed: Option<bool>,
    /// shop_entrance only: distance of the door centre along the wall line from its first point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub door_at_m: Option<f64>,
    /// shop_entrance only: width of the door gap, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub door_width_m: Option<f64>,
    /// Free-text remark (where the shape came from, how it was curated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// An obstacle file: a description and the obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    pub obstacles: Vec<ObstacleSpec>,
}

/// Errors from loading an obstacle file.
#[derive(Debug, thiserror::Error)]
pub enum ObstacleError {
    /// The OS error is printed once, in the message (it is not also the error's source).
    #[error("{path}: cannot read: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: line {line}, column {column}: {message}")]
    Parse {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error(transparent)]
    Invalid(#[from] InvalidFile),
}

fn finite(at: &str, x: f64, problems: &mut Vec<Problem>) -> bool {
    if x.is_finite() {
        true
    } else {
        problems.push(Problem::new(at, num(x), "a finite number"));
        false
    }
}

fn positive(at: String, x: Option<f64>, what: &str, problems: &mut Vec<Problem>) -> Option<f64> {
    match x {
        None => {
            problems.push(Problem::new(at, "missing", format!("{what} (> 0)")));
            None
        }
        Some(x) if !(x.is_finite() && x > 0.0) => {
            problems.push(Problem::new(at, num(x), format!("{what} (> 0)")));
            None
        }
        Some(x) => Some(x),
    }
}

fn point(at: String, p: Option<[f64; 2]>, problems: &mut Vec<Problem>) -> Option<Point> {
    match p {
        None => {
            problems.push(Problem::new(at, "missing", "a point [x, y] in metres"));
            None
        }
        Some(p) => {
            let ok = finite(&format!("{at}[0]"), p[0], problems)
                & finite(&format!("{at}[1]"), p[1], problems);
            ok.then_some(p)
        }
    }
}

fn chain(
    at: String,
    pts: Option<&Vec<[f64; 2]>>,
    min: usize,
    what: &str,
    problems: &mut Vec<Problem>,
) -> Option<Vec<Point>> {
    let Some(pts) = pts else {
        problems.push(Problem::new(at, "missing", what.to_string()));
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
        ok &= finite(&format!("{at}[{i}][0]"), p[0], problems);
        ok &= finite(&format!("{at}[{i}][1]"), p[1], problems);
    }
    for (i, w) in pts.windows(2).enumerate() {
        if w[0] == w[1] {
            problems.push(Problem::new(
                format!("{at}[{}]", i + 1),
                format!("{:?}", w[1]),
                "a point different from the one before it",
            ));
            ok = false;
        }
    }
    ok.then(|| pts.clone())
}

fn forbid(at: &str, name: &str, present: bool, kind: ObstacleKind, problems: &mut Vec<Problem>) {
    if present {
        problems.push(Problem::new(
            format!("{at}.{name}"),
            "a value",
            format!("no `{name}` for kind {}", kind.name()),
        ));
    }
}

/// Chain-shaped kinds (walls, polygons, shop entrances) take no centre, radius or size.
fn forbid_disc_and_bench_fields(at: &str, s: &ObstacleSpec, problems: &mut Vec<Problem>) {
    forbid(at, "center", s.center.is_some(), s.kind, problems);
    forbid(at, "radius_m", s.radius_m.is_some(), s.kind, problems);
    forbid(at, "size_m", s.size_m.is_some(), s.kind, problems);
}

fn seg_len(a: Point, b: Point) -> f64 {
    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
}

/// The point at arc length `s` along `pts` and the unit tangent there (clamped to the ends).
fn at_arc(pts: &[Point], s: f64) -> (Point, Point) {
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
fn sub_chain(pts: &[Point], s0: f64, s1: f64) -> Vec<Point> {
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

/// Validates one obstacle; `at` is its field path (`obstacles[3]`).
pub fn validate_obstacle(
    at: &str,
    s: &ObstacleSpec,
    problems: &mut Vec<Problem>,
) -> Option<Obstacle> {
    use ObstacleKind::*;
    let before = problems.len();
    let label = s.label.clone().unwrap_or_else(|| s.kind.name().to_string());
    let shop = s.kind == ShopEntrance;
    forbid(at, "closed", s.closed.is_some() && !shop, s.kind, problems);
    forbid(
        at,
        "door_at_m",
        s.door_at_m.is_some() && !shop,
        s.kind,
        problems,
    );
    forbid(
        at,
        "door_width_m",
        s.door_width_m.is_some() && !shop,
        s.kind,
        problems,
    );
    let (geometry, door) = match s.kind {
        LampPost | Tree => {
            forbid(at, "size_m", s.size_m.is_some(), s.kind, problems);
            forbid(at, "angle_deg", s.angle_deg.is_some(), s.kind, problems);
            forbid(at, "points", s.points.is_some(), s.kind, problems);
            let c = point(format!("{at}.center"), s.center, problems);
            let r = positive(
                format!("{at}.radius_m"),
                s.radius_m,
                "a radius in metres",
                problems,
            );
            (
                c.zip(r)
                    .map(|(center, radius_m)| Geometry::Disc { center, radius_m }),
                None,
            )
        }
        Bench => {
            forbid(at, "radius_m", s.radius_m.is_some(), s.kind, problems);
            forbid(at, "points", s.points.is_some(), s.kind, problems);
            let c = point(format!("{at}.center"), s.center, problems);
            let len = positive(
                format!("{at}.size_m[0]"),
                s.size_m.map(|z| z[0]),
                "a bench length in metres",
                problems,
            );
            let depth = positive(
                format!("{at}.size_m[1]"),
                s.size_m.map(|z| z[1]),
                "a bench depth in metres",
                problems,
            );
            let angle = s.angle_deg.unwrap_or(0.0);
            let angle_ok = finite(&format!("{at}.angle_deg"), angle, problems);
            let g = match (c, len, depth, angle_ok) {
                (Some(center), Some(l), Some(d), true) => Some(Geometry::Rect {
                    center,
                    half_extents: [l / 2.0, d / 2.0],
                    angle_rad: angle.to_radians(),
                }),
                _ => None,
            };
            (g, None)
        }
        Wall => {
            forbid_disc_and_bench_fields(at, s, problems);
            let c = chain(
                format!("{at}.points"),
                s.points.as_ref(),
                2,
                "a wall chain of at least 2 points",
                problems,
            );
            (c.map(|c| Geometry::Walls { chains: vec![c] }), None)
        }
        Building | Car => {
            forbid_disc_and_bench_fields(at, s, problems);
            let c = chain(
                format!("{at}.points"),
                s.points.as_ref(),
                3,
                "a polygon of at least 3 points",
                problems,
            );
            let c = c.and_then(|c| {
                if signed_area2(&c).abs() < 1e-9 {
                    problems.push(Problem::new(
                        format!("{at}.points"),
                        "a polygon of zero area",
                        "a polygon with a positive area",
                    ));
                    None
                } else {
                    Some(c)
                }
            });
            (c.map(|points| Geometry::Polygon { points }), None)
        }
        ShopEntrance => {
            forbid_disc_and_bench_fields(at, s, problems);
            let closed = s.closed.unwrap_or(false);
            let c = chain(
                format!("{at}.points"),
                s.points.as_ref(),
                if closed { 3 } else { 2 },
                if closed {
                    "a closed outline of at least 3 points"
                } else {
                    "a wall line of at least 2 points"
                },
                problems,
            );
            let w = positive(
                format!("{at}.door_width_m"),
                s.door_width_m,
                "a door width in metres",
                problems,
            );
            let d = match s.door_at_m {
                None => {
                    problems.push(Problem::new(
                        format!("{at}.door_at_m"),
                        "missing",
                        "the door centre's distance along the wall line, metres",
                    ));
                    None
                }
                Some(x) if finite(&format!("{at}.door_at_m"), x, problems) => Some(x),
                Some(_) => None,
            };
            match (c, w, d) {
                (Some(mut pts), Some(w), Some(d)) => {
                    if closed {
                        pts.push(pts[0]);
                    }
                    let len: f64 = pts.windows(2).map(|p| seg_len(p[0], p[1])).sum();
                    if w >= len {
                        problems.push(Problem::new(
                            format!("{at}.door_width_m"),
                            num(w),
                            format!("a door narrower than its wall ({} m long)", num(len)),
                        ));
                        (None, None)
                    } else if d - w / 2.0 < 0.0 || d + w / 2.0 > len {
                        problems.push(Problem::new(
                            format!("{at}.door_at_m"),
                            num(d),
                            format!(
                                "a door centre between {} and {} so that the {} m door lies on the wall",
                                num(w / 2.0),
                                num(len - w / 2.0),
                                num(w)
                            ),
                        ));
                        (None, None)
                    } else {
                        let (s0, s1) = (d - w / 2.0, d + w / 2.0);
                        let mut chains = Vec::new();
                        if closed {
                            // One chain from the far side of the door round to its near side.
                            let mut c = sub_chain(&pts, s1, len);
                            if s0 > 0.0 {
                                c.extend(sub_chain(&pts, 0.0, s0).into_iter().skip(1));
                            }
                            chains.push(c);
                        } else {
                            if s0 > 1e-9 {
                                chains.push(sub_chain(&pts, 0.0, s0));
                            }
                            if len - s1 > 1e-9 {
                                chains.push(sub_chain(&pts, s1, len));
                            }
                        }
                        chains.retain(|c| c.len() >= 2);
                        let (center, tangent) = at_arc(&pts, d);
                        (
                            Some(Geometry::Walls { chains }),
                            Some(Door {
                                center,
                                width_m: w,
                                tangent,
                            }),
                        )
                    }
                }
                _ => (None, None),
            }
        }
    };
    if problems.len() > before {
        return None;
    }
    geometry.map(|g| Obstacle::new(s.kind, label, g, door))
}

/// Validates a list of obstacles; field paths are `{prefix}[i]`.
pub fn validate_obstacles(
    prefix: &str,
    specs: &[ObstacleSpec],
    problems: &mut Vec<Problem>,
) -> Vec<Obstacle> {
    specs
        .iter()
        .enumerate()
        .filter_map(|(i, s)| validate_obstacle(&format!("{prefix}[{i}]"), s, problems))
        .collect()
}

/// Parses JSON text with serde_json's line/column in the error.
pub fn parse_json<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
) -> Result<T, ObstacleError> {
    serde_json::from_str(text.trim_start_matches('\u{feff}')).map_err(|e| ObstacleError::Parse {
        path: path.display().to_string(),
        line: e.line(),
        column: e.column(),
        message: crate::error::json_message(&e),
    })
}

/// Loads and validates an obstacle file.
pub fn load_obstacles(path: &Path) -> Result<Vec<Obstacle>, ObstacleError> {
    let text = std::fs::read_to_string(path).map_err(|cause| ObstacleError::Io {
        path: path.display().to_string(),
        cause,
    })?;
    parse_obstacles(path, &text)
}

/// Parses and validates the text of an obstacle file (`path` names it in messages).
pub fn parse_obstacles(path: &Path, text: &str) -> Result<Vec<Obstacle>, ObstacleError> {
    let file: ObstacleFile = parse_json(path, text)?;
    let mut problems = Vec::new();
    let obstacles = validate_obstacles("obstacles", &file.obstacles, &mut problems);
    if problems.is_empty() {
        Ok(obstacles)
    } else {
        Err(InvalidFile::new(path, problems).into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(json: &str) -> ObstacleSpec {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn shop_entrance_cuts_a_gap() {
        let s = spec(
            r#"{"kind":"shop_entrance","points":[[0,0],[10,0]],"door_at_m":4,"door_width_m":2}"#,
        );
        let mut p = Vec::new();
        let o = validate_obstacle("obstacles[0]", &s, &mut p).unwrap();
        assert!(p.is_empty());
        assert!(
            !o.swept_disc_hits([4.0, -1.0], [4.0, 1.0], 0.2),
            "through the door"
        );
        assert!(
            o.swept_disc_hits([1.0, -1.0], [1.0, 1.0], 0.2),
            "through the wall"
        );
        assert_eq!(o.door.as_ref().unwrap().center, [4.0, 0.0]);
    }

    #[test]
    fn closed_shop_outline_gap_spanning_the_start() {
        let s = spec(
            r#"{"kind":"shop_entrance","closed":true,"points":[[0,0],[4,0],[4,4],[0,4]],"door_at_m":1,"door_width_m":1}"#,
        );
        let mut p = Vec::new();
        let o = validate_obstacle("obstacles[0]", &s, &mut p).unwrap();
        assert!(!o.contains([2.0, 2.0]), "the shop is walkable");
        assert!(!o.swept_disc_hits([1.0, -1.0], [1.0, 1.0], 0.1));
        assert!(o.swept_disc_hits([3.0, -1.0], [3.0, 1.0], 0.1));
        assert!(
            o.swept_disc_hits([-1.0, 2.0], [1.0, 2.0], 0.1),
            "closing edge is a wall"
        );
    }

    #[test]
    fn every_problem_reported() {
        let s = spec(r#"{"kind":"lamp_post","center":[1,2],"radius_m":-0.1,"size_m":[1,1]}"#);
        let mut p = Vec::new();
        assert!(validate_obstacle("obstacles[3]", &s, &mut p).is_none());
        let ats: Vec<_> = p.iter().map(|p| p.at.as_str()).collect();
        assert_eq!(ats, ["obstacles[3].size_m", "obstacles[3].radius_m"]);
        let s = spec(
            r#"{"kind":"shop_entrance","points":[[0,0],[1,0]],"door_at_m":0.5,"door_width_m":2}"#,
        );
        let mut p = Vec::new();
        assert!(validate_obstacle("o", &s, &mut p).is_none());
        assert!(p[0].expected.contains("narrower"), "{p:?}");
        let s = spec(r#"{"kind":"building","points":[[0,0],[1,0]]}"#);
        let mut p = Vec::new();
        assert!(validate_obstacle("o", &s, &mut p).is_none());
        assert_eq!(p[0].value, "2 points");
    }
}
