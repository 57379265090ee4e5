//! Size limits of a valid scenario: what a run would cost before it starts.
//!
//! A scenario can be valid field by field and still be unrunnable here: 20 km × 20 km bounds
//! (a 9.6 GB obstacle index), `dt_s` 1e-9 (1e10 steps), a million initial walkers (hours of
//! O(N²) placement). [`estimate`] sizes the run from the validated scenario with the simulator's
//! own grid formulas ([`raster_dims`], [`block_dims`]) and [`check`] compares it with
//! [`Limits`]; `--allow-large` lifts them for a user who means it. The estimate is an upper
//! bound in spirit (every arrival is assumed to walk the whole way at the flow's mean speed, a
//! detour factor of 1.5), so the limits are set well above the shipped scenes.

use serde::Serialize;

use super::{Region, Scenario};
use crate::error::{Problem, num};
use crate::sim::route::raster_dims;
use crate::sim::steer::block_dims;

/// What a run of a scenario is expected to cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Cells of the routing raster.
    pub raster_cells: f64,
    /// Blocks of the obstacle index.
    pub index_blocks: f64,
    /// Simulation steps (warm-up and recording).
    pub steps: f64,
    /// People placed at t = 0 (initial walkers and standing groups).
    pub initial_people: f64,
    /// Sum over steps of the people present.
    pub agent_steps: f64,
    /// Memory of the grids and of the recorded rows, bytes.
    pub memory_bytes: f64,
}

/// The largest run `bench` starts without `--allow-large`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub raster_cells: f64,
    pub index_blocks: f64,
    pub steps: f64,
    pub initial_people: f64,
    pub agent_steps: f64,
    pub memory_bytes: f64,
}

impl Default for Limits {
    /// About a quarter of an hour of simulation at the measured 1.3 M agent-steps/s, 4 GiB, a
    /// 2 km × 2 km scene; the shipped scenes use at most 1 % of each.
    fn default() -> Self {
        Limits {
            raster_cells: 4.0e6,
            index_blocks: 4.0e6,
            steps: 2.0e6,
            initial_people: 20_000.0,
            agent_steps: 1.0e9,
            memory_bytes: 4.0 * 1024.0 * 1024.0 * 1024.0,
        }
    }
}

impl Limits {
    /// No limit at all (`--allow-large`).
    pub fn none() -> Limits {
        let inf = f64::INFINITY;
        Limits {
            raster_cells: inf,
            index_blocks: inf,
            steps: inf,
            initial_people: inf,
            agent_steps: inf,
            memory_bytes: inf,
        }
    }
}

/// Rough walking time of a flow's walker from origin to destination, seconds.
fn crossing_s(origin: &Region, destination: &Region, speed_m_s: f64) -> f64 {
    let c = |r: &Region| match r {
        Region::Rect(r) => r.center(),
        Region::Door { center, .. } => *center,
    };
    let (a, b) = (c(origin), c(destination));
    let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    1.5 * d / speed_m_s.max(0.1)
}

/// Sizes a run of `sc`.
pub fn estimate(sc: &Scenario) -> Estimate {
    let (_, nx, ny) = raster_dims(&sc.bounds);
    let (bx, by) = block_dims(&sc.bounds);
    let t = &sc.timing;
    let total_s = t.warmup_s + t.duration_s;
    let steps = (total_s / t.dt_s).ceil();
    let standing: f64 = sc.standing_groups.iter().map(|g| g.count as f64).sum();
    let mut initial = standing;
    let mut agent_steps = standing * steps;
    for f in &sc.flows {
        let group = f.groups.as_ref().map_or(1.0, |g| {
            1.0 + g.fraction * (0.5 * (g.min_size + g.max_size) as f64 - 1.0)
        });
        // Each walker is present for its crossing, its stay at a dwell spot and its pauses
        // (at their longest), at most the whole run.
        let walk_s = crossing_s(&f.origin, &f.destination, f.speed_mean_m_s);
        let dwell_s = f.dwell.as_ref().map_or(0.0, |d| d.fraction * d.max_s);
        let pause_s = f
            .pauses
            .as_ref()
            .map_or(0.0, |p| p.rate_per_min / 60.0 * walk_s * p.max_s);
        let stay_s = (walk_s + dwell_s + pause_s).min(total_s);
        let arrivals = f.rate_per_min / 60.0 * total_s * group;
        initial += f.initial_count as f64;
        agent_steps += (arrivals + f.initial_count as f64) * stay_s / t.dt_s;
    }
    // One floor field per flow destination and per dwell spot.
    let spots: usize = sc
        .flows
        .iter()
        .map(|f| f.dwell.as_ref().map_or(0, |d| d.spots.len()))
        .sum();
    let fields = (sc.flows.len() + spots).max(1) as f64;
    // Raster: clearance and comfort (f32 each) plus, per flow's field, distance (f32) and
    // waypoint ([f32; 2]); index: one Vec per block; rows: a recorded sample is ~32 bytes.
    let cells = nx * ny;
    let samples = agent_steps / t.steps_per_record.max(1) as f64;
    let memory = cells * (8.0 + 12.0 * fields) + bx * by * 24.0 + samples * 32.0;
    Estimate {
        raster_cells: cells,
        index_blocks: bx * by,
        steps,
        initial_people: initial,
        agent_steps,
        memory_bytes: memory,
    }
}

/// Every estimate above its limit, as problems naming the estimate and the limit.
pub fn check(e: &Estimate, l: &Limits) -> Vec<Problem> {
    let rows: [(&str, f64, f64, &str); 6] = [
        (
            "bounds",
            e.index_blocks,
            l.index_blocks,
            "blocks of 1 m² in the obstacle index",
        ),
        (
            "bounds",
            e.raster_cells,
            l.raster_cells,
            "cells in the routing raster",
        ),
        (
            "simulation.dt_s",
            e.steps,
            l.steps,
            "simulation steps ((warmup_s + duration_s) / dt_s)",
        ),
        (
            "flows",
            e.initial_people,
            l.initial_people,
            "people placed at t = 0 (initial_count and standing groups)",
        ),
        (
            "flows",
            e.agent_steps,
            l.agent_steps,
            "agent-steps (people present × steps)",
        ),
        (
            "scenario",
            e.memory_bytes,
            l.memory_bytes,
            "bytes of memory (grids and recorded rows)",
        ),
    ];
    rows.iter()
        .filter(|(_, v, lim, _)| v > lim)
        .map(|(at, v, lim, what)| {
            Problem::new(
                *at,
                format!("an estimated {} {what}", sci(*v)),
                format!(
                    "at most {} (the limit of one run; pass --allow-large if you mean it)",
                    sci(*lim)
                ),
            )
        })
        .collect()
}

/// `1.2e9` style for large numbers, plain below a million.
fn sci(x: f64) -> String {
    if x.abs() < 1e6 {
        num(x.round())
    } else {
        format!("{x:.2e}")
    }
}
