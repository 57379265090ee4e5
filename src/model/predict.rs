//! Prediction with a trained forecaster: 12-step rollouts after the 8 observed frames, as plain
//! arrays for the metrics.
//!
//! - deterministic: the mean displacement is fed back at every step;
//! - sampled: a displacement drawn from the predicted bivariate Gaussian is fed back (a seeded
//!   ChaCha RNG per batch, so the same seed gives the same samples whatever the thread count).
//!   `samples` rollouts per agent (30 for the paper's protocol: the mean ADE/FDE over the 30);
//!   the first `best_of` of them (20) are the best-of-K samples. For a CV-origin head
//!   ([`super::forecaster::Head::CvOrigin`]) the origin of the next step's mean is the previous
//!   step's *mean* displacement, not the sampled one: feeding the sample there would integrate
//!   the sampling noise twice (the velocity would random-walk, and the paper-protocol ADE of an
//!   hho_cv trained at `quick` was 12.7 m). The sampled position still enters the model's inputs.
//!   Under scheduled sampling (`feed_predicted` 1) this is exactly what training saw: there the
//!   fed displacement is the model's own mean.
//!
//! How the samples are drawn is [`Sampling`]: step by step as above (the paper's), or around
//! the mean rollout, for models trained on their own mean predictions.
//!
//! Batches run side by side on worker threads ([`PredictConfig::threads`]).
//!
//! Only the observed positions enter the model; after that its own predictions do (relative
//! positions and obstacle edges are recomputed from the predicted positions at every step).

use burn::tensor::{Tensor, TensorData};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::ModelError;
use super::backend::Device;
use super::batch::{
    Batch, Dims, GraphWindow, StepTensors, batch_data, plan_batches, step_features,
};
use super::forecaster::{Forecaster, ForecasterConfig, GraphState, gaussian_nll};
use super::sampled::{PaperSums, keep_best_of};
use crate::data::WindowPrediction;
use crate::data::{Protocol, Recording, Window};
use crate::geometry::Point;

pub use super::sampling::{Sampling, around_mean};

/// How to roll out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feed {
    Mean,
    Sample,
}

/// Prediction settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PredictConfig {
    /// Sampled rollouts per agent (0: deterministic only).
    pub samples: usize,
    /// How they are drawn.
    pub sampling: Sampling,
    /// How many of them form the best-of-K set.
    pub best_of: usize,
    pub seed: u64,
    /// Windows per batch (before replication for the samples).
    pub batch_size: usize,
    /// Padded pairs `B·N²` per batch (after replication).
    pub max_pairs: usize,
    /// Worker threads running batches side by side (0: the machine's available parallelism).
    /// The results do not depend on it.
    pub threads: usize,
}

impl Default for PredictConfig {
    fn default() -> Self {
        PredictConfig {
            samples: 30,
            sampling: Sampling::Sequential,
            best_of: 20,
            seed: 0,
            batch_size: 64,
            max_pairs: 200_000,
            threads: 0,
        }
    }
}

/// The (μx, μy, σx, σy, ρ) of one agent from a raw head output row.
pub fn gaussian_params(row: &[f32]) -> [f64; 5] {
    let c = |v: f32| (v as f64).clamp(-10.0, 10.0);
    [
        row[0] as f64,
        row[1] as f64,
        c(row[2]).exp(),
        c(row[3]).exp(),
        (row[4] as f64).tanh(),
    ]
}

/// The state after the observed frames of a batch, from which rollouts continue.
#[derive(Debug, Clone)]
pub struct Observed {
    pub dims: Dims,
    /// `[B, N, N]`
    pub pair_mask: Tensor<3>,
    pub state: GraphState,
    /// The head output of the last observed frame, `[B·N, 5]`.
    pub out: Tensor<2>,
}

