//! `ScenarioSpec` → `Scenario`, collecting every problem.

use super::spec::{RegionSpec, ScenarioSpec};
use super::*;
use crate::error::{Problem, num};
use crate::geometry::ObstacleKind;
use crate::geometry::spec::fields::MAX_COORD_M;
use crate::geometry::spec::validate_obstacles;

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

/// Validates a parsed scenario. Returns every problem found, in file order.
pub fn validate(s: &ScenarioSpec) -> Result<Scenario, Vec<Problem>> {
    let mut problems = Vec::new();
    let mut c = Ctx {
        problems: &mut problems,
    };
    if s.name.is_empty()
        || !s
            .name
            .chars()
            .all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_')
    {
        c.push(
            "name",
            format!("{:?}", s.name),
            "a non-empty name of lower-case letters, digits and `_`",
        );
    }
    let b = &s.bounds;
    let bounds_ok = b
        .min
        .iter()
        .chain(&b.max)
        .all(|x| x.is_finite() && x.abs() <= MAX_COORD_M)
        && b.max[0] > b.min[0]
        && b.max[1] > b.min[1];
    if !bounds_ok {
        c.push(
            "bounds",
            format!("min {:?}, max {:?}", b.min, b.max),
            &format!(
                "finite corners within {} m of the origin, with max > min in x and y (positive size)",
                num(MAX_COORD_M)
            ),
        );
    }
    let bounds = Rect {
        min: b.min,
        max: b.max,
    };
    if let Some(r) = &s.real
        && !REAL_SCENES.contains(&r.as_str())
    {
        c.push(
            "real",
            format!("{r:?}"),
            &format!("one of the ETH/UCY scenes {REAL_SCENES:?}"),
        );
    }
    let obstacles = validate_obstacles("obstacles", &s.obstacles, c.problems);
    let n_valid_obstacles = obstacles.len() == s.obstacles.len();
    let mut labels = std::collections::BTreeSet::new();
    for (i, o) in s.obstacles.iter().enumerate() {
        if o.kind == ObstacleKind::ShopEntrance {
            let l = o.label.clone().unwrap_or_else(|| o.kind.name().to_string());
            if !labels.insert(l.clone()) {
                c.push(
                    format!("obstacles[{i}].label"),
                    format!("{l:?}"),
                    "a label no other shop_entrance has (flows name doors by label)",
                );
            }
        }
    }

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
                    &mut c,
                    &format!("{at}.origin"),
                    &f.origin,
                    &bounds,
                    &obstacles,
                    n_valid_obstacles,
                    radius,
                )
            })
            .flatten();
        let destination = geometry_ok
            .then(|| {
                region(
                    &mut c,
                    &format!("{at}.destination"),
                    &f.destination,
                    &bounds,
                    &obstacles,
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
                        &mut c,
                        &format!("{at}.initial_region"),
                        r,
                        &bounds,
                        &obstacles,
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
            let geometry = bounds_ok.then_some((&bounds, obstacles.as_slice(), n_valid_obstacles));
            super::validate_stops::dwell(&mut c, &format!("{at}.dwell"), d, geometry, radius)
        });
        let pauses = f
            .pauses
            .as_ref()
            .and_then(|p| super::validate_stops::pauses(&mut c, &format!("{at}.pauses"), p));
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
            });
        }
    }
    let mut standing_groups = Vec::new();
    for (i, g) in s.standing_groups.iter().enumerate() {
        let at = format!("standing_groups[{i}]");
        let ok = c.point(
            &format!("{at}.center"),
            g.center,
            bounds_ok.then_some(&bounds),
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
                if !free(p, radius, &bounds, &obstacles) {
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

    let f = &s.social_force;
    let d = SocialForce::default();
    let pos = |x: f64| x > 0.0;
    let social_force = SocialForce {
        tau_s: c.num(
            "social_force.tau_s",
            f.tau_s,
            d.tau_s,
            |x| (0.05..=10.0).contains(&x),
            "a relaxation time in seconds, 0.05 ≤ τ ≤ 10 (Helbing–Molnár: 0.5)",
        ),
        v_max_factor: c.num(
            "social_force.v_max_factor",
            f.v_max_factor,
            d.v_max_factor,
            |x| (1.0..=3.0).contains(&x),
            "a factor, 1 ≤ f ≤ 3",
        ),
        ped_v0_m2_s2: c.num(
            "social_force.ped_v0_m2_s2",
            f.ped_v0_m2_s2,
            d.ped_v0_m2_s2,
            |x| (0.0..=100.0).contains(&x),
            "a strength in m²/s², 0 ≤ V0 ≤ 100 (Helbing–Molnár: 2.1)",
        ),
        ped_sigma_m: c.num(
            "social_force.ped_sigma_m",
            f.ped_sigma_m,
            d.ped_sigma_m,
            |x| (0.01..=5.0).contains(&x),
            "a range in metres, 0.01 ≤ σ ≤ 5 (Helbing–Molnár: 0.3)",
        ),
        ped_step_s: c.num(
            "social_force.ped_step_s",
            f.ped_step_s,
            d.ped_step_s,
            |x| (0.0..=10.0).contains(&x),
            "a time in seconds, 0 ≤ t ≤ 10",
        ),
        obstacle_u0_m2_s2: c.num(
            "social_force.obstacle_u0_m2_s2",
            f.obstacle_u0_m2_s2,
            d.obstacle_u0_m2_s2,
            |x| (0.0..=1000.0).contains(&x),
            "a strength in m²/s², 0 ≤ U0 ≤ 1000 (Helbing–Molnár: 10)",
        ),
        obstacle_r_m: c.num(
            "social_force.obstacle_r_m",
            f.obstacle_r_m,
            d.obstacle_r_m,
            |x| (0.01..=5.0).contains(&x),
            "a range in metres, 0.01 ≤ R ≤ 5 (Helbing–Molnár: 0.2)",
        ),
        fov_deg: c.num(
            "social_force.fov_deg",
            f.fov_deg,
            d.fov_deg,
            |x| x > 0.0 && x <= 360.0,
            "an angle in degrees, 0 < fov ≤ 360",
        ),
        fov_outside_weight: c.num(
            "social_force.fov_outside_weight",
            f.fov_outside_weight,
            d.fov_outside_weight,
            |x| (0.0..=1.0).contains(&x),
            "a weight 0 ≤ w ≤ 1",
        ),
        group_cohesion_m_s2: c.num(
            "social_force.group_cohesion_m_s2",
            f.group_cohesion_m_s2,
            d.group_cohesion_m_s2,
            |x| (0.0..=10.0).contains(&x),
            "an acceleration in m/s², 0 ≤ a ≤ 10",
        ),
        hold_slack_m: c.num(
            "social_force.hold_slack_m",
            f.hold_slack_m,
            d.hold_slack_m,
            |x| (0.0..=2.0).contains(&x),
            "a distance in metres, 0 ≤ d ≤ 2",
        ),
        hold_push_m_s2: c.num(
            "social_force.hold_push_m_s2",
            f.hold_push_m_s2,
            d.hold_push_m_s2,
            |x| (0.0..=50.0).contains(&x),
            "an acceleration in m/s², 0 ≤ a ≤ 50",
        ),
    };

    let t = &s.simulation;
    let dt = c.num(
        "simulation.dt_s",
        t.dt_s,
        0.04,
        |x| x > 0.0 && x <= 0.1,
        "a step in seconds, 0 < dt ≤ 0.1",
    );
    let warmup = c.num(
        "simulation.warmup_s",
        t.warmup_s,
        0.0,
        |x| (0.0..=3600.0).contains(&x),
        "a time in seconds, 0 ≤ t ≤ 3600",
    );
    let duration = c.num(
        "simulation.duration_s",
        t.duration_s,
        300.0,
        |x| x > 0.0 && x <= 36000.0,
        "a time in seconds, 0 < t ≤ 36000",
    );
    let record = c.num(
        "simulation.record_step_s",
        t.record_step_s,
        0.4,
        pos,
        "a sampling step in seconds > 0",
    );
    let stuck = c.num(
        "simulation.stuck_after_s",
        t.stuck_after_s,
        20.0,
        pos,
        "a time in seconds > 0",
    );
    let ratio = record / dt;
    let steps_per_record = ratio.round();
    if dt > 0.0
        && record > 0.0
        && ((ratio - steps_per_record).abs() > 1e-6 || steps_per_record < 1.0)
    {
        c.push(
            "simulation.record_step_s",
            num(record),
            &format!("a whole multiple of simulation.dt_s ({} s)", num(dt)),
        );
    }
    if duration.is_finite() && record > 0.0 && duration < record {
        c.push(
            "simulation.duration_s",
            num(duration),
            &format!("at least one recording step ({} s)", num(record)),
        );
    }

    let sp = &s.split;
    let frac = |x: f64| (0.0..=1.0).contains(&x);
    let split = Split {
        train: c.num("split.train", sp.train, 0.7, frac, "a fraction 0 ≤ f ≤ 1"),
        val: c.num("split.val", sp.val, 0.1, frac, "a fraction 0 ≤ f ≤ 1"),
        test: c.num("split.test", sp.test, 0.2, frac, "a fraction 0 ≤ f ≤ 1"),
    };
    let sum = split.train + split.val + split.test;
    if (sum - 1.0).abs() > 1e-9 {
        c.push(
            "split",
            format!(
                "train {} + val {} + test {} = {}",
                num(split.train),
                num(split.val),
                num(split.test),
                num(sum)
            ),
            "fractions that sum to 1",
        );
    }
    if split.train <= 0.0 || split.test <= 0.0 {
        c.push(
            "split",
            format!("train {}, test {}", num(split.train), num(split.test)),
            "train > 0 and test > 0",
        );
    }
    let obs = s.protocol.obs.unwrap_or(8);
    let pred = s.protocol.pred.unwrap_or(12);
    // `bench train` and `bench eval` use the ETH/UCY protocol, obs 8 / pred 12, on every
    // dataset; a scenario asking for another would be written to the card and then ignored, so
    // it is refused (the field stays so that older files which spell out 8 / 12 still read).
    if obs != 8 {
        c.push(
            "protocol.obs",
            obs,
            "8 (train and eval use the ETH/UCY protocol, 8 observed steps)",
        );
    }
    if pred != 12 {
        c.push(
            "protocol.pred",
            pred,
            "12 (train and eval use the ETH/UCY protocol, 12 predicted steps)",
        );
    }

    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(Scenario {
        name: s.name.clone(),
        description: s.description.clone().unwrap_or_default(),
        seed: s.seed,
        bounds,
        real: s.real.clone(),
        obstacles,
        obstacle_specs: s.obstacles.clone(),
        flows,
        standing_groups,
        social_force,
        timing: Timing {
            dt_s: dt,
            warmup_s: warmup,
            duration_s: duration,
            record_step_s: record,
            steps_per_record: steps_per_record as u32,
            stuck_after_s: stuck,
        },
        split,
        protocol: Protocol { obs, pred },
        sha256: String::new(),
        path: PathBuf::new(),
    })
}
