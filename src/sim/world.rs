//! The simulation: a rapier2d world of pedestrian balls and static obstacle colliders, steered by
//! the social force.
//!
//! One step: read every agent's position and velocity into a frozen snapshot; compute each
//! agent's new velocity from the snapshot alone ([`desired_velocities`] in `steer`: driving term towards
//! its floor-field waypoint, pedestrian and obstacle repulsion, speed cap), so agent order cannot
//! change the result; hand the velocities to rapier, which moves the bodies and resolves contacts
//! (nobody walks through a bench); then check for blow-ups, remove arrivals and stuck agents, and
//! spawn new arrivals (due on the arrival clock: the time, or with arrival waves the time-changed
//! clock of [`crate::sim::waves`]). Same scenario and seed ⇒ the same bits (one thread, seeded
//! ChaCha8).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier2d::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyHandle, Vector as RVec};

use super::dwell::{Action, Behaviour};
use super::forces::{V2, norm, sub};
use super::steer::{AgentState, Env, Grid, OUT_OF_BOUNDS_M, desired_velocities};
use super::wander::{Wander, WanderStep};
use super::waves::WaveClock;
use super::{RunStats, SimError};
use crate::data::Row;
use crate::scenario::{Flow, Region, Scenario};

mod drift;
mod record;
mod spawn;

/// One pedestrian in the world.
#[derive(Debug, Clone)]
struct Agent {
    state: AgentState,
    body: RigidBodyHandle,
    /// Flow index (`None`: standing group).
    flow: Option<usize>,
    anchor: V2,
    anchor_t: f64,
    behaviour: Behaviour,
    /// Its drift ([`super::wander`]), drawn on its first step; `None` without wandering.
    wander: Option<Wander>,
    /// Factor on the annotation noise of its written positions (1 unless the noise is spread
    /// between walkers, [`crate::scenario::spec::SimulationSpec::position_noise_spread`]).
    noise_scale: f64,
}

struct FlowState {
    next_arrival_s: f64,
    /// Groups that arrived but found no room yet (their sizes).
    pending: std::collections::VecDeque<u32>,
    field: usize,
    /// Floor field of each dwell spot of the flow.
    spot_fields: Vec<usize>,
    /// Arrival times still to come of the bursts already begun (`bursts` flows only).
    burst_arrivals: Vec<f64>,
}

/// Advances a walker's waiting and dwelling plan ([`Behaviour::step`]) after the physics step
/// and applies it: walking on (its flow's `field`) or standing at a spot; counts the stops.
fn advance_behaviour(a: &mut Agent, t: f64, flow: &Flow, field: usize, stats: &mut RunStats) {
    let spots = flow.dwell_spots();
    let was_holding = a.behaviour.holding();
    let heading_for_spot = a.behaviour.spot().is_some();
    let (pos, vel) = (a.state.pos, a.state.vel);
    match a.behaviour.step(t, pos, vel, flow, spots) {
        Action::Keep => {}
        Action::Walk => {
            a.state.field = Some(field);
            // The stay does not count towards being stuck.
            (a.anchor, a.anchor_t) = (pos, t);
        }
        Action::Hold { home } => {
            a.state.field = None;
            a.state.home = home;
            if !was_holding && heading_for_spot {
                stats.dwells += 1;
            } else if !was_holding {
                stats.pauses += 1;
            }
        }
    }
}

/// A running simulation of one scenario.
pub struct Simulation<'a> {
    sc: &'a Scenario,
    world: PhysicsWorld,
    env: Env,
    agents: Vec<Agent>,
    flows: Vec<FlowState>,
    rng: ChaCha8Rng,
    /// The annotation noise's own stream ([`Simulation::record`]).
    noise_rng: ChaCha8Rng,
    /// Each walker's noise scale, drawn at its spawn (a stream of its own, so the noise draws
    /// themselves are the same with or without the spread).
    noise_scale_rng: ChaCha8Rng,
    /// The wandering's own stream and step constants (`None`: `wander_deg` is 0), so a scene
    /// without wandering draws nothing from it and simulates as before.
    wander_rng: ChaCha8Rng,
    wander_step: Option<WanderStep>,
    /// The arrival waves' own stream and clock (`None`: steady rates, and arrivals run on the
    /// simulation time itself, bit for bit as before).
    waves_rng: ChaCha8Rng,
    waves: Option<WaveClock>,
    next_id: i64,
    next_group: u32,
    step: u64,
    grid: Grid,
    frozen: Vec<AgentState>,
    vels: Vec<V2>,
    pub stats: RunStats,
    pub rows: Vec<Row>,
}

fn rv(p: V2) -> RVec {
    RVec::new(p[0] as f32, p[1] as f32)
}

