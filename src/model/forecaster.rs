//! The spatio-temporal graph forecaster (the paper's "Approach") with a pluggable aggregator.
//!
//! Per input frame, for a batch of `B` windows padded to `N` agents and `O` obstacles:
//!
//! ```text
//! disp  [B·N, 2]   ─embed─► temporal edge LSTM  ─► ht [B, N, H]
//! rel   [B·N·N, 2] ─embed─► spatial edge LSTM   ─► hs [B, N, N, H]   (pair mask)
//! obst  [B·N·O, 2] ─embed─► obstacle edge LSTM  ─► ho [B, N, O, H]   (within-λ mask; H-H-O)
//!                     aggregator (sum | dot | multinode) ─► [B·N, A]
//! node  [B·N, 2]   ─embed─┐
//!                  [e_v ‖ aggregate] ─► node LSTM [B·N, Hn] ─► head ─► (μx, μy, log σx, log σy, ρ̃)
//! ```
//!
//! The head predicts the next displacement as a bivariate Gaussian: `μ` in metres per step,
//! `σ = exp(·)`, `ρ = tanh(ρ̃)`. With [`Head::CvOrigin`] the head's mean output is the change
//! from the displacement fed at this frame, so `μ = disp + head`: a zero mean output continues at
//! constant velocity. Training teacher-forces the ground truth (the usual
//! S-RNN / Social-Attention practice); prediction rolls out 12 steps feeding back the mean or a
//! sample ([`super::predict`]).

use burn::module::Module;
use burn::nn::{Linear, PRelu, PReluConfig};
use burn::tensor::Tensor;
use burn::tensor::activation::{relu, tanh};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::backend::Device;
use super::batch::{Batch, Dims, StepTensors};
use super::input_scale::InputScale;
use super::interaction;
use super::lstm::{LstmCell, linear, linear_zeroed_outputs};

/// How a node combines its edges' hidden states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregator {
    /// Structural-RNN: sum of the neighbour states beside the temporal state.
    Sum,
    /// Social Attention: scaled dot product, softmax over neighbours.
    Dot,
    /// The paper's multi-node attention.
    Multinode,
}

/// What the head's mean output is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Head {
    /// The paper's: the mean output is the next displacement itself.
    #[default]
    Displacement,
    /// The mean output is the change from the displacement fed at this frame (the last observed
    /// one, then the last predicted one), and the mean rows of the head start at zero: an
    /// untrained model predicts constant velocity and training learns the correction.
    CvOrigin,
}

impl Head {
    /// Whether this is the paper's head (left out of `run.json`, so that configs written before
    /// the field existed, and their cache keys, stay byte for byte the same).
    pub fn is_displacement(&self) -> bool {
        *self == Head::Displacement
    }
}

/// The forecaster's hyper-parameters (saved beside every checkpoint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForecasterConfig {
    pub aggregator: Aggregator,
    /// Obstacle edges (H-H-O).
    pub obstacles: bool,
    /// Human-obstacle threshold λ: an obstacle edge exists while the obstacle's nearest point is
    /// at most this far from the pedestrian.
    pub lambda_m: f64,
    /// Hidden size of the edge LSTMs.
    pub edge_hidden: usize,
    /// Hidden size of the node LSTM.
    pub node_hidden: usize,
    /// Size of every input embedding.
    pub embed: usize,
    /// Attention size of the `dot` aggregator.
    pub attention: usize,
    /// Initial PReLU slope of the `multinode` aggregator (the paper: 0.2; burn's default 0.25).
    pub prelu_alpha: f64,
    /// Seed of the weight initialisation (and of the parameter ids, [`super::param_ids`]).
    pub seed: u64,
    /// What the head's mean is measured from (absent in older checkpoints: the paper's head).
    #[serde(default, skip_serializing_if = "Head::is_displacement")]
    pub head: Head,
    /// Divide each input by its spread on the training windows ([`super::input_scale`]; the
    /// spreads are measured by `bench train` and recorded in `run.json`). Off (and absent from
    /// older configs, so their cache keys stay the same): inputs in metres, as the paper.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub normalise_inputs: bool,
}

