//! Inputs scaled to unit spread (issue 10, "Inputs and normalisation").
//!
//! The graph forecaster's four inputs are vectors in metres of very different sizes: a
//! pedestrian's displacement per 0.4 s step is about half a metre, its position relative to its
//! last observed one a few metres, a neighbour's relative position up to tens of metres, the
//! vector to an obstacle's nearest point at most λ. With
//! [`ForecasterConfig::normalise_inputs`](super::ForecasterConfig::normalise_inputs) each is
//! divided by its spread on the training windows before its embedding, as most trajectory
//! predictors normalise their inputs.
//!
//! The spread is the root mean square per coordinate, `√(Σ (x² + y²) / 2n)` over the inputs the
//! model is fed (present agents, ordered pairs, obstacle edges within λ; the zero displacement of
//! the first frame left out). Training rotates every window by a random angle, so the inputs'
//! mean is zero and the RMS is their standard deviation in every direction. It is measured by
//! `bench train` on the training part only (never val or test), recorded in `run.json`
//! (`input_scale`) and applied by the model ([`super::Forecaster::step`]); outputs stay in
//! metres.

use serde::{Deserialize, Serialize};

use super::ModelError;
use super::batch::{GraphWindow, batch_data};
use crate::data::{Protocol, Recording, Window};

/// At most this many training windows are measured (every k-th one, evenly spread): the
/// spreads of a few thousand windows are stable to a few per cent, and the obstacle vectors cost
/// a nearest-point query per agent, frame and obstacle.
pub const MEASURED_WINDOWS: usize = 2000;

/// The spread of each input, metres (1: not scaled).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputScale {
    /// Displacements `p_t − p_{t−1}` (temporal edges).
    pub disp_m: f64,
    /// Positions relative to the agent's last observed one (node inputs).
    pub node_m: f64,
    /// Neighbours' relative positions `p_u − p_v` (spatial edges).
    pub rel_m: f64,
    /// Vectors to obstacles' nearest points within λ (obstacle edges; 1 without them).
    pub obst_m: f64,
}

/// Running sum of squares of one input.
#[derive(Default)]
struct Rms {
    sum_sq: f64,
    vectors: u64,
}

impl Rms {
    fn add(&mut self, v: &[f32], mask: impl Fn(usize) -> bool) {
        for (k, xy) in v.chunks_exact(2).enumerate() {
            if mask(k) {
                self.sum_sq += f64::from(xy[0]).powi(2) + f64::from(xy[1]).powi(2);
                self.vectors += 1;
            }
        }
    }

    /// The spread, or 1 (no scaling) when nothing was seen or everything was zero.
    fn spread(&self) -> f64 {
        let s = (self.sum_sq / (2.0 * self.vectors as f64)).sqrt();
        if self.vectors > 0 && s.is_finite() && s > 1e-6 {
            s
        } else {
            1.0
        }
    }
}

impl InputScale {
    /// No scaling: every input in metres.
    pub const METRES: InputScale = InputScale {
        disp_m: 1.0,
        node_m: 1.0,
        rel_m: 1.0,
        obst_m: 1.0,
    };

    /// The factors the model multiplies its inputs by: `[disp, node, rel, obst]`.
    pub fn gains(&self) -> [f32; 4] {
        [self.disp_m, self.node_m, self.rel_m, self.obst_m].map(|s| (1.0 / s) as f32)
    }

    /// The spreads of the inputs of `windows` (of `recs`, unrotated) as the model is fed them.
    pub fn measure(
        windows: &[Window],
        recs: &[Recording],
        protocol: &Protocol,
        obstacles: bool,
        lambda_m: f64,
    ) -> Result<InputScale, ModelError> {
        let stride = windows.len().div_ceil(MEASURED_WINDOWS).max(1);
        let (mut disp, mut node, mut rel, mut obst) = (
            Rms::default(),
            Rms::default(),
            Rms::default(),
            Rms::default(),
        );
        for w in windows.iter().step_by(stride) {
            let g = GraphWindow::new(w, recs, protocol, protocol.len(), 0.0)?;
            let d = batch_data(
                std::slice::from_ref(&g),
                obstacles,
                lambda_m,
                protocol,
                protocol.len(),
                false,
            );
            for (t, f) in d.steps.iter().enumerate() {
                if t > 0 {
                    disp.add(&f.disp, |_| true);
                }
                node.add(&f.node, |_| true);
                rel.add(&f.rel, |k| d.pair_mask[k] > 0.0);
                obst.add(&f.obst, |k| f.obst_mask[k] > 0.0);
            }
        }
        Ok(InputScale {
            disp_m: disp.spread(),
            node_m: node.spread(),
            rel_m: rel.spread(),
            obst_m: if obstacles { obst.spread() } else { 1.0 },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{InputScale, Rms};

    #[test]
    fn the_spread_is_the_rms_per_coordinate_over_the_masked_vectors() {
        let mut r = Rms::default();
        // (3, 4) and (0, 0) kept, (100, 100) masked out: √((25 + 0) / 4) = 2.5.
        r.add(&[3.0, 4.0, 100.0, 100.0, 0.0, 0.0], |k| k != 1);
        assert!((r.spread() - 2.5).abs() < 1e-12);
        assert_eq!(Rms::default().spread(), 1.0, "nothing seen: no scaling");
        let mut zero = Rms::default();
        zero.add(&[0.0, 0.0], |_| true);
        assert_eq!(zero.spread(), 1.0, "all zero: no scaling");
    }

    #[test]
    fn gains_invert_the_spreads() {
        let s = InputScale {
            disp_m: 0.5,
            node_m: 2.0,
            rel_m: 4.0,
            obst_m: 1.0,
        };
        assert_eq!(s.gains(), [2.0, 0.5, 0.25, 1.0]);
        assert_eq!(InputScale::METRES.gains(), [1.0; 4]);
    }
}
