//! Scoring predictions of windows into one row per (dataset, scene, split, model).
//!
//! Every counted agent of every window is one evaluated sample (one Trajnet++ scene with that
//! agent as primary). Rates are percentages of evaluated agents.

use serde::{Deserialize, Serialize};

use super::metrics::{
    PedCollisionRule, ade, fde, min_ade_fde, path_hits_obstacles, trajnet_collision,
};
use crate::data::{Protocol, Recording, Window, WindowPrediction};
use crate::geometry::Point;
use crate::model::baselines::constant_velocity;

/// Metric parameters, all recorded in the output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MetricConfig {
    pub protocol: Protocol,
    pub ped_collision: PedCollisionRule,
    /// Body radius of the swept disc for obstacle collisions.
    pub body_radius_m: f64,
}

impl Default for MetricConfig {
    fn default() -> Self {
        MetricConfig {
            protocol: Protocol::default(),
            ped_collision: PedCollisionRule::default(),
            body_radius_m: 0.2,
        }
    }
}

/// One row of the benchmark table. Metric fields are `None` when they do not apply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoreRow {
    pub dataset: String,
    pub scene: String,
    pub split: String,
    pub model: String,
    /// The training preset of the run behind the row (`quick` rows are smoke tests, not
    /// results); `None` for a baseline scored on its own.
    #[serde(default)]
    pub preset: Option<String>,
    pub windows: usize,
    pub agents: usize,
    pub ade_m: Option<f64>,
    pub fde_m: Option<f64>,
    pub min_ade_m: Option<f64>,
    pub min_fde_m: Option<f64>,
    pub k: Option<usize>,
    /// The paper's protocol: per agent the mean ADE / FDE over `paper_samples` sampled
    /// rollouts, then the mean over agents (learned models only).
    #[serde(default)]
    pub paper_ade_m: Option<f64>,
    #[serde(default)]
    pub paper_fde_m: Option<f64>,
    #[serde(default)]
    pub paper_samples: Option<usize>,
    /// Teacher-forced negative log-likelihood of the true next displacement, nats per agent
    /// and predicted step (learned models only).
    #[serde(default)]
    pub nll_nats: Option<f64>,
    /// Col-II: % of agents whose prediction collides with a ground-truth neighbour.
    pub col_gt_pct: Option<f64>,
    /// Col-I: % of agents whose prediction collides with another agent's prediction.
    pub col_pred_pct: Option<f64>,
    /// % of predicted trajectories whose swept disc touches an obstacle.
    pub obstacle_col_pct: Option<f64>,
    /// The same for the ground-truth futures (the floor).
    pub gt_obstacle_col_pct: Option<f64>,
    /// Col-II of the ground truth itself (ground-truth primary vs neighbours: the floor).
    pub gt_col_gt_pct: Option<f64>,
    /// % of windows with at least one Col-I collision.
    pub col_pred_window_pct: Option<f64>,
    /// Obstacle-critical agents: evaluated agents whose constant-velocity continuation of the
    /// observed path hits an obstacle while their ground-truth future does not ([`CRITICAL_RULE`]).
    #[serde(default)]
    pub critical_agents: usize,
    /// Windows with at least one obstacle-critical agent.
    #[serde(default)]
    pub critical_windows: usize,
    /// ADE / FDE of the model's point prediction on the obstacle-critical agents.
    #[serde(default)]
    pub critical_ade_m: Option<f64>,
    #[serde(default)]
    pub critical_fde_m: Option<f64>,
    /// % of the obstacle-critical agents whose prediction touches an obstacle (the ground
    /// truth's rate on them is 0 by definition).
    #[serde(default)]
    pub critical_obstacle_col_pct: Option<f64>,
}

/// The rule behind the obstacle-critical subset, written beside every table that shows it.
pub const CRITICAL_RULE: &str = "obstacle-critical agents: evaluated agents whose constant-velocity continuation of the observed path (the last observed step repeated, swept disc of the body radius) touches an obstacle while their ground-truth future does not: the walker had to steer around something";

