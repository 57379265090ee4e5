//! The steering model (stage: the frozen snapshot of all agents → their new velocities): the
//! static environment ([`Env`]: floor fields, the obstacle index), the neighbour grid ([`Grid`],
//! in `grid.rs`), and [`desired_velocities`], which sums the social-force terms of `forces` for
//! every agent. Split from `world` (the rapier2d world that moves the bodies) when the
//! anticipation term grew it.

use super::forces::{
    V2, add, anticipation, cap_speed, dead_zone, driving, fov_weight_normed, grid_index,
    group_cohesion, hold_driving, norm, obstacle_repulsion, ped_repulsion_normed, scale, sub, unit,
};
use super::route::{Field, Raster};
use super::wander::rotate;
use crate::geometry::Obstacle;
use crate::scenario::{Rect, Region, SocialForce};

mod grid;
pub use grid::Grid;

/// Pedestrians farther apart than this do not interact, metres.
pub const PED_CUTOFF_M: f64 = 2.5;
/// Obstacles farther than this many repulsion ranges R are ignored.
pub const OBSTACLE_CUTOFF_R: f64 = 6.0;
/// Overlap below which a contact counts as a penetration (rapier's soft contacts and f32
/// positions leave millimetres), metres.
pub const PENETRATION_TOL_M: f64 = 0.01;
/// Margin outside the bounds beyond which an agent has blown up, metres.
pub const OUT_OF_BOUNDS_M: f64 = 0.5;

/// The per-step state of one agent the force computation reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentState {
    pub id: i64,
    pub pos: V2,
    pub vel: V2,
    pub radius: f64,
    /// Desired speed.
    pub v0: f64,
    /// Index of its floor field, or `None` for a standing agent (a standing group's member, a
    /// dwelling or pausing walker), who holds `home`.
    pub field: Option<usize>,
    pub home: V2,
    /// Walking group (0: walks alone).
    pub group: u32,
    /// Offset of a walker's desired direction from its floor field's, radians
    /// ([`super::wander`]; 0 without wandering).
    pub wander_rad: f64,
}

/// The static environment of the force computation.
pub struct Env {
    pub params: SocialForce,
    pub raster: Raster,
    pub fields: Vec<Field>,
    pub obstacles: Vec<Obstacle>,
    /// Obstacles within reach of each raster block ([`Env::block`]).
    near: Vec<Vec<u32>>,
    block_m: f64,
    bnx: usize,
    bny: usize,
    origin: V2,
    cos_half_fov: f64,
    obstacle_cutoff: f64,
    /// Neighbours are looked for this many grid cells around (1: the 3 × 3 cells; more with
    /// anticipation, which reaches farther than the repulsion), within `sqrt(range2)` metres.
    reach: isize,
    range2: f64,
}

/// Side of the blocks that index nearby obstacles, metres.
const BLOCK_M: f64 = 1.0;

/// Blocks of the obstacle index in x and y (a 1 m margin on every side), as floats so that the
/// scenario limits can size an absurd scene without overflowing (`scenario::limits`).
pub fn block_dims(bounds: &Rect) -> (f64, f64) {
    let w = bounds.max[0] - bounds.min[0] + 2.0;
    let h = bounds.max[1] - bounds.min[1] + 2.0;
    ((w / BLOCK_M).ceil(), (h / BLOCK_M).ceil())
}

impl Env {
    pub fn new(
        params: SocialForce,
        bounds: &Rect,
        obstacles: Vec<Obstacle>,
        fields_for: &[(Region, f64)],
    ) -> Env {
        let raster = Raster::new(bounds, &obstacles);
        let fields = fields_for
            .iter()
            .map(|(r, radius)| Field::new(&raster, r, *radius))
            .collect();
        let obstacle_cutoff = OBSTACLE_CUTOFF_R * params.obstacle_r_m;
        let block_m = BLOCK_M;
        let origin = [bounds.min[0] - 1.0, bounds.min[1] - 1.0];
        let (bnx, bny) = block_dims(bounds);
        let (bnx, bny) = (bnx as usize, bny as usize);
        let reach = obstacle_cutoff + block_m * std::f64::consts::FRAC_1_SQRT_2;
        let mut near = vec![Vec::new(); bnx * bny];
        for (k, cell) in near.iter_mut().enumerate() {
            let c = [
                origin[0] + ((k % bnx) as f64 + 0.5) * block_m,
                origin[1] + ((k / bnx) as f64 + 0.5) * block_m,
            ];
            for (i, o) in obstacles.iter().enumerate() {
                if o.distance(c) <= reach {
                    cell.push(i as u32);
                }
            }
        }
        let (reach, range2) = if params.anticipation_k_m2_s2 > 0.0 {
            let r = params.anticipation_range_m.max(PED_CUTOFF_M);
            ((r / PED_CUTOFF_M).ceil() as isize, r * r)
        } else {
            (1, PED_CUTOFF_M * PED_CUTOFF_M)
        };
        Env {
            reach,
            range2,
            cos_half_fov: (params.fov_deg.to_radians() / 2.0).cos(),
            params,
            raster,
            fields,
            obstacles,
            near,
            block_m,
            bnx,
            bny,
            origin,
            obstacle_cutoff,
        }
    }

