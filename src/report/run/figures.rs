//! The figures of a run report, drawn from the report and the data behind it:
//!
//! - `scene_synthetic` / `scene_real`: each scene's obstacles with every track over them;
//! - `windows_synthetic` / `windows_real`: the windows where H-H and H-H-O differ most near an
//!   obstacle (each model trained on the dataset it is tested on): observed path, ground truth
//!   and both predictions (our version of the paper's Figure 3);
//! - `metrics`: ADE, FDE and the obstacle-collision rate per model, real beside synthetic;
//! - `training`: the training NLL and validation ADE of every run, per epoch;
//! - `crowd`: histograms of walking speed and turning rate, real over synthetic.

use std::path::Path;

use serde_json::json;

use super::{RunReport, Side};
use crate::data::prediction::PointPredictions;
use crate::data::stats::{CrowdStats, compare, crowd_stats};
use crate::data::{Recording, WindowSet};
use crate::geometry::{Obstacle, Point};
use crate::model::ModelName;
use crate::report::ReportError;
use crate::report::figures::bars::{BarPanel, GroupedBars};
use crate::report::figures::curves::{Curve, CurvePanel, Curves};
use crate::report::figures::hist::{HistPanel, Histograms};
use crate::report::figures::scene::{PredictionPanels, SceneTracks, WindowPanel, track_pieces};
use crate::report::figures::{FigureFile, REAL, SYNTHETIC, model_color, render};

/// The data the figures are drawn from (not part of `report.json`).
pub struct FigureData {
    /// Every part of the synthetic dataset (the whole simulated recording).
    pub synthetic_full: Vec<Recording>,
    /// The real scene's test recordings.
    pub real_full: Vec<Recording>,
    /// The two test sets, `[synthetic, real]`.
    pub sets: [WindowSet; 2],
    pub means: Vec<Predicted>,
    /// Crowd statistics `[synthetic, real]`.
    pub stats: [CrowdStats; 2],
}

/// The point predictions of one (model, trained on, tested on).
pub struct Predicted {
    pub model: ModelName,
    pub trained_on: Option<Side>,
    pub test: Side,
    pub means: PointPredictions,
}

/// The crowd statistics of both sides and their distances, for `report.json`.
pub fn crowd_stats_pair(synthetic: &[Recording], real: &[Recording]) -> [CrowdStats; 2] {
    [crowd_stats(synthetic), crowd_stats(real)]
}

/// `{"synthetic": …, "real": …, "distances": […]}` (distances: Wasserstein-1 and its ratio to
/// the real spread, per statistic).
pub fn crowd_stats_json(stats: &[CrowdStats; 2]) -> serde_json::Value {
    json!({
        "synthetic": stats[0],
        "real": stats[1],
        "distances": compare(&stats[1], &stats[0]),
    })
}

fn obstacles_of(recs: &[Recording]) -> &[Obstacle] {
    recs.first().map(|r| r.obstacles.as_slice()).unwrap_or(&[])
}

fn means_of(data: &FigureData, model: ModelName, side: Side) -> Option<&PointPredictions> {
    data.means
        .iter()
        .find(|p| p.model == model && p.trained_on == Some(side) && p.test == side)
        .map(|p| &p.means)
}

fn mean_gap(a: &[Point], b: &[Point]) -> f64 {
    let n = a.len().min(b.len()).max(1) as f64;
    a.iter()
        .zip(b)
        .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt())
        .sum::<f64>()
        / n
}

/// Which agents a prediction figure picks from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pool {
    /// Obstacle-critical agents (the constant-velocity continuation hits an obstacle, the
    /// ground truth does not).
    Critical,
    /// Agents whose ground truth or predictions pass within 1 m of an obstacle.
    Near,
    /// Every agent (no agent comes near an obstacle).
    All,
}

