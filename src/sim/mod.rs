//! The crowd simulator (stage: `Scenario` → `Recording`).
//!
//! [`forces`] holds the social-force terms as pure functions, [`route`] the floor fields that
//! route agents around obstacles, [`world`] the rapier2d world and the frozen-state step, and
//! [`dataset`] writes a run as a dataset directory that `bench eval` reads like ETH/UCY.

pub mod contact;
pub mod dataset;
pub mod dwell;
pub mod forces;
pub mod route;
pub mod steer;
pub mod wander;
pub mod waves;
pub mod world;

use serde::Serialize;

use crate::data::{Provenance, Recording, Row};
use crate::scenario::Scenario;
pub use steer::StepMeasure;
pub use world::Simulation;

/// A run that went wrong.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("simulation blew up: agent {agent} at t = {time_s:.2} s: {what}")]
    Blowup {
        agent: i64,
        time_s: f64,
        what: String,
    },
    /// The run finished but its own counts say the physics failed (see [`implausible`]).
    #[error("simulation failed: {0}")]
    Implausible(String),
}

/// Mean walking speed below which a crowd with flows is called frozen, m/s (real crowds walk
/// at 1.1–1.5 m/s on average even counting the people who stand).
pub const FROZEN_BELOW_M_S: f64 = 0.1;

/// Revision of the simulator's output, recorded in every dataset it writes
/// (`provenance.simulator_revision`). Raise it with any change that gives the same scenario and
/// seed other tracks (the forces, the contacts, the arrivals, the recording): `bench run` reuses
/// a synthetic dataset only if its card names this revision as well as the scenario's SHA-256
/// and the crate version, which alone let a changed simulator's caches pass for current.
/// 1: the overlap bound separates bodies to a 1 mm skin ([`contact::SKIN_M`], 2026-12-18);
/// datasets written before name no revision.
pub const REVISION: u64 = 1;

/// Why a finished run cannot be trusted, if it cannot: bodies inside obstacles (the contact
/// solver lost them: f32 precision far from the origin, or forces beyond its range), or a
/// crowd with flows that never moved.
pub fn implausible(stats: &RunStats, speed: &SpeedStats, has_flows: bool) -> Option<String> {
    if stats.obstacle_penetrations > 0 {
        return Some(format!(
            "{} agent-steps inside an obstacle by more than {} m: the contact physics failed \
             (coordinates far from the origin lose f32 precision; forces too strong for the step)",
            stats.obstacle_penetrations, stats.penetration_tol_m
        ));
    }
    if has_flows && stats.spawned > 0 {
        match speed.mean_m_s {
            Some(v) if v < FROZEN_BELOW_M_S => {
                let trapped = if stats.unreachable_flows.is_empty() {
                    String::new()
                } else {
                    format!(
                        " (no walkable route for flows {})",
                        stats.unreachable_flows.join(", ")
                    )
                };
                return Some(format!(
                    "the crowd froze{trapped}: mean speed {v:.4} m/s over {} samples of {} walkers, expected at least {FROZEN_BELOW_M_S} m/s",
                    speed.samples, stats.spawned
                ));
            }
            None => {
                return Some(format!(
                    "{} walkers entered but not one moving sample was recorded",
                    stats.spawned
                ));
            }
            _ => {}
        }
    }
    None
}

