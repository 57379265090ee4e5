//! The problem collector of the scenario validator and its region checks.

use crate::error::{Problem, num};
use crate::geometry::ObstacleKind;
use crate::geometry::spec::fields::MAX_COORD_M;
use crate::geometry::{Obstacle, Point};
use crate::scenario::spec::RegionSpec;
use crate::scenario::{Rect, Region};

pub(super) struct Ctx<'a> {
    pub(super) problems: &'a mut Vec<Problem>,
}

impl Ctx<'_> {
    pub(super) fn push(
        &mut self,
        at: impl Into<String>,
        value: impl std::fmt::Display,
        expected: &str,
    ) {
        self.problems.push(Problem::new(at, value, expected));
    }

    /// `x` (or `default`) must be finite and satisfy `ok`.
    pub(super) fn num(
        &mut self,
        at: &str,
        x: Option<f64>,
        default: f64,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> f64 {
        let v = x.unwrap_or(default);
        if !(v.is_finite() && ok(v)) {
            self.push(at, num(v), expected);
        }
        v
    }

    pub(super) fn point(&mut self, at: &str, p: [f64; 2], bounds: Option<&Rect>) -> bool {
        if !p.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORD_M) {
            self.push(
                at,
                format!("{p:?}"),
                &format!(
                    "a finite point [x, y] in metres, within {} m of the origin",
                    num(MAX_COORD_M)
                ),
            );
            return false;
        }
        if let Some(b) = bounds
            && !b.contains(p)
        {
            self.push(
                at,
                format!("{p:?}"),
                &format!("a point inside the bounds {:?}–{:?}", b.min, b.max),
            );
            return false;
        }
        true
    }
}

/// Whether a body of `radius` fits at `p` (inside the bounds, clear of every obstacle).
pub(super) fn free(p: Point, radius: f64, bounds: &Rect, obstacles: &[Obstacle]) -> bool {
    bounds.contains(p) && obstacles.iter().all(|o| o.distance(p) > radius)
}

pub(super) fn region(
    c: &mut Ctx,
    at: &str,
    r: &RegionSpec,
    bounds: &Rect,
    obstacles: &[Obstacle],
    obstacles_ok: bool,
    radius: f64,
) -> Option<Region> {
    match (&r.rect, &r.door) {
        (Some(_), Some(_)) | (None, None) => {
            c.push(
                at,
                if r.rect.is_some() { "both `rect` and `door`" } else { "neither `rect` nor `door`" },
                "exactly one of `rect` [min_x, min_y, max_x, max_y] or `door` (a shop_entrance label)",
            );
            None
        }
        (Some(q), None) => {
            let at = format!("{at}.rect");
            if !q.iter().all(|x| x.is_finite()) || q[2] <= q[0] || q[3] <= q[1] {
                c.push(
                    &at,
                    format!("{q:?}"),
                    "a rectangle [min_x, min_y, max_x, max_y] with min < max (positive size)",
                );
                return None;
            }
            let rect = Rect {
                min: [q[0], q[1]],
                max: [q[2], q[3]],
            };
            if !(bounds.contains(rect.min) && bounds.contains(rect.max)) {
                c.push(
                    &at,
                    format!("{q:?}"),
                    &format!(
                        "a rectangle inside the bounds {:?}–{:?}",
                        bounds.min, bounds.max
                    ),
                );
                return None;
            }
            // A 7 × 7 lattice over the rectangle: at least one point must fit a body. (Skipped
            // while some obstacle is invalid: its problem is reported already.)
            let any_free = !obstacles_ok
                || (0..49).any(|k| {
                    let (i, j) = ((k % 7) as f64 / 6.0, (k / 7) as f64 / 6.0);
                    let p = [
                        rect.min[0] + i * (rect.max[0] - rect.min[0]),
                        rect.min[1] + j * (rect.max[1] - rect.min[1]),
                    ];
                    free(p, radius, bounds, obstacles)
                });
            if !any_free {
                c.push(
                    &at,
                    format!("{q:?}"),
                    "a region with room for a pedestrian (it lies inside or on obstacles)",
                );
                return None;
            }
            Some(Region::Rect(rect))
        }
        (None, Some(label)) => {
            let at = format!("{at}.door");
            let found = obstacles
                .iter()
                .enumerate()
                .find(|(_, o)| o.kind == ObstacleKind::ShopEntrance && &o.label == label);
            match found {
                // The shop itself may be the invalid obstacle; its problem is reported already.
                None if !obstacles_ok => None,
                None => {
                    let known: Vec<&str> = obstacles
                        .iter()
                        .filter(|o| o.kind == ObstacleKind::ShopEntrance)
                        .map(|o| o.label.as_str())
                        .collect();
                    c.push(
                        &at,
                        format!("{label:?}"),
                        &format!("the label of a shop_entrance obstacle (one of {known:?})"),
                    );
                    None
                }
                Some((i, o)) => {
                    let door = o.door.as_ref()?;
                    if !bounds.contains(door.center) {
                        c.push(
                            &at,
                            format!("{label:?} at {:?}", door.center),
                            "a door inside the bounds",
                        );
                        return None;
                    }
                    if door.width_m <= 2.0 * radius {
                        c.push(
                            &at,
                            format!("{label:?} ({} m wide)", num(door.width_m)),
                            &format!("a door wider than a pedestrian ({} m)", num(2.0 * radius)),
                        );
                        return None;
                    }
                    Some(Region::Door {
                        obstacle: i,
                        center: door.center,
                        width_m: door.width_m,
                    })
                }
            }
        }
    }
}
