//! Helpers of the model and train tests: hand-made recordings and windows.

use crowdbench::data::{
    AgentTrack, Protocol, Recording, Row, Window, WindowPrediction, windows_of,
};
use crowdbench::geometry::{Geometry, Obstacle, ObstacleKind, Point};
use crowdbench::model::predict::{PredictConfig, Predictions, predict};
use crowdbench::model::{ModelName, backend};
use crowdbench::train::{Preset, TrainConfig};

/// A disc obstacle.
pub fn disc(center: Point, radius_m: f64) -> Obstacle {
    Obstacle::new(
        ObstacleKind::LampPost,
        "post".into(),
        Geometry::Disc { center, radius_m },
        None,
    )
}

/// A recording with no rows (windows are built by hand) and the given obstacles.
pub fn empty_recording(obstacles: Vec<Obstacle>) -> Recording {
    let mut r = Recording::new("hand".into(), 10, 0.4, Vec::new());
    r.obstacles = obstacles;
    r
}

/// A window of `n` agents walking straight lines (agent `i` starts at `(0, i)` with velocity
/// `(0.4 + 0.05 i, 0.02 i)` metres per step).
pub fn straight_window(n: usize) -> Window {
    Window {
        recording: 0,
        frames: (0..20).map(|f| f * 10).collect(),
        agents: (0..n)
            .map(|i| AgentTrack {
                ped: i as i64,
                xy: (0..20)
                    .map(|t| {
                        let t = t as f64;
                        [(0.4 + 0.05 * i as f64) * t, i as f64 + 0.02 * i as f64 * t]
                    })
                    .collect(),
            })
            .collect(),
        others: Vec::new(),
    }
}

/// A small synthetic recording: `peds` pedestrians crossing a 10 m square in two directions,
/// entering one after another, with a gentle curve; deterministic.
pub fn synthetic_recording(name: &str, peds: usize, frames: i64, seed: u64) -> Recording {
    let mut rows = Vec::new();
    for p in 0..peds {
        let start = (p as i64 * 3) % (frames / 2).max(1);
        let dir = if p % 2 == 0 { 1.0 } else { -1.0 };
        let lane = ((p as u64 * 7 + seed) % 10) as f64;
        let speed = 0.45 + 0.03 * ((p as u64 + seed) % 5) as f64;
        for k in 0..(frames - start).min(40) {
            let t = k as f64;
            let x = if dir > 0.0 {
                t * speed
            } else {
                12.0 - t * speed
            };
            let y = lane + 0.4 * (t * 0.15).sin() * dir;
            rows.push(Row {
                frame: (start + k) * 10,
                ped: p as i64,
                x,
                y,
            });
        }
    }
    let mut r = Recording::new(name.into(), 10, 0.4, rows);
    r.provenance.sha256 = format!("synthetic-{name}-{seed}");
    r.obstacles = vec![disc([6.0, 5.0], 0.5)];
    r
}

/// Per predicted step, the mean over every agent and sample of the squared distance between a
/// sampled rollout and `reference` (`[window][agent][step]`, e.g. the mean rollout or CVM's).
pub fn sample_spread_by_step(
    preds: &[WindowPrediction],
    reference: &[Vec<Vec<Point>>],
) -> Vec<f64> {
    let mut sum = [0.0; 12];
    let mut count = 0usize;
    for (w, r) in preds.iter().zip(reference) {
        for (agent, ra) in w.samples.as_ref().expect("samples").iter().zip(r) {
            for s in agent {
                for (k, (x, y)) in s.iter().zip(ra).enumerate() {
                    sum[k] += (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2);
                }
                count += 1;
            }
        }
    }
    sum.iter().map(|s| s / count as f64).collect()
}

/// A freshly initialised `model` (the `quick` sizes) predicting a small synthetic scene (8
/// walkers, 40 frames) under `pc`; also returns the recordings and windows, for references.
pub fn untrained_predictions(
    model: ModelName,
    pc: &PredictConfig,
) -> (Predictions, Vec<Recording>, Vec<Window>) {
    let dev = backend::device();
    let p = Protocol::default();
    let recs = vec![synthetic_recording("cv", 8, 40, 5)];
    let windows = windows_of(&recs, &p);
    let cfg = TrainConfig::preset(Preset::Quick, model).expect("learned");
    let fm = cfg.forecaster.init(&dev);
    let out = predict(&fm, &cfg.forecaster, &recs, &windows, &p, pc, &dev).expect("predict");
    (out, recs, windows)
}
