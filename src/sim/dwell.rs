//! Waiting and dwelling: walkers who stop at a spot on their way for a drawn time (a bench, a
//! shop window, a meeting point) and walk on, and stop-and-go pauses wherever they are.
//!
//! A [`Behaviour`] is the plan and the pause clock of one walker. Its random draws come from its
//! own ChaCha8 stream, seeded once per arrival from the simulation's stream, so the members of
//! a walking group (one arrival) decide alike, stop at the same spot for the same time and pause
//! together; a flow without `dwell` and `pauses` draws nothing, and its runs are the bytes they
//! were before these existed. A standing walker is handed to the force step as a standing agent
//! (no floor field, [`super::forces::hold_driving`] about its spot, weak pushes ignored).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp};

use super::forces::{V2, norm};
use crate::scenario::{Flow, Rect};

/// Below this speed a walker who has begun to stand has come to rest and holds where it is, m/s.
pub const SETTLED_BELOW_M_S: f64 = 0.05;

/// What a walker is doing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// Walking to its destination.
    Walk,
    /// Walking to dwell spot `spot` (index into the flow's spots), to stay `stay_s` there.
    ToSpot { spot: usize, stay_s: f64 },
    /// Standing until `until_s`; its spot follows it while it slows down (`settled` false).
    Hold { until_s: f64, settled: bool },
}

/// What the world has to change for a walker after a [`Behaviour::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Nothing.
    Keep,
    /// Walk on to the destination (the flow's floor field).
    Walk,
    /// Stand, holding the spot `home` (no floor field).
    Hold { home: V2 },
}

/// The plan and pause clock of one walker.
#[derive(Debug, Clone)]
pub struct Behaviour {
    pub phase: Phase,
    next_pause_s: f64,
    rng: Option<ChaCha8Rng>,
}

/// A duration drawn log-uniformly from `[min_s, max_s]` with `u` uniform in [0, 1): as many
/// stays between 5 and 10 s as between 10 and 20 s, a long tail without a long mean.
pub fn log_uniform(u: f64, min_s: f64, max_s: f64) -> f64 {
    // Clamped: exp(ln x) may miss x by an ulp, and a fixed duration should be exact.
    (min_s.ln() + u * (max_s.ln() - min_s.ln()))
        .exp()
        .clamp(min_s, max_s)
}

impl Behaviour {
    /// Never stops (the standing groups, who stand throughout anyway).
    pub fn none() -> Behaviour {
        Behaviour {
            phase: Phase::Walk,
            next_pause_s: f64::INFINITY,
            rng: None,
        }
    }

    /// The behaviour of an arrival of `flow` at time `t_s`; `seed` is `None` for a flow without
    /// `dwell` and `pauses` (which then never stops).
    pub fn new(seed: Option<u64>, flow: &Flow, t_s: f64) -> Behaviour {
        let mut b = Behaviour {
            phase: Phase::Walk,
            next_pause_s: f64::INFINITY,
            rng: seed.map(ChaCha8Rng::seed_from_u64),
        };
        if let (Some(d), Some(rng)) = (&flow.dwell, b.rng.as_mut())
            && rng.random::<f64>() < d.fraction
        {
            let spot = rng.random_range(0..d.spots.len());
            let stay_s = log_uniform(rng.random::<f64>(), d.min_s, d.max_s);
            b.phase = Phase::ToSpot { spot, stay_s };
        }
        b.next_pause_s = b.pause_gap(flow).map_or(f64::INFINITY, |g| t_s + g);
        b
    }

    /// The time to the next pause (`None` without pauses).
    fn pause_gap(&mut self, flow: &Flow) -> Option<f64> {
        let (p, rng) = (flow.pauses?, self.rng.as_mut()?);
        Exp::new(p.rate_per_min / 60.0)
            .ok()
            .map(|e| e.sample(rng))
            .filter(|g| g.is_finite())
    }

