//! The people of a scenario: its flows and its standing groups.

use super::ctx::{Ctx, free, region};
use crate::error::num;
use crate::geometry::Obstacle;
use crate::scenario::spec::{self, ScenarioSpec};
use crate::scenario::{Flow, Groups, Rect, Region, StandingGroup};

/// Where a region may lie: the valid bounds (`None` while they are invalid, reported already),
/// the valid obstacles and whether every obstacle was valid.
pub struct Geometry<'a> {
    pub bounds: Option<&'a Rect>,
    pub obstacles: &'a [Obstacle],
    pub obstacles_ok: bool,
}

/// Stands in for invalid bounds (already reported): the checks that need bounds are skipped.
const NO_BOUNDS: Rect = Rect {
    min: [0.0, 0.0],
    max: [1.0, 1.0],
};

impl Geometry<'_> {
    /// Whether the bounds are valid, the bounds (or [`NO_BOUNDS`]), the obstacles, whether they
    /// are all valid.
    fn parts(&self) -> (bool, &Rect, &[Obstacle], bool) {
        (
            self.bounds.is_some(),
            self.bounds.unwrap_or(&NO_BOUNDS),
            self.obstacles,
            self.obstacles_ok,
        )
    }
}

/// The validated flows of `s`.
pub fn flows(c: &mut Ctx, s: &ScenarioSpec, g: &Geometry) -> Vec<Flow> {
    let (bounds_ok, bounds, obstacles, n_valid_obstacles) = g.parts();
    // Flows.
    if s.flows.is_empty() && s.standing_groups.is_empty() {
        c.push(
            "flows",
            "[]",
            "at least one flow (or standing group): a scenario without pedestrians records nothing",
        );
    }
    let mut flows = Vec::new();
    for (i, f) in s.flows.iter().enumerate() {
        let at = format!("flows[{i}]");
        let radius = c.num(
            &format!("{at}.radius_m"),
            f.radius_m,
            0.2,
            |x| x > 0.0 && x <= 1.0,
            "a body radius in metres, 0 < r ≤ 1",
        );
        let radius = if radius.is_finite() && radius > 0.0 {
            radius
        } else {
            0.2
        };
        let geometry_ok = bounds_ok;
        let origin = geometry_ok
            .then(|| {
                region(
                    c,
                    &format!("{at}.origin"),
                    &f.origin,
                    bounds,
                    obstacles,
                    n_valid_obstacles,
                    radius,
                )
            })
            .flatten();
        let destination = geometry_ok
            .then(|| {
                region(
                    c,
                    &format!("{at}.destination"),
                    &f.destination,
                    bounds,
                    obstacles,
                    n_valid_obstacles,
                    radius,
                )
            })
            .flatten();
        let rate = c.num(
            &format!("{at}.rate_per_min"),
            f.rate_per_min,
            0.0,
            |x| (0.0..=6000.0).contains(&x),
            "an arrival rate per minute, 0 ≤ rate ≤ 6000",
        );
        let initial_count = f.initial_count.unwrap_or(0);
        if rate == 0.0 && initial_count == 0 {
            c.push(
                &at,
                "rate_per_min 0 and initial_count 0",
                "a flow with arrivals (rate_per_min > 0) or initial pedestrians (initial_count > 0)",
            );
        }
        let initial_region = match &f.initial_region {
            Some(r) if r.door.is_some() => {
                c.push(
                    format!("{at}.initial_region"),
                    "a door",
                    "a `rect` (initial pedestrians are spread over an area)",
                );
                None
            }
            Some(r) => geometry_ok
                .then(|| {
                    region(
                        c,
                        &format!("{at}.initial_region"),
                        r,
                        bounds,
                        obstacles,
                        n_valid_obstacles,
                        radius,
                    )
                })
                .flatten(),
            None => origin.clone(),
        };
        let initial_rect = match initial_region {
            Some(Region::Rect(r)) => Some(r),
            Some(Region::Door { center, .. }) if initial_count == 0 => Some(Rect {
                min: center,
                max: center,
            }),
            Some(Region::Door { .. }) => {
                c.push(
                    format!("{at}.initial_count"),
                    initial_count,
                    "0 unless `initial_region` is a rect (the origin is a door)",
                );
                None
            }
            None => None,
        };
        let sp = f.speed.clone().unwrap_or(spec::SpeedSpec {
            mean_m_s: None,
            std_m_s: None,
        });
        let mean = c.num(
            &format!("{at}.speed.mean_m_s"),
            sp.mean_m_s,
            1.34,
            |x| x > 0.0 && x <= 3.0,
            "a mean desired speed in m/s, 0 < v ≤ 3",
        );
        let std = c.num(
            &format!("{at}.speed.std_m_s"),
            sp.std_m_s,
            0.26,
            |x| (0.0..=1.0).contains(&x),
            "a standard deviation in m/s, 0 ≤ std ≤ 1",
        );
        let groups = f.groups.as_ref().and_then(|g| {
            let mut ok = true;
            if !(g.fraction.is_finite() && (0.0..=1.0).contains(&g.fraction)) {
                c.push(
                    format!("{at}.groups.fraction"),
                    num(g.fraction),
                    "a probability 0 ≤ p ≤ 1",
                );
                ok = false;
            }
            if g.size[0] < 2 || g.size[1] < g.size[0] || g.size[1] > 8 {
                c.push(
                    format!("{at}.groups.size"),
                    format!("{:?}", g.size),
                    "[min, max] with 2 ≤ min ≤ max ≤ 8",
                );
                ok = false;
            }
            ok.then_some(Groups {
                fraction: g.fraction,
                min_size: g.size[0],
                max_size: g.size[1],
            })
        });
        let dwell = f.dwell.as_ref().and_then(|d| {
            let geometry = bounds_ok.then_some((bounds, obstacles, n_valid_obstacles));
            super::stops::dwell(c, &format!("{at}.dwell"), d, geometry, radius)
        });
        let pauses = f
            .pauses
            .as_ref()
            .and_then(|p| super::stops::pauses(c, &format!("{at}.pauses"), p));
        let bursts = f
            .bursts
            .as_ref()
            .and_then(|b| super::stops::bursts(c, &format!("{at}.bursts"), b));
        if let (Some(origin), Some(destination), Some(initial_region)) =
            (origin, destination, initial_rect)
        {
            flows.push(Flow {
                label: f.label.clone().unwrap_or_else(|| format!("flow{i}")),
                origin,
                destination,
                rate_per_min: rate,
                initial_count,
                initial_region,
                speed_mean_m_s: mean,
                speed_std_m_s: std,
                radius_m: radius,
                groups,
                dwell,
                pauses,
                bursts,
            });
        }
    }
    flows
}

