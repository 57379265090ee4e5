//! Scoring predictions of windows into one row per (dataset, scene, split, model).
//!
//! Every counted agent of every window is one evaluated sample (one Trajnet++ scene with that
//! agent as primary). Rates are percentages of evaluated agents.

use serde::{Deserialize, Serialize};

use super::metrics::{
    PedCollisionRule, ade, fde, min_ade_fde, path_hits_obstacles, trajnet_collision,
};
use crate::data::{Protocol, Recording, Window};
use crate::geometry::Point;

/// A model's output for one window, as plain arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowPrediction {
    /// Point prediction per agent (window order): `pred` future positions.
    pub mean: Vec<Vec<Point>>,
    /// Optional samples per agent: `samples[agent][k]` is one future of `pred` positions.
    pub samples: Option<Vec<Vec<Vec<Point>>>>,
}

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
    pub windows: usize,
    pub agents: usize,
    pub ade_m: Option<f64>,
    pub fde_m: Option<f64>,
    pub min_ade_m: Option<f64>,
    pub min_fde_m: Option<f64>,
    pub k: Option<usize>,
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
    /// Extra per-model metrics (NLL, sampled protocols), by name.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub extra: std::collections::BTreeMap<String, Option<f64>>,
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
            if path_hits_obstacles(&pred_path, obstacles, ob_bounds, cfg.body_radius_m) {
                t.obstacle += 1;
            }
            if path_hits_obstacles(
                &agent.xy[obs - 1..],
                obstacles,
                ob_bounds,
                cfg.body_radius_m,
            ) {
                t.gt_obstacle += 1;
            }
        }
        if any_col_pred {
            t.windows_col_pred += 1;
        }
    }
    t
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
            extra: Default::default(),
        }
    }
}

fn avg(rows: &[&ScoreRow], f: impl Fn(&ScoreRow) -> Option<f64>) -> Option<f64> {
    let v: Option<Vec<f64>> = rows.iter().map(|r| f(r)).collect();
    v.filter(|v| !v.is_empty())
        .map(|v| v.iter().sum::<f64>() / v.len() as f64)
}

/// The `"average"` row: the unweighted mean of the scene rows' metrics (a metric missing in any
/// scene is missing in the average); `windows` and `agents` are the totals.
pub fn average_row(rows: &[&ScoreRow]) -> ScoreRow {
    let first = rows[0];
    let mut extra = std::collections::BTreeMap::new();
    for key in first.extra.keys() {
        extra.insert(
            key.clone(),
            avg(rows, |r| r.extra.get(key).copied().flatten()),
        );
    }
    ScoreRow {
        dataset: first.dataset.clone(),
        scene: "average".into(),
        split: first.split.clone(),
        model: first.model.clone(),
        windows: rows.iter().map(|r| r.windows).sum(),
        agents: rows.iter().map(|r| r.agents).sum(),
        ade_m: avg(rows, |r| r.ade_m),
        fde_m: avg(rows, |r| r.fde_m),
        min_ade_m: avg(rows, |r| r.min_ade_m),
        min_fde_m: avg(rows, |r| r.min_fde_m),
        k: first.k,
        col_gt_pct: avg(rows, |r| r.col_gt_pct),
        col_pred_pct: avg(rows, |r| r.col_pred_pct),
        obstacle_col_pct: avg(rows, |r| r.obstacle_col_pct),
        gt_obstacle_col_pct: avg(rows, |r| r.gt_obstacle_col_pct),
        gt_col_gt_pct: avg(rows, |r| r.gt_col_gt_pct),
        col_pred_window_pct: avg(rows, |r| r.col_pred_window_pct),
        extra,
    }
}
