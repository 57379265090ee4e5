//! Spawning: arrivals drawn per flow (exponential gaps, group sizes), groups placed where they
//! fit (in the origin region, clear of obstacles and of everyone else), each walker started
//! towards its waypoint, or at rest and standing when it appears in its dwell spot (a visitor).
//! Split from `world.rs`: the same `Simulation`, its state private to the world module.

use rand::Rng;
use rand_distr::{Distribution, Exp, Normal, StandardNormal};
use rapier2d::prelude::{ColliderBuilder, RigidBodyBuilder};

use super::{Agent, Simulation, advance_behaviour, rv};
use crate::scenario::{Rect, Region};
use crate::sim::dwell::Behaviour;
use crate::sim::forces::{V2, add, norm, scale, sub, unit};
use crate::sim::steer::AgentState;

/// A walker's factor on the annotation noise for the log-spread `spread` and its standard
/// normal draw `z`: `exp(spread·z − spread²)`, log-normal with `E[factor²] = 1`, so the noise
/// variance over all walkers stays the scenario's `position_noise_m²` (what
/// [`crate::calibrate::tracks::annotation_noise_m`] estimates from the real tracks).
pub fn noise_scale(spread: f64, z: f64) -> f64 {
    (spread * z - spread * spread).exp()
}

impl Simulation<'_> {
    pub(super) fn draw_speed(&mut self, fi: usize) -> f64 {
        let f = &self.sc.flows[fi];
        if f.speed_std_m_s == 0.0 {
            return f.speed_mean_m_s;
        }
        let z: f64 = match Normal::new(f.speed_mean_m_s, f.speed_std_m_s) {
            Ok(n) => n.sample(&mut self.rng),
            Err(_) => f.speed_mean_m_s,
        };
        z.clamp(0.3, 2.5)
    }

    /// The seed of an arrival's [`Behaviour`]; `None` (and no draw) for a flow that never
    /// stops, so such flows keep their random stream.
    pub(super) fn draw_behaviour_seed(&mut self, fi: usize) -> Option<u64> {
        let f = &self.sc.flows[fi];
        (f.dwell.is_some() || f.pauses.is_some()).then(|| self.rng.random::<u64>())
    }

    /// The gap to the flow's next Poisson event: an arrival, or with `bursts` the start of a
    /// burst (events at `rate / mean_size`, so the mean arrival rate stays the flow's).
    pub(super) fn draw_gap(&mut self, fi: usize) -> f64 {
        let f = &self.sc.flows[fi];
        let per_event = f.bursts.map_or(1.0, |b| b.mean_size);
        let rate_s = f.rate_per_min / 60.0 / per_event;
        match Exp::new(rate_s) {
            Ok(e) => e.sample(&mut self.rng),
            Err(_) => f64::INFINITY,
        }
    }

    pub(super) fn sample_rect(&mut self, r: &Rect) -> V2 {
        let x = r.min[0] + (r.max[0] - r.min[0]) * self.rng.random::<f64>();
        let y = r.min[1] + (r.max[1] - r.min[1]) * self.rng.random::<f64>();
        [x, y]
    }

    /// Whether a body of `radius` can appear at `p`: inside the bounds, clear of obstacles and of
    /// every pedestrian by 5 cm.
    pub(super) fn fits(&self, p: V2, radius: f64) -> bool {
        let b = &self.sc.bounds;
        if p[0] < b.min[0] + radius
            || p[1] < b.min[1] + radius
            || p[0] > b.max[0] - radius
            || p[1] > b.max[1] - radius
        {
            return false;
        }
        if self
            .env
            .obstacles
            .iter()
            .any(|o| o.distance(p) <= radius + 0.05)
        {
            return false;
        }
        self.agents
            .iter()
            .all(|a| norm(sub(a.state.pos, p)) > a.state.radius + radius + 0.05)
    }

    pub(super) fn add_agent(
        &mut self,
        p: V2,
        vel: V2,
        radius: f64,
        v0: f64,
        flow: Option<(usize, usize)>,
        group: u32,
    ) {
        let (body, _) = self.world.insert(
            RigidBodyBuilder::dynamic()
                .translation(rv(p))
                .linvel(rv(vel))
                .lock_rotations()
                .can_sleep(false),
            ColliderBuilder::ball(radius as f32)
                .friction(0.0)
                .restitution(0.0),
        );
        let state = AgentState {
            id: self.next_id,
            pos: p,
            vel,
            radius,
            v0,
            field: flow.map(|f| f.1),
            home: p,
            group,
            wander_rad: 0.0,
        };
        self.next_id += 1;
        let t = self.time_s();
        let spread = self.sc.timing.position_noise_spread;
        // Drawn only with a spread, so scenes without one keep their bytes, and only for a
        // flow's walkers (a standing group's members are written without noise), so a
        // walker's scale does not depend on how many stand.
        let noise_scale = if spread > 0.0 && flow.is_some() {
            let z: f64 = StandardNormal.sample(&mut self.noise_scale_rng);
            noise_scale(spread, z)
        } else {
            1.0
        };
        self.agents.push(Agent {
            state,
            body,
            flow: flow.map(|f| f.0),
            anchor: p,
            anchor_t: t,
            behaviour: Behaviour::none(),
            wander: None,
            noise_scale,
        });
    }

    /// Spawns one walker of flow `fi` at `p`, already walking towards its waypoint (its dwell
    /// spot's, if it is to stop on the way), or at rest if it appears in its spot's square (a
    /// visitor, who stands where it appears).
    pub(super) fn spawn(&mut self, fi: usize, p: V2, v0: f64, group: u32, seed: Option<u64>) {
        let flow = &self.sc.flows[fi];
        let behaviour = Behaviour::new(seed, flow, self.time_s());
        let field = match behaviour.spot() {
            Some(k) => self.flows[fi].spot_fields[k],
            None => self.flows[fi].field,
        };
        let at_spot = behaviour.at_spot(p, flow.dwell_spots());
        let w = self.env.fields[field].waypoint(&self.env.raster, p);
        let vel = if at_spot {
            [0.0; 2]
        } else {
            scale(unit(sub(w, p)), v0)
        };
        self.add_agent(p, vel, flow.radius_m, v0, Some((fi, field)), group);
        let t = self.time_s();
        if let Some(a) = self.agents.last_mut() {
            a.behaviour = behaviour;
            if at_spot {
                // Standing from the first step: otherwise its first steering step would still
                // walk it towards the spot's centre.
                advance_behaviour(a, t, flow, field, &mut self.stats);
            }
        }
        self.stats.spawned += 1;
    }

    /// Tries to place a group of `size` for flow `fi`; false if there is no room this step.
    pub(super) fn try_spawn_group(&mut self, fi: usize, size: u32) -> bool {
        let sc = self.sc;
        let f = &sc.flows[fi];
        let radius = f.radius_m;
        for _ in 0..10 {
            let lead = match &f.origin {
                Region::Rect(r) => self.sample_rect(r),
                Region::Door { center, .. } => *center,
            };
            let field = self.flows[fi].field;
            let e = unit(sub(
                self.env.fields[field].waypoint(&self.env.raster, lead),
                lead,
            ));
            let side = [-e[1], e[0]];
            let step = match &f.origin {
                // Out of a door the group files one behind the other.
                Region::Door { .. } => scale(e, -(2.0 * radius + 0.15)),
                Region::Rect(_) => scale(side, 2.0 * radius + 0.15),
            };
            let pts: Vec<V2> = (0..size)
                .map(|k| {
                    let n = k.div_ceil(2) as f64 * if k % 2 == 1 { 1.0 } else { -1.0 };
                    match &f.origin {
                        Region::Door { .. } => add(lead, scale(step, -(k as f64))),
                        Region::Rect(_) => add(lead, scale(step, n)),
                    }
                })
                .collect();
            let ok = pts.iter().enumerate().all(|(k, p)| {
                self.fits(*p, radius)
                    && pts[..k]
                        .iter()
                        .all(|q| norm(sub(*p, *q)) > 2.0 * radius + 0.05)
            });
            if ok {
                let v0 = self.draw_speed(fi);
                // One seed for the whole group: its members stop and pause together.
                let seed = self.draw_behaviour_seed(fi);
                let group = if size > 1 {
                    self.next_group += 1;
                    self.next_group - 1
                } else {
                    0
                };
                for p in pts {
                    self.spawn(fi, p, v0, group, seed);
                }
                return true;
            }
            if matches!(f.origin, Region::Door { .. }) {
                return false;
            }
        }
        false
    }

    /// A burst begun at `t0`: its size drawn geometric with mean `mean_size` (the event's own
    /// arrival and `k` more with P(k) = (1 − q)·qᵏ, q = (m − 1)/m), the extra arrivals' times
    /// uniform in `[t0, t0 + within_s)`.
    fn begin_burst(&mut self, fi: usize, t0: f64) {
        let Some(b) = self.sc.flows[fi].bursts.filter(|b| b.mean_size > 1.0) else {
            return;
        };
        let q = (b.mean_size - 1.0) / b.mean_size;
        // Inverse CDF from one draw: P(K ≥ k) = qᵏ. The cap (10 000) is far in the tail even
        // at the largest valid mean, so the mean arrival rate is kept (a cap of 60 had lost
        // 4.4 % of it at a mean of 20).
        let u = 1.0 - self.rng.random::<f64>();
        let k = (u.ln() / q.ln()).floor().clamp(0.0, 10_000.0) as usize;
        for _ in 0..k {
            let at = t0 + b.within_s * self.rng.random::<f64>();
            self.flows[fi].burst_arrivals.push(at);
        }
    }

    /// The size of one arrival: a walking group (as the flow's `groups` draws it) or 1.
    fn draw_group_size(&mut self, fi: usize) -> u32 {
        match self.sc.flows[fi].groups.clone() {
            Some(g) if self.rng.random::<f64>() < g.fraction => {
                self.rng.random_range(g.min_size..=g.max_size)
            }
            _ => 1,
        }
    }

    /// Moves the flows' arrivals that are due into their queues and places what fits. Due is
    /// measured on [`Simulation::arrival_clock_s`] (with arrival waves, a time-changed clock).
    pub(super) fn arrivals(&mut self) {
        let t = self.arrival_clock_s();
        for fi in 0..self.flows.len() {
            while self.flows[fi].next_arrival_s <= t {
                let t0 = self.flows[fi].next_arrival_s;
                let size = self.draw_group_size(fi);
                self.flows[fi].pending.push_back(size);
                self.begin_burst(fi, t0);
                let gap = self.draw_gap(fi);
                self.flows[fi].next_arrival_s += gap;
            }
            // A burst's later arrivals, in the order they were drawn (deterministic).
            let pending = &mut self.flows[fi].burst_arrivals;
            let due = pending.iter().filter(|&&at| at <= t).count();
            pending.retain(|&at| at > t);
            for _ in 0..due {
                let size = self.draw_group_size(fi);
                self.flows[fi].pending.push_back(size);
            }
            // At most three groups a step per flow find their place; the rest wait.
            for _ in 0..3 {
                let Some(&size) = self.flows[fi].pending.front() else {
                    break;
                };
                if !self.try_spawn_group(fi, size) {
                    break;
                }
                self.flows[fi].pending.pop_front();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::noise_scale;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn the_noise_scale_keeps_the_mean_variance_and_spreads_the_walkers() {
        assert_eq!(noise_scale(0.0, 1.7), 1.0);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 200_000;
        let f: Vec<f64> = (0..n)
            .map(|_| noise_scale(0.5, StandardNormal.sample(&mut rng)))
            .collect();
        let mean_sq = f.iter().map(|x| x * x).sum::<f64>() / n as f64;
        assert!((mean_sq - 1.0).abs() < 0.02, "{mean_sq}");
        // The median walker is quieter than the mean: exp(−s²).
        let mut s = f.clone();
        s.sort_by(f64::total_cmp);
        let p50 = s[n / 2];
        assert!((p50 - (-0.25f64).exp()).abs() < 0.01, "{p50}");
        // One walker in ten is exp(1.28·s) ≈ 1.9 times as noisy as the median one, or more.
        let p90 = s[n * 9 / 10];
        assert!(p90 / p50 > 1.8 && p90 / p50 < 2.0, "{}", p90 / p50);
    }
}