/// The sampled-rollout figures of a learned model, attached to its row.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SampledScores {
    pub paper_ade_m: Option<f64>,
    pub paper_fde_m: Option<f64>,
    pub paper_samples: Option<usize>,
    pub nll_nats: Option<f64>,
}

impl ScoreRow {
    /// Attaches a learned model's sampled-rollout figures.
    pub fn with_sampled(mut self, s: SampledScores) -> ScoreRow {
        self.paper_ade_m = s.paper_ade_m;
        self.paper_fde_m = s.paper_fde_m;
        self.paper_samples = s.paper_samples;
        self.nll_nats = s.nll_nats;
        self
    }

    /// The paper-protocol ADE / FDE, falling back to the deterministic figures for models
    /// without samples (the baselines).
    pub fn paper_or_deterministic(&self) -> (Option<f64>, Option<f64>) {
        (
            self.paper_ade_m.or(self.ade_m),
            self.paper_fde_m.or(self.fde_m),
        )
    }

    /// The model label for tables: the name, with the preset when it is `quick` (a smoke test,
    /// never a result).
    pub fn model_label(&self) -> String {
        match self.preset.as_deref() {
            Some("quick") => format!("{} (quick)", self.model),
            _ => self.model.clone(),
        }
    }
}

fn pct(n: usize, d: usize) -> Option<f64> {
    (d > 0).then(|| 100.0 * n as f64 / d as f64)
}

fn mean(s: f64, d: usize) -> Option<f64> {
    (d > 0).then(|| s / d as f64)
}

/// The scored numbers of one (scene, model) before labelling.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    pub windows: usize,
    pub agents: usize,
    sum_ade: f64,
    sum_fde: f64,
    sum_min_ade: f64,
    sum_min_fde: f64,
    k: Option<usize>,
    col_gt: usize,
    col_pred: usize,
    gt_col_gt: usize,
    obstacle: usize,
    gt_obstacle: usize,
    windows_col_pred: usize,
    critical: usize,
    critical_windows: usize,
    critical_ade: f64,
    critical_fde: f64,
    critical_obstacle: usize,
}