    /// Whether the walker is standing (its stuck clock stops).
    pub fn holding(&self) -> bool {
        matches!(self.phase, Phase::Hold { .. })
    }

    /// Whether the walker has somewhere to be before its destination: heading for its dwell
    /// spot or standing. Such a walker does not leave on crossing its destination, so a
    /// visitor whose spot lies in the destination (or whose origin is its destination: people
    /// who appear, stand a while and vanish where they stood) stays first.
    pub fn stays(&self) -> bool {
        !matches!(self.phase, Phase::Walk)
    }

    /// Whether the walker is heading for its dwell spot and is inside the spot's square (of
    /// `spots`, the flow's): where its stay begins.
    pub fn at_spot(&self, pos: V2, spots: &[Rect]) -> bool {
        self.spot()
            .and_then(|k| spots.get(k))
            .is_some_and(|r| r.contains(pos))
    }

    /// The dwell spot the walker is heading for, if any.
    pub fn spot(&self) -> Option<usize> {
        match self.phase {
            Phase::ToSpot { spot, .. } => Some(spot),
            _ => None,
        }
    }

    /// Advances the plan at time `t_s` for a walker at `pos` moving at `vel`; `spots` are the
    /// flow's dwell squares.
    pub fn step(&mut self, t_s: f64, pos: V2, vel: V2, flow: &Flow, spots: &[Rect]) -> Action {
        match self.phase {
            Phase::Walk if t_s >= self.next_pause_s => {
                let until_s = t_s + self.pause_length(flow);
                self.next_pause_s = f64::INFINITY;
                self.phase = Phase::Hold {
                    until_s,
                    settled: false,
                };
                Action::Hold { home: pos }
            }
            Phase::ToSpot { stay_s, .. } if self.at_spot(pos, spots) => {
                self.phase = Phase::Hold {
                    until_s: t_s + stay_s,
                    settled: false,
                };
                Action::Hold { home: pos }
            }
            Phase::Hold { until_s, .. } if t_s >= until_s => {
                self.phase = Phase::Walk;
                self.next_pause_s = self.pause_gap(flow).map_or(f64::INFINITY, |g| t_s + g);
                Action::Walk
            }
            Phase::Hold {
                until_s,
                settled: false,
            } => {
                // Slowing down: the spot moves along, so the walker comes to rest where its
                // momentum takes it instead of being pulled back to where it began to stop.
                if norm(vel) < SETTLED_BELOW_M_S {
                    self.phase = Phase::Hold {
                        until_s,
                        settled: true,
                    };
                }
                Action::Hold { home: pos }
            }
            _ => Action::Keep,
        }
    }

