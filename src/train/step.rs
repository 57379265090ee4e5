//! One optimisation step's pieces: the training forward pass of a batch (teacher forcing or
//! scheduled sampling) and gradient clipping by the global norm.

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};

use super::TrainError;
use crate::data::Protocol;
use crate::geometry::Point;
use crate::model::Forecaster;
use crate::model::backend::Device;
use crate::model::batch::{Batch, BatchData, GraphWindow, StepTensors, rot, step_features};

struct SquaredNorm<'a> {
    grads: &'a GradientsParams,
    total: Option<Tensor<1>>,
}

impl ModuleVisitor for SquaredNorm<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let s = g.square().sum();
            self.total = Some(match self.total.take() {
                Some(t) => t + s,
                None => s,
            });
        }
    }
}

struct Scale<'a> {
    grads: &'a mut GradientsParams,
    factor: f64,
}

impl ModuleVisitor for Scale<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads
                .register::<D>(param.id, g.mul_scalar(self.factor));
        }
    }
}

/// Scales all gradients of `module` by `max_norm / norm` when their global L2 norm (over every
/// parameter together) exceeds `max_norm`, as PyTorch's `clip_grad_norm_`. Returns the norm
/// before clipping.
pub fn clip_global_norm<M: Module>(module: &M, grads: &mut GradientsParams, max_norm: f64) -> f64 {
    let mut v = SquaredNorm { grads, total: None };
    module.visit(&mut v);
    let norm = v
        .total
        .map(|t| (t.into_scalar::<f32>() as f64).sqrt())
        .unwrap_or(0.0);
    if norm.is_finite() && norm > max_norm {
        let mut s = Scale {
            grads,
            factor: max_norm / (norm + 1e-6),
        };
        module.visit(&mut s);
    }
    norm
}

/// The position a mean displacement `mu` (the head's, in the window's frame rotated by
/// `angle_rad`) leads to from `from`: what scheduled sampling feeds back. The rounding (through
/// `f32`) is the rollout's, so the obstacle term finds the same positions.
pub fn fed_position(from: Point, mu: [f32; 2], angle_rad: f64) -> Point {
    // The head works in the window's rotated frame: back to the world frame.
    let d = rot(-angle_rad, [mu[0] as f64, mu[1] as f64]);
    [from[0] + d[0] as f64, from[1] + d[1] as f64]
}

/// The training forward pass of one batch: the head outputs of the 12 predicted steps
/// `[pred, B·N, 5]` and their targets `[pred, B·N, 2]`.
///
/// The observed frames are always the ground truth. Windows with `free[b]` set are then fed the
/// model's own mean displacement (scheduled sampling; the values are read back, so no gradient
/// flows through the fed positions, as in Bengio et al. 2015), and the target of each step is
/// the true next position minus the position the model is at. Other windows are teacher-forced
/// (target: the true next displacement). Without any free window this is exactly
/// [`Forecaster::forward`] with the batch's own targets.
#[allow(clippy::too_many_arguments)]
pub fn training_forward(
    model: &Forecaster,
    gws: &[GraphWindow<'_>],
    data: &BatchData,
    batch: &Batch,
    free: &[bool],
    lambda_m: f64,
    protocol: &Protocol,
    device: &Device,
) -> Result<Option<(Tensor<3>, Tensor<3>)>, TrainError> {
    let Some(target) = batch.target.clone() else {
        return Ok(None);
    };
    if !free.iter().any(|&f| f) {
        return Ok(Some((model.forward(batch, protocol.pred, device), target)));
    }
    let dims = data.dims;
    let (b, n) = (dims.b, dims.n);
    let obs = protocol.obs;
    let mut state = model.zero_state(dims, device);
    let mut out = None;
    for x in &batch.steps[..obs] {
        let (o, s) = model.step(x, &batch.pair_mask, dims, state);
        state = s;
        out = Some(o);
    }
    let truth = |t: usize| -> Vec<Vec<Point>> {
        gws.iter()
            .map(|w| w.positions.iter().map(|p| p[t]).collect())
            .collect()
    };
    let mut cur = truth(obs - 1);
    let mut outs = Vec::with_capacity(protocol.pred);
    let mut targets = vec![0.0f32; protocol.pred * b * n * 2];
    for s in 0..protocol.pred {
        let t = obs - 1 + s;
        let Some(o) = out.take() else { break };
        for (bi, w) in gws.iter().enumerate() {
            for (i, p) in w.positions.iter().enumerate() {
                let d = rot(
                    w.angle_rad,
                    [p[t + 1][0] - cur[bi][i][0], p[t + 1][1] - cur[bi][i][1]],
                );
                let e = ((s * b + bi) * n + i) * 2;
                targets[e..e + 2].copy_from_slice(&d);
            }
        }
        if s + 1 < protocol.pred {
            let mu: Vec<f32> = o
                .clone()
                .try_into_vec_as::<f32>()
                .map_err(|e| crate::model::ModelError::Tensor(format!("{e:?}")))?;
            let mut next = truth(t + 1);
            for (bi, w) in gws.iter().enumerate() {
                if !free[bi] {
                    continue;
                }
                for i in 0..w.agents() {
                    let r = (bi * n + i) * 5;
                    next[bi][i] = fed_position(cur[bi][i], [mu[r], mu[r + 1]], w.angle_rad);
                }
            }
            let f = step_features(gws, dims, &next, Some(&cur), lambda_m);
            let x = StepTensors::new(&f, dims, device);
            let (o2, st) = model.step(&x, &batch.pair_mask, dims, state);
            state = st;
            out = Some(o2);
            cur = next;
        }
        outs.push(o);
    }
    let target =
        Tensor::<3>::from_data(TensorData::new(targets, [protocol.pred, b * n, 2]), device);
    Ok(Some((Tensor::stack(outs, 0), target)))
}