    #[inline]
    fn block(&self, p: V2) -> usize {
        let i = grid_index(p[0] - self.origin[0], self.block_m, self.bnx);
        let j = grid_index(p[1] - self.origin[1], self.block_m, self.bny);
        j * self.bnx + i
    }

    /// The obstacles that can act on an agent at `p`.
    pub fn near(&self, p: V2) -> &[u32] {
        &self.near[self.block(p)]
    }

    /// The point the agent walks towards.
    pub fn target(&self, a: &AgentState) -> V2 {
        match a.field {
            Some(f) => self.fields[f].waypoint(&self.raster, a.pos),
            None => a.home,
        }
    }
}

/// What one step measured: closest approach to an obstacle and between bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMeasure {
    /// Smallest (centre distance − radius) to any obstacle near an agent.
    pub min_clearance_m: f64,
    /// Agents overlapping an obstacle by more than [`PENETRATION_TOL_M`].
    pub penetrations: u64,
    /// Smallest (centre distance − r_i − r_j) over interacting pairs.
    pub min_pair_gap_m: f64,
    /// Pairs overlapping by more than [`PENETRATION_TOL_M`].
    pub overlaps: u64,
}

impl Default for StepMeasure {
    fn default() -> Self {
        StepMeasure {
            min_clearance_m: f64::INFINITY,
            penetrations: 0,
            min_pair_gap_m: f64::INFINITY,
            overlaps: 0,
        }
    }
}

/// The agent whose step is being computed.
struct Walker<'a> {
    index: usize,
    state: &'a AgentState,
    heading: V2,
    /// `|heading|` (1, or 0 for a walker with nowhere to go), for the field of view.
    heading_norm: f64,
    standing: bool,
}

/// `acc` plus the pushes of neighbour `agents[j]` on `me`: the anticipation (walkers only,
/// within the anticipation's range), then the elliptical repulsion (within [`PED_CUTOFF_M`]),
/// each weighted by the field of view, in that fixed order so the sums keep their bits. The
/// pair's gap is measured once, by its lower id. `steps[j]` is `agents[j]`'s next step and its
/// length; the pair's distance is taken once, for the gap, the repulsion and the field of view.
fn add_neighbour(
    mut acc: V2,
    me: &Walker<'_>,
    j: usize,
    agents: &[AgentState],
    steps: &[(V2, f64)],
    env: &Env,
    m: &mut StepMeasure,
) -> V2 {
    if j == me.index {
        return acc;
    }
    let (a, b, p) = (me.state, &agents[j], &env.params);
    let r = sub(a.pos, b.pos);
    let d2 = r[0] * r[0] + r[1] * r[1];
    if d2 > env.range2 {
        return acc;
    }
    let d = d2.sqrt();
    let w = || {
        fov_weight_normed(
            me.heading,
            me.heading_norm,
            scale(r, -1.0),
            d,
            env.cos_half_fov,
            p.fov_outside_weight,
        )
    };
    if p.anticipation_k_m2_s2 > 0.0 && !me.standing {
        // Walkers anticipate; standing people only yield to contact.
        let f = anticipation(
            r,
            sub(a.vel, b.vel),
            a.radius + b.radius,
            p.anticipation_k_m2_s2,
            p.anticipation_t0_s,
            p.anticipation_horizon_s,
            p.anticipation_max_m_s2,
        );
        acc = add(acc, scale(f, w()));
    }
    if d2 > PED_CUTOFF_M * PED_CUTOFF_M {
        return acc;
    }
    if a.id < b.id {
        let gap = d - a.radius - b.radius;
        m.min_pair_gap_m = m.min_pair_gap_m.min(gap);
        if gap < -PENETRATION_TOL_M {
            m.overlaps += 1;
        }
    }
    let (step, step_norm) = steps[j];
    let f = ped_repulsion_normed(r, d, step, step_norm, p.ped_v0_m2_s2, p.ped_sigma_m);
    add(acc, scale(f, w()))
}

/// `acc` plus the pushes of every pedestrian in the grid cells around `me` (3 × 3, more with
/// anticipation), cell by cell in a fixed order ([`add_neighbour`]).
fn add_neighbours(
    mut acc: V2,
    me: &Walker<'_>,
    grid: &Grid,
    agents: &[AgentState],
    env: &Env,
    m: &mut StepMeasure,
) -> V2 {
    let c = grid.cell(me.state.pos);
    let (ci, cj) = ((c % grid.nx) as isize, (c / grid.nx) as isize);
    let reach = env.reach;
    for dj in -reach..=reach {
        for di in -reach..=reach {
            let (x, y) = (ci + di, cj + dj);
            if x < 0 || y < 0 || x >= grid.nx as isize || y >= grid.ny as isize {
                continue;
            }
            let cell = (y * grid.nx as isize + x) as usize;
            let (s, t) = (grid.start[cell] as usize, grid.start[cell + 1] as usize);
            for &j in &grid.items[s..t] {
                acc = add_neighbour(acc, me, j as usize, agents, &grid.steps, env, m);
            }
        }
    }
    acc
}