    fn pause_length(&mut self, flow: &Flow) -> f64 {
        match (flow.pauses, self.rng.as_mut()) {
            (Some(p), Some(rng)) => log_uniform(rng.random::<f64>(), p.min_s, p.max_s),
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Dwell, Pauses, Region};

    fn flow(dwell: Option<Dwell>, pauses: Option<Pauses>) -> Flow {
        let r = Rect {
            min: [0.0, 0.0],
            max: [1.0, 1.0],
        };
        Flow {
            label: "f".into(),
            origin: Region::Rect(r),
            destination: Region::Rect(r),
            rate_per_min: 1.0,
            initial_count: 0,
            initial_region: r,
            speed_mean_m_s: 1.3,
            speed_std_m_s: 0.0,
            radius_m: 0.2,
            groups: None,
            dwell,
            pauses,
            bursts: None,
        }
    }

    #[test]
    fn log_uniform_spans_the_range_geometrically() {
        assert!((log_uniform(0.0, 5.0, 80.0) - 5.0).abs() < 1e-12);
        assert!((log_uniform(0.5, 5.0, 80.0) - 20.0).abs() < 1e-9);
        assert!((log_uniform(1.0, 5.0, 80.0) - 80.0).abs() < 1e-9);
        assert_eq!(log_uniform(0.3, 7.0, 7.0), 7.0);
    }

    #[test]
    fn a_dweller_stops_in_its_square_settles_and_walks_on() {
        let spot = Rect {
            min: [4.0, 0.0],
            max: [6.0, 2.0],
        };
        let f = flow(
            Some(Dwell {
                fraction: 1.0,
                spots: vec![spot],
                min_s: 10.0,
                max_s: 10.0,
            }),
            None,
        );
        let mut b = Behaviour::new(Some(3), &f, 0.0);
        assert_eq!(
            b.phase,
            Phase::ToSpot {
                spot: 0,
                stay_s: 10.0
            }
        );
        assert_eq!(
            b.step(1.0, [3.0, 1.0], [1.0, 0.0], &f, &[spot]),
            Action::Keep
        );
        // Enters the square: stands where it is, its spot following while it slows.
        let a = b.step(2.0, [4.1, 1.0], [1.0, 0.0], &f, &[spot]);
        assert_eq!(a, Action::Hold { home: [4.1, 1.0] });
        assert!(b.holding());
        let a = b.step(2.5, [4.5, 1.0], [0.3, 0.0], &f, &[spot]);
        assert_eq!(a, Action::Hold { home: [4.5, 1.0] });
        // At rest: the spot stays put.
        assert_eq!(
            b.step(3.0, [4.6, 1.0], [0.01, 0.0], &f, &[spot]),
            Action::Hold { home: [4.6, 1.0] }
        );
        assert_eq!(
            b.step(5.0, [4.6, 1.0], [0.0, 0.0], &f, &[spot]),
            Action::Keep
        );
        // Ten seconds after it stopped it walks on, and never stops again.
        assert_eq!(
            b.step(11.9, [4.6, 1.0], [0.0, 0.0], &f, &[spot]),
            Action::Keep
        );
        assert_eq!(
            b.step(12.0, [4.6, 1.0], [0.0, 0.0], &f, &[spot]),
            Action::Walk
        );
        assert_eq!(
            b.step(13.0, [5.0, 1.0], [1.0, 0.0], &f, &[spot]),
            Action::Keep
        );
    }

    #[test]
    fn pauses_come_and_go_and_a_group_shares_them() {
        let f = flow(
            None,
            Some(Pauses {
                rate_per_min: 6.0,
                min_s: 2.0,
                max_s: 2.0,
            }),
        );
        // (step, started standing) at every change between walking and standing.
        let trace = |seed| {
            let mut b = Behaviour::new(Some(seed), &f, 0.0);
            let mut events = Vec::new();
            for k in 0..3000 {
                let was = b.holding();
                b.step(k as f64 * 0.04, [0.0, 0.0], [0.0, 0.0], &f, &[]);
                if b.holding() != was {
                    events.push((k, b.holding()));
                }
            }
            events
        };
        let a = trace(9);
        // 120 s at 6 a minute: about a dozen pauses, each 2 s (50 steps) from Hold to Walk.
        let starts: Vec<usize> = a.iter().filter(|e| e.1).map(|e| e.0).collect();
        let ends: Vec<usize> = a.iter().filter(|e| !e.1).map(|e| e.0).collect();
        assert!((5..=25).contains(&starts.len()), "{starts:?}");
        for (s, e) in starts.iter().zip(&ends) {
            assert_eq!(e - s, 50);
        }
        assert_eq!(
            a,
            trace(9),
            "one seed, one schedule (group members pause together)"
        );
        assert_ne!(a, trace(10));
    }

    #[test]
    fn a_flow_without_stops_never_stops() {
        let f = flow(None, None);
        let mut b = Behaviour::new(None, &f, 0.0);
        assert_eq!(b.phase, Phase::Walk);
        assert_eq!(b.step(1e6, [0.0, 0.0], [0.0, 0.0], &f, &[]), Action::Keep);
    }
}
