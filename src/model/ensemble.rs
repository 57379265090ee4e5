//! A seed ensemble: K checkpoints of one model and config that differ only in the training seed
//! (weight initialisation, shuffling, rotations), predicting together.
//!
//! - The point prediction is the mean, step by step, of the members' mean rollouts: the
//!   ensemble's deterministic prediction, which ADE/FDE and the collision rates score.
//! - Its samples are the mixture of the members' distributions: sample `k` of an agent is
//!   sample `k` of member `k mod K` (each member draws as its preset says; with around-the-mean
//!   sampling every member draws its `z_k` from the same seeded stream, so taking a different
//!   `k` from each member keeps the mixture's samples independent). The paper protocol is the
//!   mean over the `samples` mixture samples, best-of-K the first `best_of` of them, as for one
//!   model. Where K does not divide those counts the first members give one sample more (K = 3:
//!   10 each of 30, best-of-20 from 7, 7 and 6), so the members' order matters to the sampled
//!   figures, not to the mean; an evaluation refuses more members than `best_of`
//!   (`pipeline::predictor::max_members`).
//! - No NLL: the mixture's density is not the mean of the members' densities' logs, and the
//!   teacher-forced NLL of one member says nothing about the others.
//!
//! Why an ensemble: one run of a CV-origin head scores within a few millimetres of constant
//! velocity, and which side of it depends on the seed; averaging K draws lowers the part of the
//! error that comes from the draw (README, "Seed ensembles").

use super::ModelError;
use super::predict::Predictions;
use super::sampled::{PaperSums, keep_best_of};
use crate::data::{Protocol, Window, WindowPrediction};
use crate::geometry::Point;

/// The ensemble of `members`' predictions of the same windows. Each member must keep all its
/// samples (predicted with `best_of` equal to its `samples`); the result keeps the first
/// `best_of` mixture samples per agent.
pub fn combine(
    members: &[Predictions],
    windows: &[Window],
    protocol: &Protocol,
    best_of: usize,
) -> Result<Predictions, ModelError> {
    let Some(first) = members.first() else {
        return Err(ModelError::Tensor("an ensemble of no members".into()));
    };
    let k = members.len();
    if let Some(m) = members
        .iter()
        .find(|m| m.windows.len() != first.windows.len() || m.samples != first.samples)
    {
        return Err(ModelError::Tensor(format!(
            "ensemble members disagree: {} windows with {} samples against {} with {}",
            m.windows.len(),
            m.samples,
            first.windows.len(),
            first.samples
        )));
    }
    let samples = first.samples;
    let mut paper = PaperSums::default();
    let mut out = Vec::with_capacity(first.windows.len());
    for (wi, window) in windows.iter().enumerate().take(first.windows.len()) {
        let mean = average_paths(members.iter().map(|m| &m.windows[wi].mean[..]).collect());
        let mixture = (samples > 0)
            .then(|| {
                (0..mean.len())
                    .map(|a| {
                        (0..samples)
                            .map(|s| {
                                let member = &members[s % k].windows[wi];
                                member.samples.as_ref().and_then(|v| v[a].get(s).cloned())
                            })
                            .collect::<Option<Vec<Vec<Point>>>>()
                    })
                    .collect::<Option<Vec<_>>>()
            })
            .flatten();
        if samples > 0 && mixture.is_none() {
            return Err(ModelError::Tensor(format!(
                "ensemble member of window {wi} kept fewer than its {samples} samples (predict with best_of = samples)"
            )));
        }
        if let Some(mix) = &mixture {
            paper.add(window, mix, protocol);
        }
        out.push(WindowPrediction {
            mean,
            samples: mixture.map(|m| keep_best_of(m, best_of)),
        });
    }
    let (paper_ade_m, paper_fde_m) = paper.means();
    Ok(Predictions {
        windows: out,
        paper_ade_m,
        paper_fde_m,
        samples,
    })
}

/// The step-by-step mean of several predictions of the same agents (`[member][agent][step]`).
fn average_paths(members: Vec<&[Vec<Point>]>) -> Vec<Vec<Point>> {
    let k = members.len() as f64;
    let first = members[0];
    (0..first.len())
        .map(|a| {
            (0..first[a].len())
                .map(|t| {
                    let sum = members.iter().fold([0.0, 0.0], |acc, m| {
                        [acc[0] + m[a][t][0], acc[1] + m[a][t][1]]
                    });
                    [sum[0] / k, sum[1] / k]
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prediction(mean: f64, samples: &[f64]) -> Predictions {
        let path = |y: f64| vec![[0.0, y]; 2];
        Predictions {
            windows: vec![WindowPrediction {
                mean: vec![path(mean)],
                samples: Some(vec![samples.iter().map(|&y| path(y)).collect()]),
            }],
            paper_ade_m: None,
            paper_fde_m: None,
            samples: samples.len(),
        }
    }

    fn window() -> Window {
        // One agent whose two future positions are both at y = 0 (obs 1, pred 2).
        Window {
            recording: 0,
            frames: vec![0, 1, 2],
            agents: vec![crate::data::windows::AgentTrack {
                ped: 1,
                xy: vec![[0.0, 0.0]; 3],
            }],
            others: vec![],
        }
    }

    #[test]
    fn the_mean_is_averaged_and_the_samples_are_mixed_member_by_member() {
        let protocol = Protocol { obs: 1, pred: 2 };
        let members = [
            prediction(1.0, &[10.0, 11.0, 12.0, 13.0]),
            prediction(3.0, &[20.0, 21.0, 22.0, 23.0]),
        ];
        let e = combine(&members, &[window()], &protocol, 3).unwrap();
        assert_eq!(e.windows[0].mean, vec![vec![[0.0, 2.0]; 2]]);
        let ys: Vec<f64> = e.windows[0].samples.as_ref().unwrap()[0]
            .iter()
            .map(|s| s[0][1])
            .collect();
        // Sample k from member k mod 2, truncated to best_of 3.
        assert_eq!(ys, vec![10.0, 21.0, 12.0]);
        // Paper protocol over all four mixture samples: (10 + 21 + 12 + 23) / 4.
        assert!((e.paper_ade_m.unwrap() - 16.5).abs() < 1e-12);
        assert_eq!(e.samples, 4);
    }

    #[test]
    fn members_of_different_windows_are_refused() {
        let mut other = prediction(0.0, &[0.0]);
        other.windows.push(other.windows[0].clone());
        let e = combine(
            &[prediction(0.0, &[0.0]), other],
            &[window()],
            &Protocol::default(),
            1,
        );
        assert!(e.is_err());
    }
}