impl<'a> Simulation<'a> {
    /// Builds the world: obstacle colliders, invisible walls along the bounds, floor fields, the
    /// initial pedestrians and standing groups.
    pub fn new(sc: &'a Scenario) -> Simulation<'a> {
        let mut world = PhysicsWorld::new();
        world.gravity = RVec::new(0.0, 0.0);
        world.integration_parameters.dt = sc.timing.dt_s as f32;
        for o in &sc.obstacles {
            for (pose, shape) in o.shapes() {
                world.insert_collider(
                    ColliderBuilder::new(shape)
                        .position(pose)
                        .friction(0.0)
                        .restitution(0.0),
                    None,
                );
            }
        }
        let (lo, hi) = (sc.bounds.min, sc.bounds.max);
        let frame = vec![
            rv(lo),
            rv([hi[0], lo[1]]),
            rv(hi),
            rv([lo[0], hi[1]]),
            rv(lo),
        ];
        world.insert_collider(ColliderBuilder::polyline(frame, None).friction(0.0), None);

        let mut fields_for: Vec<(Region, f64)> = Vec::new();
        let mut flows = Vec::new();
        let mut field_of = |key: (Region, f64)| match fields_for.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                fields_for.push(key);
                fields_for.len() - 1
            }
        };
        for f in &sc.flows {
            let field = field_of((f.destination.clone(), f.radius_m));
            let spot_fields = f
                .dwell_spots()
                .iter()
                .map(|r| field_of((Region::Rect(*r), f.radius_m)))
                .collect();
            flows.push(FlowState {
                next_arrival_s: f64::INFINITY,
                pending: Default::default(),
                field,
                spot_fields,
                burst_arrivals: Vec::new(),
            });
        }
        let env = Env::new(
            sc.social_force,
            &sc.bounds,
            sc.obstacles.clone(),
            &fields_for,
        );
        let mut sim = Simulation {
            sc,
            world,
            env,
            agents: Vec::new(),
            flows,
            rng: ChaCha8Rng::seed_from_u64(sc.seed),
            noise_rng: ChaCha8Rng::seed_from_u64(sc.seed ^ 0x006e_6f69_7365),
            noise_scale_rng: ChaCha8Rng::seed_from_u64(sc.seed ^ 0x6e73_6361_6c65),
            wander_rng: ChaCha8Rng::seed_from_u64(sc.seed ^ 0x0000_7761_6e64_6572),
            wander_step: (sc.social_force.wander_deg > 0.0).then(|| {
                let f = &sc.social_force;
                let new = if f.wander_turns {
                    WanderStep::turns
                } else {
                    WanderStep::new
                };
                new(sc.timing.dt_s, f.wander_tau_s, f.wander_deg)
            }),
            waves_rng: ChaCha8Rng::seed_from_u64(sc.seed ^ 0x7761_7665_7300),
            waves: None,
            next_id: 1,
            next_group: 1,
            step: 0,
            grid: Grid::default(),
            frozen: Vec::new(),
            vels: Vec::new(),
            stats: RunStats::default(),
            rows: Vec::new(),
        };
        if let Some(w) = sc.arrival_waves {
            let dt = sc.timing.dt_s;
            sim.waves = Some(WaveClock::new(dt, w.tau_s, w.shape, &mut sim.waves_rng));
        }
        for (f, st) in sc.flows.iter().zip(&sim.flows) {
            // A flow is unreachable when no point of its origin leads to its destination. The
            // centre alone is not enough: a calibrated origin can straddle a wall (walkers
            // leaving a shop door), with its centre on the wall and most of it walkable.
            let from: Vec<V2> = match &f.origin {
                Region::Rect(r) => (0..25)
                    .map(|k| {
                        let (i, j) = ((k % 5) as f64 + 0.5, (k / 5) as f64 + 0.5);
                        [
                            r.min[0] + (r.max[0] - r.min[0]) * i / 5.0,
                            r.min[1] + (r.max[1] - r.min[1]) * j / 5.0,
                        ]
                    })
                    .chain([r.center()])
                    .collect(),
                Region::Door { center, .. } => vec![*center],
            };
            let field = &sim.env.fields[st.field];
            let blocked = |p: V2| {
                !field.dist[sim.env.raster.cell(p)].is_finite()
                    && field.waypoint(&sim.env.raster, p) == field.goal
            };
            if from.into_iter().all(blocked) {
                sim.stats.unreachable_flows.push(f.label.clone());
            }
        }
        for g in &sc.standing_groups {
            for k in 0..g.count {
                let a = std::f64::consts::TAU * k as f64 / g.count as f64;
                let p = [
                    g.center[0] + g.spread_m * a.cos(),
                    g.center[1] + g.spread_m * a.sin(),
                ];
                sim.add_agent(p, [0.0, 0.0], g.radius_m, 0.5, None, 0);
                sim.stats.standing += 1;
            }
        }
        for fi in 0..sc.flows.len() {
            let f = &sc.flows[fi];
            for _ in 0..f.initial_count {
                let v0 = sim.draw_speed(fi);
                let seed = sim.draw_behaviour_seed(fi);
                let placed = (0..50).find_map(|_| {
                    let p = sim.sample_rect(&f.initial_region);
                    sim.fits(p, f.radius_m).then_some(p)
                });
                match placed {
                    Some(p) => {
                        sim.spawn(fi, p, v0, 0, seed);
                    }
                    None => sim.stats.initial_unplaced += 1,
                }
            }
            if f.rate_per_min > 0.0 {
                let gap = sim.draw_gap(fi);
                sim.flows[fi].next_arrival_s = gap;
            }
        }
        sim
    }

    fn time_s(&self) -> f64 {
        self.step as f64 * self.sc.timing.dt_s
    }

    /// Agents currently in the scene.
    pub fn num_agents(&self) -> usize {
        self.agents.len()
    }

    /// Advances one step (see the module doc).
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.sc.timing.dt_s;
        self.advance_wander();
        self.frozen.clear();
        self.frozen.extend(self.agents.iter().map(|a| a.state));
        let m = desired_velocities(&self.frozen, &self.env, dt, &mut self.grid, &mut self.vels);
        self.stats.absorb(&m);
        self.stats.agent_steps += self.agents.len() as u64;
        for (a, v) in self.agents.iter().zip(&self.vels) {
            if let Some(b) = self.world.bodies.get_mut(a.body) {
                b.set_linvel(rv(*v), true);
            }
        }
        self.world.step();
        self.step += 1;
        let t = self.time_s();
        if self.sc.social_force.separate_bodies && self.world.quarantine().is_empty() {
            self.separate_bodies();
        }
        if !self.world.quarantine().is_empty() {
            let who = self
                .agents
                .iter()
                .find(|a| self.world.quarantine().bodies().contains(&a.body))
                .map(|a| a.state.id)
                .unwrap_or(0);
            return Err(SimError::Blowup {
                agent: who,
                time_s: t,
                what: "rapier quarantined a non-finite body".into(),
            });
        }
        let b = self.sc.bounds;
        let mut leave = Vec::new();
        for (k, a) in self.agents.iter_mut().enumerate() {
            let Some(body) = self.world.bodies.get(a.body) else {
                continue;
            };
            let p = body.translation();
            let v = body.linvel();
            let pos = [p.x as f64, p.y as f64];
            let vel = [v.x as f64, v.y as f64];
            if !(pos[0].is_finite()
                && pos[1].is_finite()
                && vel[0].is_finite()
                && vel[1].is_finite())
            {
                return Err(SimError::Blowup {
                    agent: a.state.id,
                    time_s: t,
                    what: format!("non-finite state: position {pos:?}, velocity {vel:?}"),
                });
            }
            if pos[0] < b.min[0] - OUT_OF_BOUNDS_M
                || pos[1] < b.min[1] - OUT_OF_BOUNDS_M
                || pos[0] > b.max[0] + OUT_OF_BOUNDS_M
                || pos[1] > b.max[1] + OUT_OF_BOUNDS_M
            {
                return Err(SimError::Blowup {
                    agent: a.state.id,
                    time_s: t,
                    what: format!("left the bounds {:?}–{:?} at {pos:?}", b.min, b.max),
                });
            }
            a.state.pos = pos;
            a.state.vel = vel;
            if let Some(fi) = a.flow {
                let flow = &self.sc.flows[fi];
                advance_behaviour(a, t, flow, self.flows[fi].field, &mut self.stats);
                if flow.destination.reached(pos) && !a.behaviour.stays() {
                    leave.push((k, false));
                } else if a.behaviour.holding() {
                    (a.anchor, a.anchor_t) = (pos, t);
                } else if t - a.anchor_t >= self.sc.timing.stuck_after_s {
                    if norm(sub(pos, a.anchor)) < 0.5 {
                        leave.push((k, true));
                    } else {
                        a.anchor = pos;
                        a.anchor_t = t;
                    }
                }
            }
        }
        for &(k, stuck) in leave.iter().rev() {
            let a = self.agents.remove(k);
            self.world.remove_body(a.body);
            if stuck {
                self.stats.stuck += 1;
            } else {
                self.stats.finished += 1;
            }
        }
        if let Some(w) = &mut self.waves {
            w.advance(&mut self.waves_rng);
        }
        self.arrivals();
        Ok(())
    }

    /// The clock the arrivals run on: the simulation time, or with arrival waves their
    /// time-changed clock ([`crate::sim::waves`]).
    fn arrival_clock_s(&self) -> f64 {
        self.waves.map_or_else(|| self.time_s(), |w| w.clock_s())
    }
}