/// Up to `k` agents (distinct windows and pedestrians) where the two models' predictions differ
/// most, from
/// the first pool that has any: the obstacle-critical agents, else those passing within 1 m of
/// an obstacle, else all; `(window, agent, gap)`.
pub fn select_windows(
    set: &WindowSet,
    a: &[Vec<Vec<Point>>],
    b: &[Vec<Vec<Point>>],
    k: usize,
) -> (Vec<(usize, usize, f64)>, Pool) {
    let cfg = crate::eval::MetricConfig::default();
    let mut pools: [Vec<(usize, usize, f64)>; 3] = Default::default();
    for (wi, w) in set.windows.iter().enumerate() {
        let obstacles = &set.recordings[w.recording].obstacles;
        let (Some(pa), Some(pb)) = (a.get(wi), b.get(wi)) else {
            continue;
        };
        for (ai, agent) in w.agents.iter().enumerate() {
            let (Some(x), Some(y)) = (pa.get(ai), pb.get(ai)) else {
                continue;
            };
            let c = (wi, ai, mean_gap(x, y));
            pools[2].push(c);
            let near = agent
                .future(&set.protocol)
                .iter()
                .chain(x)
                .chain(y)
                .any(|p| obstacles.iter().any(|o| o.distance(*p) <= 1.0));
            if near {
                pools[1].push(c);
            }
            if crate::eval::score::is_critical(agent, obstacles, &cfg) {
                pools[0].push(c);
            }
        }
    }
    let which = pools.iter().position(|p| !p.is_empty()).unwrap_or(2);
    let pool_kind = [Pool::Critical, Pool::Near, Pool::All][which];
    let mut pool = std::mem::take(&mut pools[which]);
    // Largest gap first; ties by position, so the choice is deterministic.
    pool.sort_by(|p, q| q.2.total_cmp(&p.2).then((p.0, p.1).cmp(&(q.0, q.1))));
    let mut out: Vec<(usize, usize, f64)> = Vec::new();
    for c in pool {
        if out.len() == k {
            break;
        }
        // Distinct windows and distinct pedestrians (consecutive windows of one walker are
        // nearly the same picture).
        let who = |x: &(usize, usize, f64)| {
            let w = &set.windows[x.0];
            (w.recording, w.agents[x.1].ped)
        };
        if out.iter().all(|o| o.0 != c.0 && who(o) != who(&c)) {
            out.push(c);
        }
    }
    (out, pool_kind)
}

fn windows_figure(
    dir: &Path,
    data: &FigureData,
    side: Side,
    report: &RunReport,
) -> Result<Option<FigureFile>, ReportError> {
    let set = &data.sets[if side == Side::Synthetic { 0 } else { 1 }];
    let (Some(hh), Some(hho)) = (
        means_of(data, ModelName::Hh, side),
        means_of(data, ModelName::Hho, side),
    ) else {
        return Ok(None);
    };
    let (chosen, pool) = select_windows(set, hh, hho, 3);
    if chosen.is_empty() {
        return Ok(None);
    }
    let obs = set.protocol.obs;
    let panels: Vec<WindowPanel> = chosen
        .iter()
        .map(|&(wi, ai, gap)| {
            let w = &set.windows[wi];
            let agent = &w.agents[ai];
            let last = agent.xy[obs - 1];
            let others: Vec<Vec<Point>> = w
                .agents
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != ai)
                .map(|(_, a)| a.xy.clone())
                .chain(
                    w.others
                        .iter()
                        .map(|o| o.xy.iter().flatten().copied().collect()),
                )
                .collect();
            WindowPanel {
                title: format!(
                    "{} frame {}, ped {} (gap {:.2} m)",
                    set.recordings[w.recording].name,
                    w.frames[obs - 1],
                    agent.ped,
                    gap
                ),
                center: last,
                half_extent_m: 4.0,
                observed: agent.observed(&set.protocol).to_vec(),
                truth: agent.future(&set.protocol).to_vec(),
                predictions: vec![
                    ("H-H".into(), model_color("hh"), hh[wi][ai].clone()),
                    ("H-H-O".into(), model_color("hho"), hho[wi][ai].clone()),
                ],
                others,
            }
        })
        .collect();
    let stem = format!("windows_{}", side.name());
    let title = format!(
        "{}: where H-H and H-H-O differ most{} (trained and tested on {})",
        set.scene,
        match pool {
            Pool::Critical => " on obstacle-critical agents",
            Pool::Near => " near an obstacle",
            Pool::All => "",
        },
        side.name()
    );
    let plot = PredictionPanels {
        title: title.clone(),
        obstacles: obstacles_of(&set.recordings),
        panels,
    };
    render(&plot, dir, &stem)?;
    Ok(Some(FigureFile {
        stem,
        title,
        caption: format!(
            "The {} test windows where the deterministic H-H and H-H-O predictions are furthest apart (mean distance over the 12 steps){}; 8 m squares around the last observed position. {}",
            chosen.len(),
            match pool {
                Pool::Critical =>
                    ", among the obstacle-critical agents (constant velocity would hit an obstacle, the walker did not)",
                Pool::Near =>
                    ", among agents whose ground truth or predictions pass within 1 m of an obstacle (no obstacle-critical agent in this test set)",
                Pool::All => " (no agent comes within 1 m of an obstacle, so among all agents)",
            },
            if report.is_quick() {
                "Preset quick: smoke-test models."
            } else {
                ""
            }
        ),
    }))
}