impl ForecasterConfig {
    /// Output size of the aggregator.
    pub fn aggregate_dim(&self) -> usize {
        match self.aggregator {
            Aggregator::Multinode => self.edge_hidden,
            Aggregator::Sum | Aggregator::Dot => 2 * self.edge_hidden,
        }
    }

    /// A freshly initialised forecaster on `device` (weights from the config's seed).
    pub fn init(&self, device: &Device) -> Forecaster {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let (e, h) = (self.embed, self.edge_hidden);
        let temporal_embed = linear(&mut rng, 2, e, device);
        let temporal = LstmCell::new(&mut rng, e, h, device);
        let spatial_embed = linear(&mut rng, 2, e, device);
        let spatial = LstmCell::new(&mut rng, e, h, device);
        let (obstacle_embed, obstacle) = if self.obstacles {
            (
                Some(linear(&mut rng, 2, e, device)),
                Some(LstmCell::new(&mut rng, e, h, device)),
            )
        } else {
            (None, None)
        };
        let (query, key) = if self.aggregator == Aggregator::Dot {
            (
                Some(linear(&mut rng, h, self.attention, device)),
                Some(linear(&mut rng, h, self.attention, device)),
            )
        } else {
            (None, None)
        };
        let prelu = (self.aggregator == Aggregator::Multinode)
            .then(|| PReluConfig::new().with_alpha(self.prelu_alpha).init(device));
        let node_embed = linear(&mut rng, 2, e, device);
        let node = LstmCell::new(&mut rng, e + self.aggregate_dim(), self.node_hidden, device);
        // The CV origin draws the head like the paper's (so every weight is the same), then zeroes
        // the two mean outputs: the untrained model continues the fed displacement.
        let head = match self.head {
            Head::Displacement => linear(&mut rng, self.node_hidden, 5, device),
            Head::CvOrigin => linear_zeroed_outputs(&mut rng, self.node_hidden, 5, 2, device),
        };
        let model = Forecaster {
            temporal_embed,
            temporal,
            spatial_embed,
            spatial,
            obstacle_embed,
            obstacle,
            query,
            key,
            prelu,
            node_embed,
            node,
            head,
            cv_origin: self.head == Head::CvOrigin,
            input_gain: None,
        };
        super::param_ids::seeded_ids(model, self.seed)
    }
}

/// The graph forecaster. Which optional parts exist decides the aggregator (`prelu`:
/// multinode, `query`/`key`: dot, neither: sum) and whether obstacle edges are used.
#[derive(Module, Debug)]
pub struct Forecaster {
    pub temporal_embed: Linear,
    pub temporal: LstmCell,
    pub spatial_embed: Linear,
    pub spatial: LstmCell,
    pub obstacle_embed: Option<Linear>,
    pub obstacle: Option<LstmCell>,
    pub query: Option<Linear>,
    pub key: Option<Linear>,
    pub prelu: Option<PRelu>,
    pub node_embed: Linear,
    pub node: LstmCell,
    pub head: Linear,
    /// [`Head::CvOrigin`]: the fed displacement is added to the head's mean output.
    pub cv_origin: bool,
    /// The factors the inputs are multiplied by, `[disp, node, rel, obst]`
    /// ([`InputScale::gains`]; `None`: metres). Not a weight: set from `run.json`, never saved
    /// in the checkpoint, never trained.
    #[module(skip)]
    pub input_gain: Option<[f32; 4]>,
}

/// The recurrent state of a batch: `(h, c)` per edge and node LSTM.
#[derive(Debug, Clone)]
pub struct GraphState {
    /// `[B·N, H]`
    pub temporal: (Tensor<2>, Tensor<2>),
    /// `[B·N·N, H]`
    pub spatial: (Tensor<2>, Tensor<2>),
    /// `[B·N·O, H]`
    pub obstacle: Option<(Tensor<2>, Tensor<2>)>,
    /// `[B·N, Hn]`
    pub node: (Tensor<2>, Tensor<2>),
}

impl Forecaster {
    pub fn uses_obstacles(&self) -> bool {
        self.obstacle.is_some()
    }

