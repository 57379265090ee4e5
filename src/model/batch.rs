//! Windows → the graph inputs of one batch: plain arrays first ([`StepFeatures`],
//! [`BatchData`]), then burn tensors with masks ([`Batch`]).
//!
//! A batch holds `B` windows padded to `N` agents (the most agents of any of its windows) and
//! `O` obstacles (the most obstacles of any of its recordings). Per input frame `t`:
//!
//! - temporal edge `v→v`: the agent's displacement `p_t − p_{t−1}` (zero at the first frame);
//! - node input: the position relative to the agent's last observed position;
//! - spatial edge `v→u` for every ordered pair: the relative position `p_u − p_v`;
//! - obstacle edge `o→v`: the vector from the agent to the nearest point of obstacle `o`
//!   (parry2d, [`Obstacle::nearest_point`]); the edge exists (mask 1) only while that point lies
//!   within `λ` metres.
//!
//! Only coordinates relative to the agents themselves enter the model, so it is translation
//! invariant; training rotates every window by a random angle (all vectors at once, which equals
//! rotating the scene with its obstacles). Masks are `f32` 0/1 tensors: `agent [B, N]`,
//! `pair [B, N, N]` (both present and `u ≠ v`), `obstacle [S, B, N, O]`.

use burn::tensor::{Tensor, TensorData};

use super::ModelError;
use super::backend::Device;
use crate::data::{Protocol, Recording, Window};
use crate::geometry::{Obstacle, Point};

/// One window's agents' positions at the frames the model may see, plus its obstacles.
#[derive(Debug, Clone)]
pub struct GraphWindow<'a> {
    /// `positions[agent][frame]`, metres.
    pub positions: Vec<Vec<Point>>,
    /// The position each agent's node inputs are relative to (its last observed one).
    pub anchor: Vec<Point>,
    pub obstacles: &'a [Obstacle],
    /// Rotation applied to every input vector (radians).
    pub angle_rad: f64,
}

impl<'a> GraphWindow<'a> {
    /// The first `frames` positions of `window`'s agents (refused if any is not finite).
    pub fn new(
        window: &Window,
        recs: &'a [Recording],
        protocol: &Protocol,
        frames: usize,
        angle_rad: f64,
    ) -> Result<Self, ModelError> {
        let rec = recs
            .get(window.recording)
            .ok_or(ModelError::NoRecording(window.recording))?;
        for a in &window.agents {
            for (k, p) in a.xy.iter().enumerate() {
                if !(p[0].is_finite() && p[1].is_finite()) {
                    return Err(ModelError::NonFinite {
                        recording: rec.name.clone(),
                        frame: window.frames.get(k).copied().unwrap_or(-1),
                        ped: a.ped,
                        value: format!("({}, {})", p[0], p[1]),
                    });
                }
            }
        }
        let frames = frames.min(protocol.len());
        Ok(GraphWindow {
            positions: window
                .agents
                .iter()
                .map(|a| a.xy[..frames].to_vec())
                .collect(),
            anchor: window
                .agents
                .iter()
                .map(|a| a.xy[protocol.obs - 1])
                .collect(),
            obstacles: &rec.obstacles,
            angle_rad,
        })
    }

    pub fn agents(&self) -> usize {
        self.positions.len()
    }
}

/// The inputs of one frame for a whole batch, row-major plain arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct StepFeatures {
    /// `[B·N, 2]`
    pub disp: Vec<f32>,
    /// `[B·N, 2]`
    pub node: Vec<f32>,
    /// `[B·N·N, 2]`
    pub rel: Vec<f32>,
    /// `[B·N·O, 2]`
    pub obst: Vec<f32>,
    /// `[B·N·O]`
    pub obst_mask: Vec<f32>,
}

/// Sizes of a padded batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    pub b: usize,
    pub n: usize,
    pub o: usize,
}

