//! Data-parallel training steps: a batch split into shards, each shard's gradient computed on
//! its own replica of the model (side by side when threads allow), the gradients averaged.
//!
//! burn's CPU backend runs every op on one thread, so one training run leaves the second core
//! idle. Splitting each batch into `shards` parts whose forward and backward passes run on
//! separate threads uses it. The batch loss is the mean NLL over its agents and steps, so the
//! batch gradient is the agent-weighted mean of the shard gradients: the same step as one pass
//! over the whole batch, up to floating-point rounding (which is why the shard count is part of
//! the training config and the thread count is not: the bytes depend on the shards only).
//!
//! A replica must not share autodiff leaves with the model: burn's graph client keeps graphs
//! that share nodes under one mutex, which would serialise the two backward passes. Each
//! replica is therefore the model with every parameter detached and marked for gradients
//! again (same [`ParamId`](burn::module::ParamId)s, fresh graph nodes), so its gradients map
//! onto the model's parameters by id.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};

use super::TrainError;
use super::obstacle_loss::{OBSTACLE_MARGIN_M, obstacle_term};
use super::step::training_forward;
use crate::data::{Protocol, Recording, Window};
use crate::model::Forecaster;
use crate::model::backend::Device;
use crate::model::batch::{Batch, GraphWindow, batch_data};
use crate::model::forecaster::{displacement_error, gaussian_nll, obstacle_penetration};

/// The batch's windows as `shards` contiguous parts (fewer when the batch has fewer windows) of
/// about equal cost, the cost of a window being its agents' count squared (the spatial edges
/// dominate) plus the count. The split depends only on the batch and `shards`.
pub fn split_batch(idx: &[usize], agents: impl Fn(usize) -> usize, shards: usize) -> Vec<&[usize]> {
    let k = shards.clamp(1, idx.len().max(1));
    if k == 1 {
        return vec![idx];
    }
    let cost: Vec<f64> = idx
        .iter()
        .map(|&i| {
            let n = agents(i) as f64;
            n * n + n
        })
        .collect();
    let total: f64 = cost.iter().sum();
    let mut parts = Vec::with_capacity(k);
    let (mut start, mut acc) = (0usize, 0.0f64);
    for (j, c) in cost.iter().enumerate() {
        let left_parts = k - parts.len();
        let left_windows = idx.len() - j;
        // Cut before window j when the part so far reached its share, or when every remaining
        // part needs one of the remaining windows.
        let share = total * (parts.len() + 1) as f64 / k as f64;
        if j > start && left_parts > 1 && (acc + c / 2.0 > share || left_windows < left_parts) {
            parts.push(&idx[start..j]);
            start = j;
        }
        acc += c;
    }
    parts.push(&idx[start..]);
    parts
}

/// The model with fresh autodiff leaves (see the module docs); ids and values unchanged.
fn replica(model: &Forecaster) -> Forecaster {
    struct Fork;
    impl ModuleMapper for Fork {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            param.map(|t| {
                if t.is_require_grad() {
                    t.detach().require_grad()
                } else {
                    t.detach()
                }
            })
        }
    }
    model.clone().map(&mut Fork)
}

/// `Σ w_k · g_k` for every parameter of `model` that has a gradient in some part.
fn weighted_sum(model: &Forecaster, parts: Vec<(GradientsParams, f64)>) -> GradientsParams {
    struct Sum {
        parts: Vec<(GradientsParams, f64)>,
        out: GradientsParams,
    }
    impl ModuleVisitor for Sum {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let mut acc: Option<Tensor<D>> = None;
            for (g, w) in &mut self.parts {
                if let Some(t) = g.remove::<D>(param.id) {
                    let t = t.mul_scalar(*w);
                    acc = Some(match acc.take() {
                        Some(a) => a + t,
                        None => t,
                    });
                }
            }
            if let Some(a) = acc {
                self.out.register::<D>(param.id, a);
            }
        }
    }
    let mut s = Sum {
        parts,
        out: GradientsParams::new(),
    };
    model.visit(&mut s);
    s.out
}

/// What one batch gave: the gradient of its mean NLL, the loss and the agents it averaged.
pub struct BatchGradient {
    pub grads: GradientsParams,
    pub loss: f32,
    pub agents: f64,
}

/// Everything a shard's pass reads, shared by the threads.
pub struct ShardInputs<'a> {
    pub windows: &'a [Window],
    pub recs: &'a [Recording],
    pub angles: &'a [f64],
    pub free: &'a [bool],
    pub obstacles: bool,
    pub lambda_m: f64,
    /// Weight of the displacement error beside the NLL (`TrainConfig::displacement_loss`).
    pub displacement_loss: f64,
    /// Weight of the obstacle term (`TrainConfig::obstacle_loss`).
    pub obstacle_loss: f64,
    pub protocol: &'a Protocol,
    pub device: &'a Device,
}