/// `acc` plus the repulsion of every obstacle near `a` from its nearest point, the clearances
/// measured.
fn add_obstacles(mut acc: V2, a: &AgentState, env: &Env, m: &mut StepMeasure) -> V2 {
    let p = &env.params;
    for &k in env.near(a.pos) {
        let (np, d) = env.obstacles[k as usize].nearest_point(a.pos);
        let clearance = d - a.radius;
        m.min_clearance_m = m.min_clearance_m.min(clearance);
        if clearance < -PENETRATION_TOL_M {
            m.penetrations += 1;
        }
        if d < env.obstacle_cutoff {
            acc = add(
                acc,
                obstacle_repulsion(a.pos, np, p.obstacle_u0_m2_s2, p.obstacle_r_m),
            );
        }
    }
    acc
}

/// The new velocity of every agent, computed from the frozen `agents` alone (the frozen-state
/// step): `v' = cap(v + dt·(driving + Σ w·ped_repulsion + Σ obstacle_repulsion), 1.3·v0)`; for
/// a standing agent `driving` is [`hold_driving`] about its spot and the pushes pass through
/// [`dead_zone`] (so standing people hold still instead of dithering).
/// `out[i]` belongs to `agents[i]`; the result does not depend on the order of `agents`.
pub fn desired_velocities(
    agents: &[AgentState],
    env: &Env,
    dt_s: f64,
    grid: &mut Grid,
    out: &mut Vec<V2>,
) -> StepMeasure {
    let p = &env.params;
    let mut m = StepMeasure::default();
    out.clear();
    if agents.is_empty() {
        return m;
    }
    let mut lo = agents[0].pos;
    let mut hi = agents[0].pos;
    for a in agents {
        lo = [lo[0].min(a.pos[0]), lo[1].min(a.pos[1])];
        hi = [hi[0].max(a.pos[0]), hi[1].max(a.pos[1])];
    }
    grid.build(agents, lo, hi);
    grid.steps.clear();
    grid.steps.extend(agents.iter().map(|a| {
        let step = scale(a.vel, p.ped_step_s);
        (step, norm(step))
    }));
    // Group centroids, summed in id order (grid.order) so they do not depend on input order.
    let mut groups: std::collections::BTreeMap<u32, (V2, usize)> = Default::default();
    for &i in &grid.order {
        let a = &agents[i as usize];
        if a.group != 0 {
            let e = groups.entry(a.group).or_insert(([0.0, 0.0], 0));
            e.0 = add(e.0, a.pos);
            e.1 += 1;
        }
    }
    for (i, a) in agents.iter().enumerate() {
        let target = env.target(a);
        let to_target = sub(target, a.pos);
        let e = if a.wander_rad == 0.0 {
            unit(to_target)
        } else {
            rotate(unit(to_target), a.wander_rad)
        };
        let heading = if norm(a.vel) > 0.1 { unit(a.vel) } else { e };
        let standing = a.field.is_none();
        // A walker's terms add up in one sum (in the order they always did); a standing agent's
        // pushes are summed apart, for the dead zone.
        let mut acc = if standing {
            [0.0, 0.0]
        } else {
            driving(e, a.v0, a.vel, p.tau_s)
        };
        if let Some(&(sum, n)) = groups.get(&a.group) {
            // Members keep within about half the group's side-by-side width of its centroid.
            let threshold = 0.5 * (n as f64 - 1.0) * (2.0 * a.radius + 0.15) + 0.3;
            let c = scale(sum, 1.0 / n as f64);
            acc = add(
                acc,
                group_cohesion(a.pos, c, n, threshold, p.group_cohesion_m_s2),
            );
        }
        // Pedestrians in the 3 × 3 cells around (more with anticipation).
        let me = Walker {
            index: i,
            state: a,
            heading,
            heading_norm: norm(heading),
            standing,
        };
        acc = add_neighbours(acc, &me, grid, agents, env, &mut m);
        acc = add_obstacles(acc, a, env, &mut m);
        if standing {
            let hold = hold_driving(to_target, a.vel, a.v0, p.hold_slack_m, p.tau_s);
            acc = add(hold, dead_zone(acc, p.hold_push_m_s2));
        }
        let v = add(a.vel, scale(acc, dt_s));
        out.push(cap_speed(v, p.v_max_factor * a.v0.max(0.05)));
    }
    m
}