impl Observed {
    /// The same state for `k` copies of the batch (copy-major: window `c·B + b`).
    pub fn replicate(&self, k: usize) -> Observed {
        let r = |t: &Tensor<2>| t.clone().repeat_dim(0, k);
        let rr = |(h, c): &(Tensor<2>, Tensor<2>)| (r(h), r(c));
        Observed {
            dims: Dims {
                b: self.dims.b * k,
                ..self.dims
            },
            pair_mask: self.pair_mask.clone().repeat_dim(0, k),
            state: GraphState {
                temporal: rr(&self.state.temporal),
                spatial: rr(&self.state.spatial),
                obstacle: self.state.obstacle.as_ref().map(rr),
                node: rr(&self.state.node),
            },
            out: r(&self.out),
        }
    }
}

/// Runs the observed frames of `windows` (rotation 0).
pub fn observe(
    model: &Forecaster,
    cfg: &ForecasterConfig,
    windows: &[GraphWindow<'_>],
    protocol: &Protocol,
    device: &Device,
) -> Option<Observed> {
    let data = batch_data(
        windows,
        model.uses_obstacles(),
        cfg.lambda_m,
        protocol,
        protocol.obs,
        false,
    );
    let dims = data.dims;
    let batch = Batch::new(&data, device);
    let mut state = model.zero_state(dims, device);
    let mut out = None;
    for x in &batch.steps {
        let (o, s) = model.step(x, &batch.pair_mask, dims, state);
        state = s;
        out = Some(o);
    }
    Some(Observed {
        dims,
        pair_mask: batch.pair_mask,
        state,
        out: out?,
    })
}

/// A rollout: `[window][agent][step]` positions, and the Gaussian (μx, μy, σx, σy, ρ) the
/// model predicted for each step's displacement (μ measured from the previous position).
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    pub positions: Vec<Vec<Vec<Point>>>,
    pub gaussians: Vec<Vec<Vec<[f64; 5]>>>,
}

/// Continues `obs` (the observed state of `windows`) for the `pred` frames.
#[allow(clippy::too_many_arguments)]
pub fn continue_rollout(
    model: &Forecaster,
    cfg: &ForecasterConfig,
    windows: &[GraphWindow<'_>],
    obs: Observed,
    protocol: &Protocol,
    feed: Feed,
    rng: &mut ChaCha8Rng,
    device: &Device,
) -> Result<Rollout, ModelError> {
    let Observed {
        dims,
        pair_mask,
        mut state,
        out,
    } = obs;
    let mut out = Some(out);
    let last = protocol.obs - 1;
    let mut cur: Vec<Vec<Point>> = windows
        .iter()
        .map(|w| w.positions.iter().map(|p| p[last]).collect())
        .collect();
    let mut result: Vec<Vec<Vec<Point>>> = windows
        .iter()
        .map(|w| vec![Vec::with_capacity(protocol.pred); w.agents()])
        .collect();
    let mut gaussians: Vec<Vec<Vec<[f64; 5]>>> = windows
        .iter()
        .map(|w| vec![Vec::with_capacity(protocol.pred); w.agents()])
        .collect();
    // CV-origin heads under sampling: what to add to the next raw mean so that its origin is
    // the previous mean displacement rather than the sampled one (zero otherwise).
    let shift_origin = model.cv_origin && feed == Feed::Sample;
    let mut origin_fix: Vec<Vec<[f64; 2]>> =
        windows.iter().map(|w| vec![[0.0; 2]; w.agents()]).collect();
    for k in 0..protocol.pred {
        let Some(o) = out.take() else { break };
        let v: Vec<f32> = o
            .try_into_vec_as::<f32>()
            .map_err(|e| ModelError::Tensor(format!("{e:?}")))?;
        let mut next = cur.clone();
        for (bi, w) in windows.iter().enumerate() {
            for i in 0..w.agents() {
                let r = (bi * dims.n + i) * 5;
                let [mx, my, sx, sy, rho] = gaussian_params(&v[r..r + 5]);
                let [fx, fy] = origin_fix[bi][i];
                let (mx, my) = (mx + fx, my + fy);
                gaussians[bi][i].push([mx, my, sx, sy, rho]);
                let d = match feed {
                    Feed::Mean => [mx, my],
                    Feed::Sample => {
                        let z1: f64 = StandardNormal.sample(rng);
                        let z2: f64 = StandardNormal.sample(rng);
                        [
                            mx + sx * z1,
                            my + sy * (rho * z1 + (1.0 - rho * rho).max(0.0).sqrt() * z2),
                        ]
                    }
                };
                if shift_origin {
                    origin_fix[bi][i] = [mx - d[0], my - d[1]];
                }
                next[bi][i] = [cur[bi][i][0] + d[0], cur[bi][i][1] + d[1]];
                result[bi][i].push(next[bi][i]);
            }
        }
        if k + 1 < protocol.pred {
            let f = step_features(windows, dims, &next, Some(&cur), cfg.lambda_m);
            let x = StepTensors::new(&f, dims, device);
            let (o, s) = model.step(&x, &pair_mask, dims, state);
            state = s;
            out = Some(o);
        }
        cur = next;
    }
    Ok(Rollout {
        positions: result,
        gaussians,
    })
}

/// Predictions of every window plus the paper-protocol sums.
#[derive(Debug, Clone, PartialEq)]
pub struct Predictions {
    /// Mean rollout, and the first `best_of` sampled rollouts as `samples`.
    pub windows: Vec<WindowPrediction>,
    /// Mean over agents of the mean over the sampled rollouts of ADE / FDE (the paper's
    /// protocol); `None` without samples.
    pub paper_ade_m: Option<f64>,
    pub paper_fde_m: Option<f64>,
    /// Samples per agent behind `paper_*`.
    pub samples: usize,
}

/// The rollouts of one batch: the mean rollout, and the sampled ones (copy-major, as
/// [`Observed::replicate`] lays them out).
type BatchRollouts = (Vec<Vec<Vec<Point>>>, Option<Vec<Vec<Vec<Point>>>>);

/// The RNG of batch `index`: every batch draws its samples from its own stream, so the samples
/// depend on the seed and the batch plan but not on how many threads run the batches.
fn batch_rng(seed: u64, index: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ ((index as u64 + 1).wrapping_mul(0xD1B5_4A32_D192_ED03)))
}