/// Scores the predictions of `windows` (cut from `recs`) under `cfg`.
pub fn score(
    recs: &[Recording],
    windows: &[Window],
    preds: &[WindowPrediction],
    cfg: &MetricConfig,
) -> Tally {
    assert_eq!(windows.len(), preds.len(), "one prediction per window");
    let obs = cfg.protocol.obs;
    let bounds: Vec<Vec<[f64; 4]>> = recs
        .iter()
        .map(|r| r.obstacles.iter().map(|o| o.bounds()).collect())
        .collect();
    let mut t = Tally::default();
    for (w, p) in windows.iter().zip(preds) {
        t.windows += 1;
        let pred_frames = &w.frames[obs..];
        let tagged = |xy: &[Point]| -> Vec<(i64, Point)> {
            pred_frames
                .iter()
                .copied()
                .zip(xy.iter().copied())
                .collect()
        };
        let preds_tagged: Vec<Vec<(i64, Point)>> = p.mean.iter().map(|m| tagged(m)).collect();
        // Ground-truth neighbours as Trajnet++ keeps them: everybody seen in the window except
        // those who first appear after the observed part.
        let gt_neigh: Vec<(i64, Vec<(i64, Point)>)> = w
            .agents
            .iter()
            .map(|a| {
                (
                    a.ped,
                    w.frames.iter().copied().zip(a.xy.iter().copied()).collect(),
                )
            })
            .chain(
                w.others
                    .iter()
                    .filter(|o| o.xy[..obs].iter().any(Option::is_some))
                    .map(|o| {
                        (
                            o.ped,
                            w.frames
                                .iter()
                                .zip(&o.xy)
                                .filter_map(|(f, p)| p.map(|p| (*f, p)))
                                .collect(),
                        )
                    }),
            )
            .collect();
        let obstacles = &recs[w.recording].obstacles;
        let ob_bounds = &bounds[w.recording];
        let mut any_col_pred = false;
        let mut any_critical = false;
        for (i, agent) in w.agents.iter().enumerate() {
            t.agents += 1;
            let future = agent.future(&cfg.protocol);
            let mean_pred = &p.mean[i];
            t.sum_ade += ade(mean_pred, future);
            t.sum_fde += fde(mean_pred, future);
            if let Some(samples) = &p.samples {
                let (a, f) = min_ade_fde(&samples[i], future);
                t.sum_min_ade += a;
                t.sum_min_fde += f;
                t.k = Some(samples[i].len());
            }
            let rule = &cfg.ped_collision;
            let others = || gt_neigh.iter().filter(|(ped, _)| *ped != agent.ped);
            if others().any(|(_, track)| trajnet_collision(&preds_tagged[i], track, rule)) {
                t.col_gt += 1;
            }
            let gt_tagged = tagged(future);
            if others().any(|(_, track)| trajnet_collision(&gt_tagged, track, rule)) {
                t.gt_col_gt += 1;
            }
            if preds_tagged
                .iter()
                .enumerate()
                .any(|(j, other)| j != i && trajnet_collision(&preds_tagged[i], other, rule))
            {
                t.col_pred += 1;
                any_col_pred = true;
            }
            // The predicted motion starts at the last observed position.
            let last = agent.xy[obs - 1];
            let pred_path: Vec<Point> = std::iter::once(last)
                .chain(mean_pred.iter().copied())
                .collect();
            let pred_hits =
                path_hits_obstacles(&pred_path, obstacles, ob_bounds, cfg.body_radius_m);
            if pred_hits {
                t.obstacle += 1;
            }
            let gt_hits = path_hits_obstacles(
                &agent.xy[obs - 1..],
                obstacles,
                ob_bounds,
                cfg.body_radius_m,
            );
            if gt_hits {
                t.gt_obstacle += 1;
            }
            if !gt_hits && cvm_hits(agent.observed(&cfg.protocol), obstacles, ob_bounds, cfg) {
                t.critical += 1;
                any_critical = true;
                t.critical_ade += ade(mean_pred, future);
                t.critical_fde += fde(mean_pred, future);
                if pred_hits {
                    t.critical_obstacle += 1;
                }
            }
        }
        if any_col_pred {
            t.windows_col_pred += 1;
        }
        if any_critical {
            t.critical_windows += 1;
        }
    }
    t
}

/// Whether agent `agent` of a window is obstacle-critical ([`CRITICAL_RULE`]) among
/// `obstacles`.
pub fn is_critical(
    agent: &crate::data::AgentTrack,
    obstacles: &[crate::geometry::Obstacle],
    cfg: &MetricConfig,
) -> bool {
    let bounds: Vec<[f64; 4]> = obstacles.iter().map(|o| o.bounds()).collect();
    let obs = cfg.protocol.obs;
    !path_hits_obstacles(&agent.xy[obs - 1..], obstacles, &bounds, cfg.body_radius_m)
        && cvm_hits(agent.observed(&cfg.protocol), obstacles, &bounds, cfg)
}

/// Whether the constant-velocity continuation of `observed` (from its last position) touches an
/// obstacle: the test behind the obstacle-critical subset.
fn cvm_hits(
    observed: &[Point],
    obstacles: &[crate::geometry::Obstacle],
    bounds: &[[f64; 4]],
    cfg: &MetricConfig,
) -> bool {
    let Some(&last) = observed.last() else {
        return false;
    };
    let path: Vec<Point> = std::iter::once(last)
        .chain(constant_velocity(observed, cfg.protocol.pred))
        .collect();
    path_hits_obstacles(&path, obstacles, bounds, cfg.body_radius_m)
}

