//! The obstacle term of the training loss (`TrainConfig::obstacle_loss`): the plain-array
//! constants that [`obstacle_penetration`] turns into a penalty on the predicted means.
//!
//! Why a loss term and not only the obstacle edges: with the edges alone the CV-origin H-H-O
//! still continues the observed velocity into a lamp post as often as H-H, which cannot see it
//! (README, "Obstacles in the loss"). The term says what the edges are for: a predicted position
//! within the body radius of an obstacle costs its depth in that margin.
//!
//! **Where it applies.** At every predicted step of every present agent whose true position at
//! that step is clear of every obstacle by the body radius, so where a walker's true path
//! brushes an obstacle outline (the annotated outlines are approximate: zara2's true futures
//! touch one in 7.35 % of its test agents) the truth, not the outline, wins. The true positions
//! enter the loss only, as targets do; the model's inputs never see them.
//!
//! **How it is differentiable.** The nearest obstacle's boundary point `b` and outward normal
//! `n` are found (parry2d, [`Obstacle::boundary_point`]) at the predicted position `p = from +
//! μ` the rollout reached, read back from the forward pass; the signed distance is linearised
//! there, `sd(from + μ) ≈ n·(from − b) + n·μ`, exact for a flat boundary, so the penalty
//! `max(0, r − sd)` is `max(0, c − n·μ)` with `c = r − n·(from − b)`, and its gradient flows
//! through `μ` alone.
//!
//! [`obstacle_penetration`]: crate::model::forecaster::obstacle_penetration

use burn::tensor::{Tensor, TensorData};

use super::TrainError;
use super::step::fed_position;
use crate::data::Protocol;
use crate::geometry::{Obstacle, Point};
use crate::model::ModelError;
use crate::model::backend::Device;
use crate::model::batch::{Dims, GraphWindow, rot};

/// The margin the term keeps predicted positions out of: the body radius of the obstacle
/// collision metric (`MetricConfig::default().body_radius_m`, tested below), so the term asks
/// for what the table scores.
pub const OBSTACLE_MARGIN_M: f64 = 0.2;

/// The term's constants for a batch: `normal [pred, B·N, 2]` in the head's frame and `offset
/// [pred, B·N, 1]`, zero where no term applies.
pub struct ObstacleTerm {
    pub normal: Tensor<3>,
    pub offset: Tensor<3>,
}

/// A window's obstacles with their bounding boxes (computed once, not per query), and the
/// margin the term keeps clear.
struct Margin<'a> {
    obstacles: &'a [Obstacle],
    boxes: Vec<[f64; 4]>,
    radius_m: f64,
}

impl<'a> Margin<'a> {
    fn new(obstacles: &'a [Obstacle], radius_m: f64) -> Self {
        Margin {
            obstacles,
            boxes: obstacles.iter().map(|o| o.bounds()).collect(),
            radius_m,
        }
    }