/// `f(model, device, i)` for every `i < jobs`, on `threads` worker threads (each with its own
/// clone of the model; see [`crate::parallel`]), results in job order.
fn parallel_jobs<T, F>(
    model: &Forecaster,
    device: &Device,
    jobs: usize,
    threads: usize,
    f: F,
) -> Result<Vec<T>, ModelError>
where
    T: Send,
    F: Fn(&Forecaster, &Device, usize) -> Result<T, ModelError> + Sync,
{
    let workers = crate::parallel::worker_count(threads, jobs);
    let states: Vec<(Forecaster, Device)> = (0..workers)
        .map(|_| (model.clone(), device.clone()))
        .collect();
    let order: Vec<usize> = (0..jobs).collect();
    let slots = crate::parallel::run_queue(jobs, &order, states, |(m, d), i| f(m, d, i));
    crate::parallel::into_results(slots, |i| {
        ModelError::Tensor(format!("prediction batch {i} did not run"))
    })
}

/// Predicts every window of `windows` (cut from `recs`).
pub fn predict(
    model: &Forecaster,
    cfg: &ForecasterConfig,
    recs: &[Recording],
    windows: &[Window],
    protocol: &Protocol,
    pc: &PredictConfig,
    device: &Device,
) -> Result<Predictions, ModelError> {
    let gws: Vec<GraphWindow<'_>> = windows
        .iter()
        .map(|w| GraphWindow::new(w, recs, protocol, protocol.obs, 0.0))
        .collect::<Result<_, _>>()?;
    let order: Vec<usize> = (0..gws.len()).collect();
    let reps = pc.samples.max(1);
    let batches = plan_batches(
        &order,
        |i| gws[i].agents(),
        pc.batch_size,
        (pc.max_pairs / reps).max(1),
    );
    let rollouts = parallel_jobs(
        model,
        device,
        batches.len(),
        pc.threads,
        |model, device, bi| -> Result<Option<BatchRollouts>, ModelError> {
            let group: Vec<GraphWindow<'_>> = batches[bi].iter().map(|&i| gws[i].clone()).collect();
            let mut rng = batch_rng(pc.seed, bi);
            // The observed frames are the same for the mean and every sample: run them once.
            let Some(obs) = observe(model, cfg, &group, protocol, device) else {
                return Ok(None);
            };
            let sequential = pc.samples > 0 && pc.sampling == Sampling::Sequential;
            let sampled_obs = sequential.then(|| obs.replicate(pc.samples));
            let mean = continue_rollout(
                model,
                cfg,
                &group,
                obs,
                protocol,
                Feed::Mean,
                &mut rng,
                device,
            )?;
            let sampled = match sampled_obs {
                None if pc.samples > 0 => Some(around_mean(&mean, pc.samples, &mut rng)),
                Some(sobs) => {
                    let rep: Vec<GraphWindow<'_>> = (0..pc.samples)
                        .flat_map(|_| group.iter().cloned())
                        .collect();
                    Some(
                        continue_rollout(
                            model,
                            cfg,
                            &rep,
                            sobs,
                            protocol,
                            Feed::Sample,
                            &mut rng,
                            device,
                        )?
                        .positions,
                    )
                }
                None => None,
            };
            Ok(Some((mean.positions, sampled)))
        },
    )?;
    let mut out: Vec<Option<WindowPrediction>> = vec![None; gws.len()];
    let mut paper = PaperSums::default();
    for (idx, r) in batches.iter().zip(rollouts) {
        let Some((mean, sampled)) = r else {
            continue;
        };
        let group_len = idx.len();
        for (g, &wi) in idx.iter().enumerate() {
            let samples = sampled.as_ref().map(|s| {
                (0..gws[wi].agents())
                    .map(|a| {
                        (0..pc.samples)
                            .map(|k| s[k * group_len + g][a].clone())
                            .collect::<Vec<_>>()
                    })
                    .collect::<Vec<_>>()
            });
            if let Some(samples) = &samples {
                paper.add(&windows[wi], samples, protocol);
            }
            out[wi] = Some(WindowPrediction {
                mean: mean[g].clone(),
                samples: samples.map(|s| keep_best_of(s, pc.best_of)),
            });
        }
    }
    let windows: Vec<WindowPrediction> = out.into_iter().flatten().collect();
    let (paper_ade_m, paper_fde_m) = paper.means();
    Ok(Predictions {
        windows,
        paper_ade_m,
        paper_fde_m,
        samples: pc.samples,
    })
}