/// What a run counted; written into the dataset card.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RunStats {
    /// Walkers that entered (initial ones included).
    pub spawned: u64,
    /// People of the standing groups.
    pub standing: u64,
    /// Stops at a dwell spot (one per walker who stopped).
    #[serde(skip_serializing_if = "is_zero")]
    pub dwells: u64,
    /// Stop-and-go pauses.
    #[serde(skip_serializing_if = "is_zero")]
    pub pauses: u64,
    /// Walkers that reached their destination and left.
    pub finished: u64,
    /// Walkers removed after moving less than 0.5 m in `stuck_after_s`.
    pub stuck: u64,
    /// Initial walkers for whom no free spot was found.
    pub initial_unplaced: u64,
    /// Arrivals still waiting for room at the origin when the run ended.
    pub waiting_at_end: u64,
    /// Agents in the scene at the end.
    pub active_at_end: u64,
    /// Simulation steps and the sum over steps of the agents present.
    pub steps: u64,
    pub agent_steps: u64,
    /// Smallest (centre distance − body radius) to an obstacle over every agent and step, metres
    /// (only obstacles within the repulsion cutoff are measured; `null` if none ever was).
    pub min_clearance_m: Option<f64>,
    /// Agent-steps overlapping an obstacle by more than `penetration_tol_m`.
    pub obstacle_penetrations: u64,
    /// Bodies the overlap bound moved out of an obstacle they had sunk into by more than
    /// `penetration_tol_m` ([`contact::push_out_of_obstacles`]; left out of the card when 0, as
    /// in every file written before it existed).
    #[serde(skip_serializing_if = "is_zero")]
    pub obstacle_push_outs: u64,
    /// Smallest (centre distance − r_i − r_j) over pairs within 2.5 m, metres.
    pub min_pair_gap_m: Option<f64>,
    /// Pair-steps overlapping by more than `penetration_tol_m`.
    pub pairwise_overlaps: u64,
    pub penetration_tol_m: f64,
    /// Flows whose destination cannot be reached from (the middle of) their origin: their
    /// walkers end up stuck.
    pub unreachable_flows: Vec<String>,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl RunStats {
    fn absorb(&mut self, m: &StepMeasure) {
        self.penetration_tol_m = steer::PENETRATION_TOL_M;
        if m.min_clearance_m.is_finite() {
            self.min_clearance_m = Some(
                self.min_clearance_m
                    .map_or(m.min_clearance_m, |c| c.min(m.min_clearance_m)),
            );
        }
        if m.min_pair_gap_m.is_finite() {
            self.min_pair_gap_m = Some(
                self.min_pair_gap_m
                    .map_or(m.min_pair_gap_m, |c| c.min(m.min_pair_gap_m)),
            );
        }
        self.obstacle_penetrations += m.penetrations;
        self.pairwise_overlaps += m.overlaps;
    }
}

/// Walking speeds of the recorded tracks (displacement between consecutive samples / step).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedStats {
    pub samples: usize,
    pub mean_m_s: Option<f64>,
    pub std_m_s: Option<f64>,
    /// 5th, 25th, 50th, 75th, 95th percentiles.
    pub percentiles_m_s: Vec<f64>,
    /// Counts per 0.2 m/s bin: [0, 0.2), [0.2, 0.4), …, the last bin open-ended (≥ 2.4).
    pub histogram_0p2_m_s: Vec<usize>,
}

/// Speed statistics of a recording.
pub fn speed_stats(rec: &Recording) -> SpeedStats {
    let mut v: Vec<f64> = Vec::new();
    for track in rec.tracks().values() {
        for w in track.windows(2) {
            if w[1].0 - w[0].0 == rec.frame_step {
                let d = ((w[1].1[0] - w[0].1[0]).powi(2) + (w[1].1[1] - w[0].1[1]).powi(2)).sqrt();
                v.push(d / rec.dt_s);
            }
        }
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let mean = (n > 0).then(|| v.iter().sum::<f64>() / n as f64);
    let std = mean.map(|m| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64).sqrt());
    let pct = |q: f64| v[((n - 1) as f64 * q).round() as usize];
    let mut hist = vec![0usize; 13];
    for x in &v {
        hist[((x / 0.2).floor() as usize).min(12)] += 1;
    }
    SpeedStats {
        samples: n,
        mean_m_s: mean,
        std_m_s: std,
        percentiles_m_s: if n > 0 {
            [0.05, 0.25, 0.5, 0.75, 0.95].map(pct).to_vec()
        } else {
            Vec::new()
        },
        histogram_0p2_m_s: hist,
    }
}

/// The result of a run: the recording (rows at `record_step_s`, frame step 10) and its stats.
#[derive(Debug, Clone)]
pub struct SimOutput {
    pub recording: Recording,
    pub stats: RunStats,
    pub speed: SpeedStats,
}

/// Simulates a scenario. `progress(step, total)` is called every few steps.
pub fn simulate(sc: &Scenario, progress: &mut dyn FnMut(u64, u64)) -> Result<SimOutput, SimError> {
    finish(sc, Simulation::new(sc).run(progress)?)
}

/// Wraps a finished run's rows and stats into a [`SimOutput`].
pub fn finish(sc: &Scenario, (rows, stats): (Vec<Row>, RunStats)) -> Result<SimOutput, SimError> {
    let mut recording = Recording::new(sc.name.clone(), 10, sc.timing.record_step_s, rows);
    recording.obstacles = sc.obstacles.clone();
    recording.provenance = Provenance {
        source: sc.path.display().to_string(),
        lines: recording.rows.len(),
        sha256: sc.sha256.clone(),
    };
    let speed = speed_stats(&recording);
    if let Some(why) = implausible(&stats, &speed, !sc.flows.is_empty()) {
        return Err(SimError::Implausible(why));
    }
    Ok(SimOutput {
        recording,
        stats,
        speed,
    })
}