    /// The obstacle nearest to `p` by signed distance (negative inside), if one is within the
    /// margin: its boundary point and the signed distance. Obstacles whose boxes are farther
    /// than the margin are skipped without a parry2d query.
    fn within(&self, p: Point) -> Option<(Point, f64)> {
        let r = self.radius_m;
        self.obstacles
            .iter()
            .zip(&self.boxes)
            .filter(|&(_, &[x0, y0, x1, y1])| {
                p[0] >= x0 - r && p[0] <= x1 + r && p[1] >= y0 - r && p[1] <= y1 + r
            })
            .map(|(o, _)| o.boundary_point(p))
            .filter(|(b, sd)| *sd < r && b[0].is_finite() && b[1].is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// One (step, agent)'s normal (world frame) and offset, if the term applies: the predicted
    /// position `p` reached from `from` is within the margin and the true position `truth` is
    /// not.
    fn constraint(&self, from: Point, p: Point, truth: Point) -> Option<(Point, f64)> {
        if self.within(truth).is_some() {
            return None;
        }
        let (b, sd) = self.within(p)?;
        let (dx, dy) = (p[0] - b[0], p[1] - b[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len < 1e-9 {
            // On the outline itself: no direction to push along (a measure-zero case).
            return None;
        }
        // p − b points out of the obstacle outside it and into it inside.
        let sign = if sd < 0.0 { -1.0 } else { 1.0 };
        let n = [sign * dx / len, sign * dy / len];
        let offset = self.radius_m - (n[0] * (from[0] - b[0]) + n[1] * (from[1] - b[1]));
        Some((n, offset))
    }
}

/// The term's constants for the batch `gws` whose forward pass gave `out [pred, B·N, 5]` (the
/// mean displacements read back): the positions each step starts from are the rollout's, as
/// `train::step::training_forward` fed them (the model's own for the windows `free` marks, the
/// truth for the others).
pub fn obstacle_term(
    gws: &[GraphWindow<'_>],
    free: &[bool],
    out: &Tensor<3>,
    dims: Dims,
    protocol: &Protocol,
    radius_m: f64,
    device: &Device,
) -> Result<ObstacleTerm, TrainError> {
    let (b, n, pred, obs) = (dims.b, dims.n, protocol.pred, protocol.obs);
    let mu: Vec<f32> = out
        .clone()
        .try_into_vec_as::<f32>()
        .map_err(|e| ModelError::Tensor(format!("{e:?}")))?;
    let mut normal = vec![0.0f32; pred * b * n * 2];
    let mut offset = vec![0.0f32; pred * b * n];
    for (bi, w) in gws.iter().enumerate() {
        let margin = Margin::new(w.obstacles, radius_m);
        for (i, track) in w.positions.iter().enumerate() {
            let mut from = track[obs - 1];
            for s in 0..pred {
                let k = (s * b + bi) * n + i;
                let p = fed_position(from, [mu[k * 5], mu[k * 5 + 1]], w.angle_rad);
                let truth = track[obs + s];
                if let Some((nw, c)) = margin.constraint(from, p, truth) {
                    normal[2 * k..2 * k + 2].copy_from_slice(&rot(w.angle_rad, nw));
                    offset[k] = c as f32;
                }
                from = if free[bi] { p } else { truth };
            }
        }
    }
    Ok(ObstacleTerm {
        normal: Tensor::from_data(TensorData::new(normal, [pred, b * n, 2]), device),
        offset: Tensor::from_data(TensorData::new(offset, [pred, b * n, 1]), device),
    })
}

#[cfg(test)]
mod tests {
    use super::{Margin, OBSTACLE_MARGIN_M};
    use crate::eval::score::MetricConfig;
    use crate::geometry::{Geometry, Obstacle, ObstacleKind};

    fn post() -> Vec<Obstacle> {
        vec![Obstacle::new(
            ObstacleKind::LampPost,
            "post".into(),
            Geometry::Disc {
                center: [0.0, 0.0],
                radius_m: 0.5,
            },
            None,
        )]
    }

    /// Walking in +x towards a post of radius 0.5 at the origin, from x = −1.5: a step to
    /// x = −0.6 is 0.1 m from the outline, 0.1 m inside the 0.2 m margin, and the linearised
    /// penalty c − n·μ gives that depth.
    #[test]
    fn the_penalty_is_the_depth_in_the_margin() {
        let (from, p, truth) = ([-1.5, 0.0], [-0.6, 0.0], [-1.0, 1.0]);
        let (n, c) = Margin::new(&post(), 0.2)
            .constraint(from, p, truth)
            .expect("within the margin");
        assert!((n[0] + 1.0).abs() < 1e-6 && n[1].abs() < 1e-6, "{n:?}");
        let mu = [p[0] - from[0], p[1] - from[1]];
        let depth = c - (n[0] * mu[0] + n[1] * mu[1]);
        assert!((depth - 0.1).abs() < 1e-6, "{depth}");
        // Inside the post: the normal still points out, the depth counts the radius too.
        let p = [-0.3, 0.0];
        let (n, c) = Margin::new(&post(), 0.2)
            .constraint(from, p, truth)
            .expect("inside");
        let depth = c - (n[0] * (p[0] - from[0]) + n[1] * (p[1] - from[1]));
        assert!(
            (n[0] + 1.0).abs() < 1e-6 && (depth - 0.4).abs() < 1e-6,
            "{n:?} {depth}"
        );
    }

    #[test]
    fn the_margin_is_the_collision_metrics_body_radius() {
        assert_eq!(OBSTACLE_MARGIN_M, MetricConfig::default().body_radius_m);
    }

    /// No term where the prediction is clear, or where the truth itself is within the margin.
    #[test]
    fn no_term_when_clear_or_when_the_truth_brushes_the_outline() {
        let from = [-1.5, 0.0];
        assert!(
            Margin::new(&post(), 0.2)
                .constraint(from, [-0.8, 0.0], [-1.0, 1.0])
                .is_none()
        );
        assert!(
            Margin::new(&post(), 0.2)
                .constraint(from, [-0.6, 0.0], [-0.65, 0.0])
                .is_none()
        );
    }
}
