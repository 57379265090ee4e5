//! What one model's prediction and a seed ensemble's do alike with an agent's sampled
//! rollouts: the paper protocol's sums (the mean over the samples of ADE / FDE, averaged over
//! agents) and the cut to the first `best_of` samples that best-of-K scores.

use crate::data::{Protocol, Window};
use crate::eval::metrics::{ade, fde};
use crate::geometry::Point;

/// The running sums of the paper protocol over the agents seen so far.
#[derive(Debug, Default)]
pub struct PaperSums {
    ade: f64,
    fde: f64,
    agents: usize,
}

impl PaperSums {
    /// Adds `window`'s agents, each with its sampled rollouts (`samples[agent][sample]`).
    pub fn add(&mut self, window: &Window, samples: &[Vec<Vec<Point>>], protocol: &Protocol) {
        for (agent, paths) in window.agents.iter().zip(samples) {
            let fut = agent.future(protocol);
            let n = paths.len() as f64;
            self.ade += paths.iter().map(|s| ade(s, fut)).sum::<f64>() / n;
            self.fde += paths.iter().map(|s| fde(s, fut)).sum::<f64>() / n;
            self.agents += 1;
        }
    }

    /// The paper protocol's ADE and FDE (m); `None` without an agent.
    pub fn means(&self) -> (Option<f64>, Option<f64>) {
        let mean_of = |s: f64| (self.agents > 0).then(|| s / self.agents as f64);
        (mean_of(self.ade), mean_of(self.fde))
    }
}

/// Every agent's first `best_of` samples.
pub fn keep_best_of(samples: Vec<Vec<Vec<Point>>>, best_of: usize) -> Vec<Vec<Vec<Point>>> {
    samples
        .into_iter()
        .map(|mut v| {
            v.truncate(best_of);
            v
        })
        .collect()
}
