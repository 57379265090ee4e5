//! The checks of each obstacle kind: which fields it takes, and its geometry.

use super::ObstacleSpec;
use super::fields::{chain, finite, forbid, forbid_disc_and_bench_fields, point, positive};
use super::polyline::{at_arc, crossing_edges, seg_len, sub_chain};
use crate::error::{MISSING, Problem, num};
use crate::geometry::obstacle::{Door, Geometry, Obstacle, ObstacleKind, signed_area2};

/// The narrowest door a file may declare, metres: one body (2 × 0.2 m) fits through it.
pub const MIN_DOOR_M: f64 = 0.4;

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
    for (name, present) in [
        ("closed", s.closed.is_some()),
        ("door_at_m", s.door_at_m.is_some()),
        ("door_width_m", s.door_width_m.is_some()),
    ] {
        forbid(at, name, present && !shop, s.kind, problems);
    }
    let (geometry, door) = match s.kind {
        LampPost | Tree => (disc(at, s, problems), None),
        Bench => (bench(at, s, problems), None),
        Wall => (wall(at, s, problems), None),
        Building | Car => (polygon(at, s, problems), None),
        ShopEntrance => shop_entrance(at, s, problems).unzip(),
    };
    if problems.len() > before {
        return None;
    }
    geometry.map(|g| Obstacle::new(s.kind, label, g, door))
}

/// `lamp_post`, `tree`: `center`, `radius_m`.
fn disc(at: &str, s: &ObstacleSpec, problems: &mut Vec<Problem>) -> Option<Geometry> {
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
    c.zip(r)
        .map(|(center, radius_m)| Geometry::Disc { center, radius_m })
}

/// `bench`: `center`, `size_m` = [length, depth], `angle_deg`.
fn bench(at: &str, s: &ObstacleSpec, problems: &mut Vec<Problem>) -> Option<Geometry> {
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
    match (c, len, depth, angle_ok) {
        (Some(center), Some(l), Some(d), true) => Some(Geometry::Rect {
            center,
            half_extents: [l / 2.0, d / 2.0],
            angle_rad: angle.to_radians(),
        }),
        _ => None,
    }
}

/// `wall`: an open chain of ≥ 2 points.
fn wall(at: &str, s: &ObstacleSpec, problems: &mut Vec<Problem>) -> Option<Geometry> {
    forbid_disc_and_bench_fields(at, s, problems);
    let c = chain(
        format!("{at}.points"),
        s.points.as_ref(),
        2,
        "a wall chain of at least 2 points",
        problems,
    );
    c.map(|c| Geometry::Walls { chains: vec![c] })
}

/// `building`, `car`: a simple polygon of ≥ 3 points with a positive area.
fn polygon(at: &str, s: &ObstacleSpec, problems: &mut Vec<Problem>) -> Option<Geometry> {
    forbid_disc_and_bench_fields(at, s, problems);
    let c = chain(
        format!("{at}.points"),
        s.points.as_ref(),
        3,
        "a polygon of at least 3 points",
        problems,
    )?;
    if let Some((i, j)) = crossing_edges(&c) {
        // A self-intersecting outline has no well-defined inside.
        problems.push(Problem::new(
            format!("{at}.points"),
            format!(
                "edges {i}–{} and {j}–{} crossing",
                (i + 1) % c.len(),
                (j + 1) % c.len()
            ),
            "a simple polygon (no two edges crossing)",
        ));
        return None;
    }
    if signed_area2(&c).abs() < 1e-9 {
        problems.push(Problem::new(
            format!("{at}.points"),
            "a polygon of zero area",
            "a polygon with a positive area",
        ));
        return None;
    }
    Some(Geometry::Polygon { points: c })
}

/// `shop_entrance`: a wall line (closed or not) with a door gap; the walls either side of the
/// door, and the door.
fn shop_entrance(
    at: &str,
    s: &ObstacleSpec,
    problems: &mut Vec<Problem>,
) -> Option<(Geometry, Door)> {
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
    let w = w.filter(|&w| {
        let ok = w >= MIN_DOOR_M;
        if !ok {
            problems.push(Problem::new(
                format!("{at}.door_width_m"),
                num(w),
                format!("a door at least {MIN_DOOR_M} m wide (one body fits through it)"),
            ));
        }
        ok
    });
    let d = match s.door_at_m {
        None => {
            problems.push(Problem::new(
                format!("{at}.door_at_m"),
                MISSING,
                "the door centre's distance along the wall line, metres",
            ));
            None
        }
        Some(x) if finite(&format!("{at}.door_at_m"), x, problems) => Some(x),
        Some(_) => None,
    };
    let (mut pts, w, d) = (c?, w?, d?);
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
        return None;
    }
    if d - w / 2.0 < 0.0 || d + w / 2.0 > len {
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
        return None;
    }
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
    Some((
        Geometry::Walls { chains },
        Door {
            center,
            width_m: w,
            tangent,
        },
    ))
}