impl Dims {
    pub fn of(windows: &[GraphWindow<'_>], obstacles: bool) -> Dims {
        Dims {
            b: windows.len(),
            n: windows.iter().map(|w| w.agents()).max().unwrap_or(0),
            o: if obstacles {
                windows.iter().map(|w| w.obstacles.len()).max().unwrap_or(0)
            } else {
                0
            },
        }
    }
}

/// `v` rotated by `angle` radians, as `f32`.
pub fn rot(angle: f64, v: Point) -> [f32; 2] {
    let (s, c) = angle.sin_cos();
    [(c * v[0] - s * v[1]) as f32, (s * v[0] + c * v[1]) as f32]
}

/// The inputs of frame `t`, given every agent's position at `t` (`cur[b][i]`) and at `t − 1`
/// (`prev`, `None` at the first frame).
pub fn step_features(
    windows: &[GraphWindow<'_>],
    dims: Dims,
    cur: &[Vec<Point>],
    prev: Option<&[Vec<Point>]>,
    lambda_m: f64,
) -> StepFeatures {
    let Dims { b, n, o } = dims;
    let mut f = StepFeatures {
        disp: vec![0.0; b * n * 2],
        node: vec![0.0; b * n * 2],
        rel: vec![0.0; b * n * n * 2],
        obst: vec![0.0; b * n * o * 2],
        obst_mask: vec![0.0; b * n * o],
    };
    for (bi, w) in windows.iter().enumerate() {
        let a = w.agents();
        let th = w.angle_rad;
        for i in 0..a {
            let p = cur[bi][i];
            let k = bi * n + i;
            if let Some(prev) = prev {
                let q = prev[bi][i];
                let d = rot(th, [p[0] - q[0], p[1] - q[1]]);
                f.disp[2 * k..2 * k + 2].copy_from_slice(&d);
            }
            let anc = w.anchor[i];
            let r = rot(th, [p[0] - anc[0], p[1] - anc[1]]);
            f.node[2 * k..2 * k + 2].copy_from_slice(&r);
            for (j, &u) in cur[bi].iter().enumerate().take(a) {
                if j == i {
                    continue;
                }
                let e = (k * n + j) * 2;
                let r = rot(th, [u[0] - p[0], u[1] - p[1]]);
                f.rel[e..e + 2].copy_from_slice(&r);
            }
            for (oi, ob) in w.obstacles.iter().enumerate().take(o) {
                let (np, d) = ob.nearest_point(p);
                if d <= lambda_m && np[0].is_finite() && np[1].is_finite() {
                    let e = k * o + oi;
                    f.obst_mask[e] = 1.0;
                    let r = rot(th, [np[0] - p[0], np[1] - p[1]]);
                    f.obst[2 * e..2 * e + 2].copy_from_slice(&r);
                }
            }
        }
    }
    f
}

/// A batch as plain arrays: `steps` input frames plus the static masks and optional targets.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchData {
    pub dims: Dims,
    pub steps: Vec<StepFeatures>,
    /// `[B·N]`
    pub agent_mask: Vec<f32>,
    /// `[B·N·N]`
    pub pair_mask: Vec<f32>,
    /// Next-step displacements for the last `pred` input frames, `[pred, B·N, 2]` flattened.
    pub target: Option<Vec<f32>>,
}

/// Builds the plain batch over the first `frames` positions of each window; with `target`, the
/// displacement of frame `t + 1` is the target of input frame `t` for `t ≥ obs − 1`.
pub fn batch_data(
    windows: &[GraphWindow<'_>],
    obstacles: bool,
    lambda_m: f64,
    protocol: &Protocol,
    frames: usize,
    target: bool,
) -> BatchData {
    let dims = Dims::of(windows, obstacles);
    let Dims { b, n, .. } = dims;
    let mut agent_mask = vec![0.0; b * n];
    let mut pair_mask = vec![0.0; b * n * n];
    for (bi, w) in windows.iter().enumerate() {
        let a = w.agents();
        for i in 0..a {
            agent_mask[bi * n + i] = 1.0;
            for j in 0..a {
                if i != j {
                    pair_mask[(bi * n + i) * n + j] = 1.0;
                }
            }
        }
    }
    let inputs = if target { frames - 1 } else { frames };
    let at = |t: usize| -> Vec<Vec<Point>> {
        windows
            .iter()
            .map(|w| w.positions.iter().map(|p| p[t]).collect())
            .collect()
    };
    let mut steps = Vec::with_capacity(inputs);
    let mut prev: Option<Vec<Vec<Point>>> = None;
    for t in 0..inputs {
        let cur = at(t);
        steps.push(step_features(
            windows,
            dims,
            &cur,
            prev.as_deref(),
            lambda_m,
        ));
        prev = Some(cur);
    }
    let target = target.then(|| {
        let mut v = vec![0.0; protocol.pred * b * n * 2];
        for (s, t) in (protocol.obs - 1..frames - 1).enumerate() {
            for (bi, w) in windows.iter().enumerate() {
                for (i, p) in w.positions.iter().enumerate() {
                    let d = rot(w.angle_rad, [p[t + 1][0] - p[t][0], p[t + 1][1] - p[t][1]]);
                    let e = ((s * b + bi) * n + i) * 2;
                    v[e..e + 2].copy_from_slice(&d);
                }
            }
        }
        v
    });
    BatchData {
        dims,
        steps,
        agent_mask,
        pair_mask,
        target,
    }
}

/// One frame's inputs as tensors.
#[derive(Debug, Clone)]
pub struct StepTensors {
    /// `[B·N, 2]`
    pub disp: Tensor<2>,
    /// `[B·N, 2]`
    pub node: Tensor<2>,
    /// `[B·N·N, 2]`
    pub rel: Tensor<2>,
    /// `[B·N·O, 2]` (absent when the model has no obstacle edges or `O = 0`)
    pub obst: Option<Tensor<2>>,
    /// `[B, N, O]`
    pub obst_mask: Option<Tensor<3>>,
}

impl StepTensors {
    pub fn new(f: &StepFeatures, dims: Dims, device: &Device) -> StepTensors {
        let Dims { b, n, o } = dims;
        let t2 = |v: &[f32], rows: usize| {
            Tensor::<2>::from_data(TensorData::new(v.to_vec(), [rows, 2]), device)
        };
        let (obst, obst_mask) = if o > 0 {
            (
                Some(t2(&f.obst, b * n * o)),
                Some(Tensor::<3>::from_data(
                    TensorData::new(f.obst_mask.clone(), [b, n, o]),
                    device,
                )),
            )
        } else {
            (None, None)
        };
        StepTensors {
            disp: t2(&f.disp, b * n),
            node: t2(&f.node, b * n),
            rel: t2(&f.rel, b * n * n),
            obst,
            obst_mask,
        }
    }
}

/// A batch as tensors.
#[derive(Debug, Clone)]
pub struct Batch {
    pub dims: Dims,
    pub steps: Vec<StepTensors>,
    /// `[B, N]`
    pub agent_mask: Tensor<2>,
    /// `[B, N, N]`
    pub pair_mask: Tensor<3>,
    /// `[pred, B·N, 2]`
    pub target: Option<Tensor<3>>,
}

impl Batch {
    pub fn new(d: &BatchData, device: &Device) -> Batch {
        let Dims { b, n, .. } = d.dims;
        Batch {
            dims: d.dims,
            steps: d
                .steps
                .iter()
                .map(|s| StepTensors::new(s, d.dims, device))
                .collect(),
            agent_mask: Tensor::from_data(TensorData::new(d.agent_mask.clone(), [b, n]), device),
            pair_mask: Tensor::from_data(TensorData::new(d.pair_mask.clone(), [b, n, n]), device),
            target: d.target.as_ref().map(|t| {
                let pred = t.len() / (b * n * 2).max(1);
                Tensor::from_data(TensorData::new(t.clone(), [pred, b * n, 2]), device)
            }),
        }
    }
}

/// Splits window indices (already in the order wanted) into batches of at most `batch_size`
/// windows and at most `max_pairs` padded agent pairs (`B · N²`), after sorting each run of
/// `8 · batch_size` windows by agent count so that windows of similar size share a batch.
pub fn plan_batches(
    order: &[usize],
    agents: impl Fn(usize) -> usize,
    batch_size: usize,
    max_pairs: usize,
) -> Vec<Vec<usize>> {
    let batch_size = batch_size.max(1);
    let mut out = Vec::new();
    for run in order.chunks(8 * batch_size) {
        let mut run = run.to_vec();
        run.sort_by_key(|&i| agents(i));
        let mut cur: Vec<usize> = Vec::new();
        let mut cur_n = 0;
        for i in run {
            let n = cur_n.max(agents(i));
            if !cur.is_empty() && (cur.len() >= batch_size || (cur.len() + 1) * n * n > max_pairs) {
                out.push(std::mem::take(&mut cur));
                cur_n = 0;
            }
            cur_n = cur_n.max(agents(i));
            cur.push(i);
        }
        if !cur.is_empty() {
            out.push(cur);
        }
    }
    out
}