fn scene_figure(
    dir: &Path,
    recs: &[Recording],
    side: Side,
    name: &str,
) -> Result<FigureFile, ReportError> {
    let stem = format!("scene_{}", side.name());
    let title = format!("{name} ({}): obstacles and every track", side.name());
    let plot = SceneTracks {
        title: title.clone(),
        obstacles: obstacles_of(recs),
        tracks: track_pieces(recs),
    };
    render(&plot, dir, &stem)?;
    Ok(FigureFile {
        stem,
        title,
        caption: format!(
            "Every track of the {} data used for the crowd statistics ({} recording{}), one colour per pedestrian, over the obstacles in their real shapes.",
            side.name(),
            recs.len(),
            if recs.len() == 1 { "" } else { "s" }
        ),
    })
}

fn metrics_figure(dir: &Path, report: &RunReport) -> Result<FigureFile, ReportError> {
    let models: Vec<String> = report.provenance.models.clone();
    // Each learned model trained on the side it is tested on; baselines as they are.
    let native = |m: &str, test: Side| {
        let trained = ModelName::EVERY
            .iter()
            .find(|x| x.name() == m)
            .filter(|x| x.is_learned())
            .map(|_| test);
        report.row(m, trained, test)
    };
    let mut cats = models.clone();
    cats.push("ground truth".into());
    let values = |f: fn(&crate::eval::ScoreRow) -> Option<f64>, gt: bool| {
        Side::BOTH.map(|side| {
            let mut v: Vec<Option<f64>> =
                models.iter().map(|m| native(m, side).and_then(f)).collect();
            if gt {
                v.push(
                    report
                        .rows
                        .iter()
                        .find(|r| r.test == side)
                        .and_then(|r| r.row.gt_obstacle_col_pct),
                );
            }
            v
        })
    };
    let series = |v: [Vec<Option<f64>>; 2]| {
        let [s, r] = v;
        vec![
            ("synthetic test".to_string(), SYNTHETIC, s),
            ("real test".to_string(), REAL, r),
        ]
    };
    let plot = GroupedBars {
        title: format!(
            "{}: each model trained and tested on the same side{}",
            report.title,
            if report.is_quick() {
                " (quick: smoke test)"
            } else {
                ""
            }
        ),
        panels: vec![
            BarPanel {
                y_label: "ADE (m)".into(),
                categories: models.clone(),
                series: series(values(|r| r.ade_m, false)),
            },
            BarPanel {
                y_label: "FDE (m)".into(),
                categories: models.clone(),
                series: series(values(|r| r.fde_m, false)),
            },
            BarPanel {
                y_label: "obstacle collisions (% of trajectories)".into(),
                categories: cats,
                series: series(values(|r| r.obstacle_col_pct, true)),
            },
        ],
    };
    let stem = "metrics".to_string();
    render(&plot, dir, &stem)?;
    Ok(FigureFile {
        stem,
        title: "ADE, FDE and obstacle collisions, synthetic beside real".into(),
        caption: "Deterministic predictions; learned models trained on the side they are tested on; the last group of the obstacle panel is the ground truth's own rate (the floor).".into(),
    })
}

