//! An LSTM cell built from one `Linear` layer, and seeded initialisers.
//!
//! `burn::nn::Lstm` runs whole sequences and has no single-step cell; the graph forecaster
//! updates every edge and node one frame at a time (the spatial edges depend on the previous
//! frame's prediction during rollout), so the cell is written here: one matmul over
//! `[x, h]` gives the four gates.
//!
//! Weights are drawn from a ChaCha RNG seeded by the config (never burn's global RNG), so the
//! same seed gives bit-identical initial weights whatever else runs in the process.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::sigmoid;
use burn::tensor::{Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::backend::Device;

/// A `Linear` layer `[.., d_in] → [.., d_out]` with weights and bias uniform in
/// `±1/√d_in` (PyTorch's default bound), drawn from `rng`.
pub fn linear(rng: &mut ChaCha8Rng, d_in: usize, d_out: usize, device: &Device) -> Linear {
    let bound = 1.0 / (d_in.max(1) as f32).sqrt();
    linear_bound(rng, d_in, d_out, bound, device)
}

/// A `Linear` layer with weights and bias uniform in `±bound`.
pub fn linear_bound(
    rng: &mut ChaCha8Rng,
    d_in: usize,
    d_out: usize,
    bound: f32,
    device: &Device,
) -> Linear {
    let (w, b) = draw(rng, d_in, d_out, bound);
    linear_from(&w, &b, d_in, d_out, device)
}

/// Weights `[d_in, d_out]` row-major and bias, uniform in `±bound`.
fn draw(rng: &mut ChaCha8Rng, d_in: usize, d_out: usize, bound: f32) -> (Vec<f32>, Vec<f32>) {
    let w: Vec<f32> = (0..d_in * d_out)
        .map(|_| rng.random_range(-bound..=bound))
        .collect();
    let b: Vec<f32> = (0..d_out)
        .map(|_| rng.random_range(-bound..=bound))
        .collect();
    (w, b)
}

/// As [`linear`], then the weights and biases of the first `zeroed` outputs set to zero: the
/// same draws (so every later layer gets the same weights as with [`linear`]), and the values
/// built into fresh tensors so that they stay leaves of the autodiff graph.
pub fn linear_zeroed_outputs(
    rng: &mut ChaCha8Rng,
    d_in: usize,
    d_out: usize,
    zeroed: usize,
    device: &Device,
) -> Linear {
    let bound = 1.0 / (d_in.max(1) as f32).sqrt();
    let (mut w, mut b) = draw(rng, d_in, d_out, bound);
    for (k, x) in w.iter_mut().enumerate() {
        if k % d_out < zeroed {
            *x = 0.0;
        }
    }
    b[..zeroed.min(d_out)].fill(0.0);
    linear_from(&w, &b, d_in, d_out, device)
}

/// A `Linear` layer with the given weights (`[d_in, d_out]` row-major) and bias.
pub fn linear_from(w: &[f32], b: &[f32], d_in: usize, d_out: usize, device: &Device) -> Linear {
    Linear {
        weight: Param::from_tensor(Tensor::from_data(
            TensorData::new(w.to_vec(), [d_in, d_out]),
            device,
        )),
        bias: Some(Param::from_tensor(Tensor::from_data(
            TensorData::new(b.to_vec(), [d_out]),
            device,
        ))),
    }
}

/// One LSTM step: `[M, d_in]` input, `[M, H]` state → `[M, H]` state.
#[derive(Module, Debug)]
pub struct LstmCell {
    /// `[d_in + H] → [4H]`: input, forget, cell and output gates.
    pub gates: Linear,
    pub hidden: usize,
}

impl LstmCell {
    /// Weights uniform in `±1/√H` (PyTorch's LSTM initialisation).
    pub fn new(rng: &mut ChaCha8Rng, d_in: usize, hidden: usize, device: &Device) -> LstmCell {
        let bound = 1.0 / (hidden.max(1) as f32).sqrt();
        LstmCell {
            gates: linear_bound(rng, d_in + hidden, 4 * hidden, bound, device),
            hidden,
        }
    }

    /// `(h, c) ← cell(x, (h, c))`.
    ///
    /// Written with one sigmoid over all four gates and `tanh(x) = 2σ(2x) − 1` instead of
    /// `tanh`: the same function, but burn's CPU backend evaluates every activation with scalar
    /// libm calls, and `tanhf` (which calls `expm1f`) took 28 % of a univ evaluation's time in a
    /// `perf` profile against 9 % for all the `expf` of the sigmoids. The pre-activation of the
    /// cell gate is doubled (one broadcast multiply) so that the single sigmoid covers it too.
    pub fn forward(&self, x: Tensor<2>, h: Tensor<2>, c: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let hd = self.hidden;
        let g = self.gates.forward(Tensor::cat(vec![x, h], 1));
        let mut scale = vec![1.0f32; 4 * hd];
        scale[2 * hd..3 * hd].fill(2.0);
        let scale = Tensor::<2>::from_data(TensorData::new(scale, [1, 4 * hd]), &g.device());
        let s = sigmoid(g * scale);
        let mut parts = s.chunk(4, 1).into_iter();
        let (Some(i), Some(f), Some(gg), Some(o)) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            unreachable!("chunk(4) of a [M, 4H] tensor gives 4 parts")
        };
        let c = f * c + i * (gg * 2.0 - 1.0);
        let h = o * (sigmoid(c.clone() * 2.0) * 2.0 - 1.0);
        (h, c)
    }
}
