//! Trajnet++ ndjson output, so our numbers can be checked with Trajnet++'s own evaluator.
//!
//! Per recording two files with the same name: the ground truth (`{"scene": …}` rows, one per
//! evaluated agent, then `{"track": …}` rows of every observation in an evaluated window) and
//! the predictions (the same scene rows, then for each scene the predicted rows of its primary
//! and of the window's other agents, with `prediction_number` (0 = the point prediction,
//! 1…K = samples) and `scene_id`). Scene ids count the (window, agent) pairs in evaluation order.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use crate::data::WindowPrediction;
use crate::data::{Protocol, Recording, Window};

/// The two ndjson texts for the windows of one recording.
pub struct TrajnetFiles {
    pub ground_truth: String,
    pub predictions: String,
}

fn track(out: &mut String, f: i64, p: i64, x: f64, y: f64, pred: Option<(usize, usize)>) {
    match pred {
        None => {
            let _ = writeln!(
                out,
                r#"{{"track": {{"f": {f}, "p": {p}, "x": {x}, "y": {y}}}}}"#
            );
        }
        Some((k, sid)) => {
            let _ = writeln!(
                out,
                r#"{{"track": {{"f": {f}, "p": {p}, "x": {x}, "y": {y}, "prediction_number": {k}, "scene_id": {sid}}}}}"#
            );
        }
    }
}

/// Builds the ndjson of `windows` (all cut from `rec`) and their predictions.
pub fn trajnet_ndjson(
    rec: &Recording,
    windows: &[(&Window, &WindowPrediction)],
    protocol: &Protocol,
) -> TrajnetFiles {
    let fps = 1.0 / rec.dt_s;
    let mut scenes = String::new();
    let mut preds = String::new();
    let mut frames: BTreeSet<i64> = BTreeSet::new();
    let mut sid = 0usize;
    for (w, p) in windows {
        frames.extend(w.frames.iter().copied());
        let pred_frames = &w.frames[protocol.obs..];
        for agent in &w.agents {
            let _ = writeln!(
                scenes,
                r#"{{"scene": {{"id": {sid}, "p": {}, "s": {}, "e": {}, "fps": {fps}}}}}"#,
                agent.ped,
                w.frames[0],
                w.frames[w.frames.len() - 1]
            );
            // Primary first, then the other agents of the window (for Col-I).
            let order = w
                .agents
                .iter()
                .position(|a| a.ped == agent.ped)
                .into_iter()
                .chain((0..w.agents.len()).filter(|j| w.agents[*j].ped != agent.ped));
            for j in order {
                let ped = w.agents[j].ped;
                for (f, xy) in pred_frames.iter().zip(&p.mean[j]) {
                    track(&mut preds, *f, ped, xy[0], xy[1], Some((0, sid)));
                }
                if let Some(samples) = &p.samples {
                    for (k, s) in samples[j].iter().enumerate() {
                        for (f, xy) in pred_frames.iter().zip(s) {
                            track(&mut preds, *f, ped, xy[0], xy[1], Some((k + 1, sid)));
                        }
                    }
                }
            }
            sid += 1;
        }
    }
    let mut gt = scenes.clone();
    for r in rec.rows.iter().filter(|r| frames.contains(&r.frame)) {
        track(&mut gt, r.frame, r.ped, r.x, r.y, None);
    }
    TrajnetFiles {
        ground_truth: gt,
        predictions: scenes + &preds,
    }
}
