//! The interaction aggregators: edge hidden states of one frame → one vector per node.
//!
//! Inputs: the temporal edge states `ht [B, N, H]`, the spatial edge states `hs [B, N, N, H]`
//! with `pair_mask [B, N, N]` (1 where `u` is a present neighbour of `v`, `u ≠ v`), and optionally
//! the obstacle edge states `ho [B, N, O, H]` with `obst_mask [B, N, O]` (1 while the obstacle is
//! within λ). Obstacle edges join the neighbour set.
//!
//! - [`sum`] (Structural-RNN): `[h_vv ‖ Σ_u h_vu]`, `[B, N, 2H]`.
//! - [`dot`] (Social Attention): scaled dot product of a projection of `h_vv` with projections
//!   of each `h_vu`, softmax over the neighbours, `[h_vv ‖ Σ_u w_vu h_vu]`, `[B, N, 2H]`; zero
//!   context when a node has no neighbour.
//! - [`multinode`] (the paper, Eqs. 5–10): for every edge state `a = softmax(PReLU(h)) ⊙ h`
//!   (softmax over the H features), then the temporal and all present spatial/obstacle results
//!   concatenated and averaged: `H_v = (a_vv + Σ_u a_vu) / (1 + #neighbours)`, `[B, N, H]`.

use burn::nn::{Linear, PRelu};
use burn::tensor::Tensor;
use burn::tensor::activation::softmax;

/// Obstacle edge states `[B, N, O, H]` and their mask `[B, N, O]`.
pub type ObstacleEdges = Option<(Tensor<4>, Tensor<3>)>;

fn neighbours(hs: Tensor<4>, pm: Tensor<3>, ho: ObstacleEdges) -> (Tensor<4>, Tensor<3>) {
    match ho {
        Some((ho, om)) => (Tensor::cat(vec![hs, ho], 2), Tensor::cat(vec![pm, om], 2)),
        None => (hs, pm),
    }
}

/// Structural-RNN: the temporal state beside the sum of the neighbour states.
pub fn sum(ht: Tensor<3>, hs: Tensor<4>, pm: Tensor<3>, ho: ObstacleEdges) -> Tensor<3> {
    let (h, m) = neighbours(hs, pm, ho);
    let [b, n, _, hd] = h.dims();
    let s = (h * m.unsqueeze_dim::<4>(3)).sum_dim(2).reshape([b, n, hd]);
    Tensor::cat(vec![ht, s], 2)
}

/// Social Attention: scaled dot-product attention of the temporal state over the neighbours.
pub fn dot(
    query: &Linear,
    key: &Linear,
    ht: Tensor<3>,
    hs: Tensor<4>,
    pm: Tensor<3>,
    ho: ObstacleEdges,
) -> Tensor<3> {
    let (h, m) = neighbours(hs, pm, ho);
    let [b, n, k, hd] = h.dims();
    let q = query.forward(ht.clone().reshape([b * n, hd]));
    let a = q.dims()[1];
    let q = q.reshape([b, n, 1, a]);
    let kk = key
        .forward(h.clone().reshape([b * n * k, hd]))
        .reshape([b, n, k, a]);
    let scores = (kk * q).sum_dim(3).reshape([b, n, k]) / (a as f64).sqrt();
    // Absent neighbours get −1e9 before the softmax, and weight 0 after it (a node without any
    // neighbour then has an all-zero context instead of a uniform average of padding).
    let scores = scores + (m.clone() - 1.0) * 1e9;
    let w = softmax(scores, 2) * m;
    let ctx = (h * w.unsqueeze_dim::<4>(3)).sum_dim(2).reshape([b, n, hd]);
    Tensor::cat(vec![ht, ctx], 2)
}

/// `softmax(PReLU(h)) ⊙ h` over the last (feature) dimension.
pub fn multinode_embed<const D: usize>(prelu: &PRelu, h: Tensor<D>) -> Tensor<D> {
    softmax(prelu.forward(h.clone()), D - 1) * h
}

/// The paper's multi-node attention.
pub fn multinode(
    prelu: &PRelu,
    ht: Tensor<3>,
    hs: Tensor<4>,
    pm: Tensor<3>,
    ho: ObstacleEdges,
) -> Tensor<3> {
    let (h, m) = neighbours(hs, pm, ho);
    let [b, n, _, hd] = h.dims();
    let at = multinode_embed(prelu, ht);
    let an = (multinode_embed(prelu, h) * m.clone().unsqueeze_dim::<4>(3))
        .sum_dim(2)
        .reshape([b, n, hd]);
    let count = m.sum_dim(2).reshape([b, n, 1]) + 1.0;
    (at + an) / count
}