fn training_figure(dir: &Path, report: &RunReport) -> Result<Option<FigureFile>, ReportError> {
    if report.runs.is_empty() {
        return Ok(None);
    }
    let curves = |val: bool| -> Vec<Curve> {
        report
            .runs
            .iter()
            .map(|r| {
                let pts = r
                    .history
                    .iter()
                    .filter_map(|e| {
                        let y = if val { e.val_ade_m } else { Some(e.train_nll) };
                        y.map(|y| (e.epoch as f64, y))
                    })
                    .collect();
                Curve {
                    label: format!("{} on {}", r.model, r.trained_on.name()),
                    color: model_color(&r.model),
                    dashed: r.trained_on == Side::Real,
                    points: pts,
                }
            })
            .collect()
    };
    let plot = Curves {
        title: format!(
            "Training runs ({}): solid = synthetic, dashed = real",
            report.provenance.preset
        ),
        panels: vec![
            CurvePanel {
                x_label: "epoch".into(),
                integer_x: true,
                y_label: "training NLL (nats per agent and step)".into(),
                curves: curves(false),
            },
            CurvePanel {
                x_label: "epoch".into(),
                integer_x: true,
                y_label: "validation ADE (m, deterministic rollout)".into(),
                curves: curves(true),
            },
        ],
    };
    let stem = "training".to_string();
    render(&plot, dir, &stem)?;
    Ok(Some(FigureFile {
        stem,
        title: "Training and validation curves".into(),
        caption: "Per epoch: the mean training NLL of the epoch's batches, and the validation ADE of the deterministic rollout on the validation windows (the best epoch's weights are the ones evaluated).".into(),
    }))
}

fn crowd_figure(dir: &Path, data: &FigureData) -> Result<FigureFile, ReportError> {
    let panel = |name: &str, label: &str, edges: Vec<f64>| {
        let series = [
            (&data.stats[1], "real", REAL),
            (&data.stats[0], "synthetic", SYNTHETIC),
        ]
        .into_iter()
        .filter_map(|(s, l, c)| {
            s.get(name).map(|st| {
                let h = st.histogram(&edges);
                (
                    l.to_string(),
                    c,
                    h.shares().iter().map(|x| 100.0 * x).collect(),
                )
            })
        })
        .collect();
        HistPanel {
            x_label: label.into(),
            edges,
            series,
        }
    };
    let plot = Histograms {
        title: "Crowd statistics: real over synthetic".into(),
        panels: vec![
            panel(
                "speed_m_s",
                "walking speed (m/s)",
                (0..=25).map(|i| i as f64 * 0.1).collect(),
            ),
            panel(
                "turn_deg",
                "turning per 0.4 s step (degrees)",
                (0..=30).map(|i| i as f64 * 2.0).collect(),
            ),
        ],
    };
    let stem = "crowd".to_string();
    render(&plot, dir, &stem)?;
    Ok(FigureFile {
        stem,
        title: "Speed and turning rate, real over synthetic".into(),
        caption: "Shares of samples per bin (samples beyond the last bin are counted in the shares' total but not drawn); the rules of both statistics are in the crowd-statistics table.".into(),
    })
}

/// Draws every figure into `dir`; returns what was drawn, in the report's order.
pub fn draw_all(
    dir: &Path,
    report: &RunReport,
    data: &FigureData,
) -> Result<Vec<FigureFile>, ReportError> {
    let mut out = vec![
        scene_figure(
            dir,
            &data.synthetic_full,
            Side::Synthetic,
            &report.scenario.name,
        )?,
        scene_figure(
            dir,
            &data.real_full,
            Side::Real,
            &report.scenario.real_scene,
        )?,
    ];
    for side in Side::BOTH {
        out.extend(windows_figure(dir, data, side, report)?);
    }
    out.push(metrics_figure(dir, report)?);
    out.extend(training_figure(dir, report)?);
    out.push(crowd_figure(dir, data)?);
    out.extend(super::draws_figure::figure(dir, report)?);
    Ok(out)
}