    /// This model fed its inputs divided by `scale`'s spreads (`None`: in metres).
    pub fn with_input_scale(mut self, scale: Option<&InputScale>) -> Forecaster {
        self.input_gain = scale.map(InputScale::gains);
        self
    }

    /// Input `k` of [`InputScale::gains`] as the embeddings see it.
    fn scaled(&self, x: &Tensor<2>, k: usize) -> Tensor<2> {
        match self.input_gain {
            Some(g) if g[k] != 1.0 => x.clone() * g[k],
            _ => x.clone(),
        }
    }

    /// The zero state for a batch of `dims`.
    pub fn zero_state(&self, dims: Dims, device: &Device) -> GraphState {
        let Dims { b, n, o } = dims;
        let h = self.temporal.hidden;
        let z = |rows: usize, h: usize| {
            (
                Tensor::<2>::zeros([rows, h], device),
                Tensor::<2>::zeros([rows, h], device),
            )
        };
        GraphState {
            temporal: z(b * n, h),
            spatial: z(b * n * n, h),
            obstacle: (self.uses_obstacles() && o > 0).then(|| z(b * n * o, h)),
            node: z(b * n, self.node.hidden),
        }
    }

    /// One frame: updates `state` and returns the raw head output `[B·N, 5]`.
    pub fn step(
        &self,
        x: &StepTensors,
        pair_mask: &Tensor<3>,
        dims: Dims,
        state: GraphState,
    ) -> (Tensor<2>, GraphState) {
        let Dims { b, n, o } = dims;
        let h = self.temporal.hidden;
        let et = relu(self.temporal_embed.forward(self.scaled(&x.disp, 0)));
        let (tht, tct) = self
            .temporal
            .forward(et, state.temporal.0, state.temporal.1);
        let es = relu(self.spatial_embed.forward(self.scaled(&x.rel, 2)));
        let (sh, sc) = self.spatial.forward(es, state.spatial.0, state.spatial.1);
        let mut obstacle_state = None;
        let mut ho = None;
        if let (Some(embed), Some(cell), Some((oh, oc)), Some(ox), Some(om)) = (
            &self.obstacle_embed,
            &self.obstacle,
            state.obstacle,
            &x.obst,
            &x.obst_mask,
        ) {
            let eo = relu(embed.forward(self.scaled(ox, 3)));
            let (oh, oc) = cell.forward(eo, oh, oc);
            ho = Some((oh.clone().reshape([b, n, o, h]), om.clone()));
            obstacle_state = Some((oh, oc));
        }
        let ht = tht.clone().reshape([b, n, h]);
        let hs = sh.clone().reshape([b, n, n, h]);
        let pm = pair_mask.clone();
        let agg = match (&self.prelu, &self.query, &self.key) {
            (Some(prelu), _, _) => interaction::multinode(prelu, ht, hs, pm, ho),
            (None, Some(q), Some(k)) => interaction::dot(q, k, ht, hs, pm, ho),
            _ => interaction::sum(ht, hs, pm, ho),
        };
        let a = agg.dims()[2];
        let en = relu(self.node_embed.forward(self.scaled(&x.node, 1)));
        let input = Tensor::cat(vec![en, agg.reshape([b * n, a])], 1);
        let (nh, nc) = self.node.forward(input, state.node.0, state.node.1);
        let mut out = self.head.forward(nh.clone());
        if self.cv_origin {
            out = cv_shift(out, x.disp.clone());
        }
        (
            out,
            GraphState {
                temporal: (tht, tct),
                spatial: (sh, sc),
                obstacle: obstacle_state,
                node: (nh, nc),
            },
        )
    }

    /// Teacher-forced pass over every input frame of `batch`; returns the head outputs of the
    /// last `pred` frames, `[pred, B·N, 5]` (the predictions of frames obs … obs+pred−1).
    pub fn forward(&self, batch: &Batch, pred: usize, device: &Device) -> Tensor<3> {
        let mut state = self.zero_state(batch.dims, device);
        let mut outs = Vec::with_capacity(pred);
        let first = batch.steps.len().saturating_sub(pred);
        for (t, x) in batch.steps.iter().enumerate() {
            let (out, s) = self.step(x, &batch.pair_mask, batch.dims, state);
            state = s;
            if t >= first {
                outs.push(out);
            }
        }
        Tensor::stack(outs, 0)
    }
}