impl Tally {
    /// The labelled table row.
    pub fn row(&self, dataset: &str, scene: &str, split: &str, model: &str) -> ScoreRow {
        let n = self.agents;
        ScoreRow {
            dataset: dataset.into(),
            scene: scene.into(),
            split: split.into(),
            model: model.into(),
            preset: None,
            windows: self.windows,
            agents: n,
            ade_m: mean(self.sum_ade, n),
            fde_m: mean(self.sum_fde, n),
            min_ade_m: self.k.and(mean(self.sum_min_ade, n)),
            min_fde_m: self.k.and(mean(self.sum_min_fde, n)),
            k: self.k,
            col_gt_pct: pct(self.col_gt, n),
            col_pred_pct: pct(self.col_pred, n),
            obstacle_col_pct: pct(self.obstacle, n),
            gt_obstacle_col_pct: pct(self.gt_obstacle, n),
            gt_col_gt_pct: pct(self.gt_col_gt, n),
            col_pred_window_pct: pct(self.windows_col_pred, self.windows),
            paper_ade_m: None,
            paper_fde_m: None,
            paper_samples: None,
            nll_nats: None,
            critical_agents: self.critical,
            critical_windows: self.critical_windows,
            critical_ade_m: mean(self.critical_ade, self.critical),
            critical_fde_m: mean(self.critical_fde, self.critical),
            critical_obstacle_col_pct: pct(self.critical_obstacle, self.critical),
        }
    }
}

fn avg(rows: &[&ScoreRow], f: impl Fn(&ScoreRow) -> Option<f64>) -> Option<f64> {
    let v: Option<Vec<f64>> = rows.iter().map(|r| f(r)).collect();
    v.filter(|v| !v.is_empty())
        .map(|v| v.iter().sum::<f64>() / v.len() as f64)
}

/// The `"average"` row: the unweighted mean of the scene rows' metrics (a metric missing in any
/// scene is missing in the average); `windows`, `agents` and the critical counts are the totals.
pub fn average_row(rows: &[&ScoreRow]) -> ScoreRow {
    let first = rows[0];
    ScoreRow {
        dataset: first.dataset.clone(),
        scene: "average".into(),
        split: first.split.clone(),
        model: first.model.clone(),
        preset: first.preset.clone(),
        windows: rows.iter().map(|r| r.windows).sum(),
        agents: rows.iter().map(|r| r.agents).sum(),
        ade_m: avg(rows, |r| r.ade_m),
        fde_m: avg(rows, |r| r.fde_m),
        min_ade_m: avg(rows, |r| r.min_ade_m),
        min_fde_m: avg(rows, |r| r.min_fde_m),
        k: first.k,
        paper_ade_m: avg(rows, |r| r.paper_ade_m),
        paper_fde_m: avg(rows, |r| r.paper_fde_m),
        paper_samples: first.paper_samples,
        nll_nats: avg(rows, |r| r.nll_nats),
        col_gt_pct: avg(rows, |r| r.col_gt_pct),
        col_pred_pct: avg(rows, |r| r.col_pred_pct),
        obstacle_col_pct: avg(rows, |r| r.obstacle_col_pct),
        gt_obstacle_col_pct: avg(rows, |r| r.gt_obstacle_col_pct),
        gt_col_gt_pct: avg(rows, |r| r.gt_col_gt_pct),
        col_pred_window_pct: avg(rows, |r| r.col_pred_window_pct),
        critical_agents: rows.iter().map(|r| r.critical_agents).sum(),
        critical_windows: rows.iter().map(|r| r.critical_windows).sum(),
        // Scenes without critical agents have no critical ADE: average over those that have.
        critical_ade_m: avg_present(rows, |r| r.critical_ade_m),
        critical_fde_m: avg_present(rows, |r| r.critical_fde_m),
        critical_obstacle_col_pct: avg_present(rows, |r| r.critical_obstacle_col_pct),
    }
}

fn avg_present(rows: &[&ScoreRow], f: impl Fn(&ScoreRow) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}