/// The NLL of the windows `idx` on `model`, its gradient (by the model's parameter ids) and
/// their agents.
fn shard_pass(
    model: &Forecaster,
    idx: &[usize],
    inp: &ShardInputs<'_>,
) -> Result<Option<BatchGradient>, TrainError> {
    let p = inp.protocol;
    let gws: Vec<GraphWindow<'_>> = idx
        .iter()
        .map(|&i| GraphWindow::new(&inp.windows[i], inp.recs, p, p.len(), inp.angles[i]))
        .collect::<Result<_, _>>()?;
    let data = batch_data(&gws, inp.obstacles, inp.lambda_m, p, p.len(), true);
    let batch = Batch::new(&data, inp.device);
    let free: Vec<bool> = idx.iter().map(|&i| inp.free[i]).collect();
    let Some((out, target)) = training_forward(
        model,
        &gws,
        &data,
        &batch,
        &free,
        inp.lambda_m,
        p,
        inp.device,
    )?
    else {
        return Ok(None);
    };
    let mask = Tensor::<1>::from_data(
        TensorData::new(data.agent_mask.clone(), [data.agent_mask.len()]),
        inp.device,
    );
    let nll = gaussian_nll(out.clone(), target.clone(), mask.clone());
    let mut objective = nll.clone();
    if inp.obstacle_loss > 0.0 {
        let term = obstacle_term(
            &gws,
            &free,
            &out,
            data.dims,
            p,
            OBSTACLE_MARGIN_M,
            inp.device,
        )?;
        let depth = obstacle_penetration(out.clone(), term.normal, term.offset, mask.clone());
        objective = objective + depth.mul_scalar(inp.obstacle_loss);
    }
    if inp.displacement_loss > 0.0 {
        objective =
            objective + displacement_error(out, target, mask).mul_scalar(inp.displacement_loss);
    }
    Ok(Some(BatchGradient {
        // The NLL alone is reported (the loss curve's `train_nll`), whatever is minimised.
        loss: nll.into_scalar(),
        agents: data.agent_mask.iter().map(|&m| m as f64).sum(),
        grads: GradientsParams::from_grads(objective.backward(), model),
    }))
}

/// The gradient of the batch `idx` in `shards` parts, computed on up to `threads` threads (the
/// result does not depend on `threads`). One shard is exactly the single-pass step.
pub fn batch_gradient(
    model: &Forecaster,
    idx: &[usize],
    shards: usize,
    threads: usize,
    inp: &ShardInputs<'_>,
) -> Result<Option<BatchGradient>, TrainError> {
    let parts = split_batch(idx, |i| inp.windows[i].agents.len(), shards);
    if parts.len() == 1 {
        return shard_pass(model, idx, inp);
    }
    let replicas: Vec<Forecaster> = parts.iter().map(|_| replica(model)).collect();
    // Up to `threads` parts at a time, in order (the first of each group on this thread).
    let jobs: Vec<(&[usize], &Forecaster)> = parts.iter().copied().zip(&replicas).collect();
    let mut done = Vec::with_capacity(jobs.len());
    for group in jobs.chunks(threads.max(1)) {
        let results: Vec<_> = std::thread::scope(|scope| {
            let handles: Vec<_> = group[1..]
                .iter()
                .map(|&(part, m)| scope.spawn(move || shard_pass(m, part, inp)))
                .collect();
            std::iter::once(shard_pass(group[0].1, group[0].0, inp))
                .chain(
                    handles
                        .into_iter()
                        .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))),
                )
                .collect()
        });
        for r in results {
            done.extend(r?);
        }
    }
    let agents: f64 = done.iter().map(|d| d.agents).sum();
    if done.is_empty() || agents <= 0.0 {
        return Ok(None);
    }
    let loss = done.iter().map(|d| d.loss as f64 * d.agents).sum::<f64>() / agents;
    let weighted = done
        .into_iter()
        .map(|d| (d.grads, d.agents / agents))
        .collect();
    Ok(Some(BatchGradient {
        grads: weighted_sum(model, weighted),
        loss: loss as f32,
        agents,
    }))
}

#[cfg(test)]
mod tests {
    use super::split_batch;

    #[test]
    fn split_is_contiguous_balanced_and_covers_the_batch() {
        let idx: Vec<usize> = (0..6).collect();
        let agents = [2usize, 2, 2, 2, 2, 2];
        let parts = split_batch(&idx, |i| agents[i], 2);
        assert_eq!(parts, vec![&idx[..3], &idx[3..]]);
        // One heavy window: it gets a part to itself.
        let agents = [20usize, 2, 2, 2];
        let idx: Vec<usize> = (0..4).collect();
        let parts = split_batch(&idx, |i| agents[i], 2);
        assert_eq!(parts, vec![&idx[..1], &idx[1..]]);
        // More shards than windows: one window each; one shard: the batch.
        let idx = [7usize, 9];
        assert_eq!(split_batch(&idx, |_| 3, 4).len(), 2);
        assert_eq!(split_batch(&idx, |_| 3, 1), vec![&idx[..]]);
        // Every part is non-empty and together they are the batch, in order.
        let idx: Vec<usize> = (0..9).collect();
        let agents = [1usize, 9, 3, 3, 1, 12, 2, 2, 5];
        for k in 1..=9 {
            let parts = split_batch(&idx, |i| agents[i], k);
            assert_eq!(parts.len(), k);
            assert!(parts.iter().all(|p| !p.is_empty()));
            assert_eq!(parts.concat(), idx);
        }
    }
}