/// The head output `[M, 5]` with the fed displacement `[M, 2]` added to its mean columns.
fn cv_shift(out: Tensor<2>, disp: Tensor<2>) -> Tensor<2> {
    let m = disp.dims()[0];
    let zeros = Tensor::<2>::zeros([m, 3], &disp.device());
    out + Tensor::cat(vec![disp, zeros], 1)
}

/// Mean negative log-likelihood of the bivariate Gaussian per (present agent, step).
///
/// `out [S, M, 5]` raw head outputs, `target [S, M, 2]` displacements, `mask [M]` 1 for present
/// agents. Per element: `log(2π σx σy √(1−ρ²)) + z / (2(1−ρ²))` with
/// `z = dx²/σx² + dy²/σy² − 2ρ dx dy / (σx σy)`, `dx = x − μx`.
pub fn gaussian_nll(out: Tensor<3>, target: Tensor<3>, mask: Tensor<1>) -> Tensor<1> {
    let p = out.chunk(5, 2);
    let t = target.chunk(2, 2);
    let (mx, my, lsx, lsy, r) = (
        p[0].clone(),
        p[1].clone(),
        p[2].clone().clamp(-10.0, 10.0),
        p[3].clone().clamp(-10.0, 10.0),
        p[4].clone(),
    );
    let rho = tanh(r);
    let one_m = (rho.clone().square().neg() + 1.0).clamp_min(1e-6);
    let sx = lsx.clone().exp();
    let sy = lsy.clone().exp();
    let dx = (t[0].clone() - mx) / sx;
    let dy = (t[1].clone() - my) / sy;
    let z = dx.clone().square() + dy.clone().square() - dx * dy * rho * 2.0;
    let nll = lsx
        + lsy
        + one_m.clone().log() * 0.5
        + (2.0 * std::f64::consts::PI).ln()
        + z / (one_m * 2.0);
    masked_mean(nll, mask)
}

/// The mean Euclidean distance between the predicted means `out[.., 0..2]` and `target` over the
/// agents `mask` marks, over all steps: with targets measured from the model's own rollout (P =
/// 1 scheduled sampling) the per-step term of the deterministic ADE. The square root is taken
/// of the squared distance plus 1e-6 m², so its gradient stays finite at a zero error.
pub fn displacement_error(out: Tensor<3>, target: Tensor<3>, mask: Tensor<1>) -> Tensor<1> {
    let mu = out.narrow(2, 0, 2);
    let d = (target - mu).square().sum_dim(2).add_scalar(1e-6).sqrt();
    masked_mean(d, mask)
}

/// The mean penetration of the predicted positions into the obstacles' body-radius margin, over
/// the steps of the agents `mask [M]` marks (metres): per (step, agent) `max(0, c − n·μ)`, where
/// `n [S, M, 2]` is the outward normal of the nearest obstacle at the predicted position, in the
/// head's frame, and `c [S, M, 1]` the body radius less the signed distance of the position the
/// step starts from along it (`train::obstacle_loss`). So `c − n·μ` is the body radius less the
/// signed distance of the predicted position, linearised at the predicted value (exact for a
/// flat boundary); `n` and `c` are zero where no term applies.
pub fn obstacle_penetration(
    out: Tensor<3>,
    normal: Tensor<3>,
    offset: Tensor<3>,
    mask: Tensor<1>,
) -> Tensor<1> {
    let mu = out.narrow(2, 0, 2);
    let reach = (mu * normal).sum_dim(2);
    masked_mean((offset - reach).clamp_min(0.0), mask)
}

/// The mean of `per_agent_step [S, M, 1]` over the steps of the agents `mask [M]` marks.
fn masked_mean(per_agent_step: Tensor<3>, mask: Tensor<1>) -> Tensor<1> {
    let [s, m, _] = per_agent_step.dims();
    let mask3 = mask.reshape([1, m, 1]).expand([s, m, 1]);
    let total = (per_agent_step * mask3.clone()).sum();
    total / mask3.sum().clamp_min(1.0)
}
