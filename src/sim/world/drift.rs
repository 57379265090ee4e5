//! The per-step passes over every agent besides steering: the wandering drift of walkers'
//! directions ([`crate::sim::wander`]) and the overlap bound ([`crate::sim::contact`]). Split
//! from `world.rs`: the same `Simulation`, its state private to the world module.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{Simulation, rv};
use crate::sim::forces::V2;

impl Simulation<'_> {
    /// Advances every walker's drift by one step, in agent order (deterministic), and sets the
    /// offset its steering reads. Standing agents keep 0 (they hold a spot). With the smooth
    /// drift each walker has its own, companions too: at 6° they drift apart by up to about
    /// 0.8 m in 4 s, which the cohesion term pulls back (a drift shared by a group moved
    /// hotel's calibration to a 6° drift and its CVM error to +24 % of the real one; not
    /// shipped, see the README). By turns a group shares its draws (below).
    pub(super) fn advance_wander(&mut self) {
        let Some(st) = self.wander_step else {
            return;
        };
        // By turns, a walking group's members re-aim together: its first member in agent order
        // draws the step's turn and offset for all, each applies them to its own field's
        // direction. (Drawn each on its own, companions drifted apart and the cohesion term
        // pulled them back at every step: on zara_like, 43.8 % of whose arrivals are pairs,
        // the median turn per step rose from 0.8° to 1.2° at 10° and τ 8 s. One heading held by
        // the whole group was worse: near a dwell spot or the goal a member's own direction
        // differs, and members looped.)
        let mut group_draws: std::collections::HashMap<u32, (f64, f64)> = Default::default();
        for a in &mut self.agents {
            let rng = &mut self.wander_rng;
            if st.by_turns() {
                // By turns the walker needs its field's direction; standing, it holds a spot
                // and aims afresh when it walks on.
                let Some(f) = a.state.field else {
                    (a.wander, a.state.wander_rad) = (None, 0.0);
                    continue;
                };
                let to = crate::sim::forces::sub(
                    self.env.fields[f].waypoint(&self.env.raster, a.state.pos),
                    a.state.pos,
                );
                let field_rad = to[1].atan2(to[0]);
                let mut draw = || {
                    let u = rng.random::<f64>();
                    (StandardNormal.sample(rng), u)
                };
                let (z, u) = match a.state.group {
                    0 => draw(),
                    g => *group_draws.entry(g).or_insert_with(draw),
                };
                let w = st.turn(a.wander, field_rad, z, u);
                a.wander = Some(w);
                a.state.wander_rad = st.turn_offset(w, field_rad);
                continue;
            }
            let w = match a.wander {
                // One normal per step, as before turns existed (these scenes keep their bytes).
                Some(w) => st.advance(w, StandardNormal.sample(rng)),
                None => {
                    let z1 = StandardNormal.sample(rng);
                    st.start(z1, StandardNormal.sample(rng))
                }
            };
            a.wander = Some(w);
            a.state.wander_rad = if a.state.field.is_some() {
                st.angle(w)
            } else {
                0.0
            };
        }
    }

    /// The overlap bound ([`crate::sim::contact`]): bodies moved apart, clear of obstacles and the
    /// bounds.
    pub(super) fn separate_bodies(&mut self) {
        let mut pos: Vec<V2> = Vec::with_capacity(self.agents.len());
        let mut radius = Vec::with_capacity(self.agents.len());
        for a in &self.agents {
            let Some(b) = self.world.bodies.get(a.body) else {
                return;
            };
            let p = b.translation();
            pos.push([p.x as f64, p.y as f64]);
            radius.push(a.state.radius);
        }
        let (env, bounds) = (&self.env, self.sc.bounds);
        let free = |i: usize, p: V2| {
            let r = radius[i];
            p[0] >= bounds.min[0] + r
                && p[1] >= bounds.min[1] + r
                && p[0] <= bounds.max[0] - r
                && p[1] <= bounds.max[1] - r
                && env
                    .near(p)
                    .iter()
                    .all(|&k| env.obstacles[k as usize].distance(p) >= r)
        };
        // A body can have sunk only into an obstacle whose box it reaches: the parry2d query is
        // made for those alone (the boxes once per step), not for every obstacle near it.
        let reach = radius.iter().copied().fold(0.0, f64::max);
        let boxes: Vec<[f64; 4]> = env.obstacles.iter().map(|o| o.bounds()).collect();
        let boundary = |p: V2| {
            env.near(p)
                .iter()
                .filter(|&&k| {
                    let [x0, y0, x1, y1] = boxes[k as usize];
                    p[0] >= x0 - reach
                        && p[0] <= x1 + reach
                        && p[1] >= y0 - reach
                        && p[1] <= y1 + reach
                })
                .map(|&k| env.obstacles[k as usize].boundary_point(p))
                .min_by(|a, b| a.1.total_cmp(&b.1))
        };
        self.stats.obstacle_push_outs += crate::sim::contact::push_out_of_obstacles(
            &mut pos,
            &radius,
            crate::sim::steer::PENETRATION_TOL_M,
            &boundary,
            &free,
        ) as u64;
        // Out of the obstacles first, so that the pairs' separation, which makes no move into
        // an obstacle, also parts a body moved out against a neighbour.
        crate::sim::contact::separate(&mut pos, &radius, crate::sim::contact::SWEEPS, &free);
        for (a, p) in self.agents.iter().zip(&pos) {
            if let Some(b) = self.world.bodies.get_mut(a.body) {
                b.set_translation(rv(*p), true);
            }
        }
    }
}