/// Teacher-forced mean NLL per (agent, predicted step) of the windows' true futures, nats.
pub fn nll(
    model: &Forecaster,
    cfg: &ForecasterConfig,
    recs: &[Recording],
    windows: &[Window],
    protocol: &Protocol,
    pc: &PredictConfig,
    device: &Device,
) -> Result<Option<f64>, ModelError> {
    let gws: Vec<GraphWindow<'_>> = windows
        .iter()
        .map(|w| GraphWindow::new(w, recs, protocol, protocol.len(), 0.0))
        .collect::<Result<_, _>>()?;
    let order: Vec<usize> = (0..gws.len()).collect();
    let batches = plan_batches(&order, |i| gws[i].agents(), pc.batch_size, pc.max_pairs);
    let (mut total, mut count) = (0.0, 0.0);
    for idx in batches {
        let group: Vec<GraphWindow<'_>> = idx.iter().map(|&i| gws[i].clone()).collect();
        let data = batch_data(
            &group,
            model.uses_obstacles(),
            cfg.lambda_m,
            protocol,
            protocol.len(),
            true,
        );
        let batch = Batch::new(&data, device);
        let out = model.forward(&batch, protocol.pred, device);
        let n_agents: f64 = data.agent_mask.iter().map(|&m| m as f64).sum();
        let mask = Tensor::<1>::from_data(
            TensorData::new(data.agent_mask.clone(), [data.agent_mask.len()]),
            device,
        );
        let Some(target) = batch.target.clone() else {
            continue;
        };
        let l: f32 = gaussian_nll(out, target, mask).into_scalar();
        total += l as f64 * n_agents;
        count += n_agents;
    }
    Ok((count > 0.0).then(|| total / count))
}