/// The validated standing groups of `s`.
pub fn standing_groups(c: &mut Ctx, s: &ScenarioSpec, g: &Geometry) -> Vec<StandingGroup> {
    let (bounds_ok, bounds, obstacles, n_valid_obstacles) = g.parts();
    let mut standing_groups = Vec::new();
    for (i, g) in s.standing_groups.iter().enumerate() {
        let at = format!("standing_groups[{i}]");
        let ok = c.point(
            &format!("{at}.center"),
            g.center,
            bounds_ok.then_some(bounds),
        );
        if g.count == 0 {
            c.push(format!("{at}.count"), 0, "at least 1 person");
        }
        let spread = c.num(
            &format!("{at}.spread_m"),
            g.spread_m,
            0.5,
            |x| (0.0..=5.0).contains(&x),
            "a circle radius in metres, 0 ≤ r ≤ 5",
        );
        let radius = c.num(
            &format!("{at}.radius_m"),
            g.radius_m,
            0.2,
            |x| x > 0.0 && x <= 1.0,
            "a body radius in metres, 0 < r ≤ 1",
        );
        let mut fits = true;
        if ok && g.count > 1 {
            // Neighbours on the circle must not overlap.
            let gap = 2.0 * spread * (std::f64::consts::PI / g.count as f64).sin();
            if gap < 2.0 * radius {
                fits = false;
                c.push(
                    format!("{at}.spread_m"),
                    num(spread),
                    &format!(
                        "a circle wide enough for {} people of radius {} m",
                        g.count,
                        num(radius)
                    ),
                );
            }
        }
        // Only a group that fits on its circle is placed (at most a few thousand people: the
        // circle is ≤ 5 m and a body ≥ 0.01 m), so a huge count cannot hang validation.
        if ok && fits && n_valid_obstacles {
            for k in 0..g.count {
                let a = std::f64::consts::TAU * k as f64 / g.count.max(1) as f64;
                let p = [
                    g.center[0] + spread * a.cos(),
                    g.center[1] + spread * a.sin(),
                ];
                if !free(p, radius, bounds, obstacles) {
                    c.push(
                        format!("{at}.center"),
                        format!("{:?}", g.center),
                        "a place where the whole group stands clear of obstacles and inside the bounds",
                    );
                    break;
                }
            }
        }
        standing_groups.push(StandingGroup {
            center: g.center,
            count: g.count,
            spread_m: spread,
            radius_m: radius,
        });
    }

    standing_groups
}
