//! `ScenarioSpec` → `Scenario`, collecting every problem, split by concern: [`ctx`] (the
//! problem collector, region checks), [`people`] (flows, standing groups), [`stops`] (a flow's
//! dwell, pauses and bursts; the scene's arrival waves), [`params`] (forces, timing, split, protocol).

mod ctx;
mod params;
mod people;
mod stops;

use std::path::PathBuf;

use super::spec::ScenarioSpec;
use super::{REAL_SCENES, Rect, Scenario};
use crate::error::Problem;
use crate::error::num;
use crate::geometry::ObstacleKind;
use crate::geometry::spec::fields::MAX_COORD_M;
use crate::geometry::spec::validate_obstacles;
use ctx::Ctx;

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

    let geometry = people::Geometry {
        bounds: bounds_ok.then_some(&bounds),
        obstacles: &obstacles,
        obstacles_ok: n_valid_obstacles,
    };
    let flows = people::flows(&mut c, s, &geometry);
    let standing_groups = people::standing_groups(&mut c, s, &geometry);
    let arrival_waves = s
        .arrival_waves
        .as_ref()
        .and_then(|w| stops::arrival_waves(&mut c, "arrival_waves", w));
    let social_force = params::social_force(&mut c, s);
    let timing = params::timing(&mut c, s);
    let split = params::split(&mut c, s);
    let protocol = params::protocol(&mut c, s);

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
        arrival_waves,
        social_force,
        timing,
        split,
        protocol,
        sha256: String::new(),
        path: PathBuf::new(),
    })
}
