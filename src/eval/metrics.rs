//! The metric functions, each a pure function on plain arrays (no burn).
//!
//! - ADE / FDE in metres, and best-of-K per agent (minADE_K and minFDE_K chosen independently,
//!   the Social-STGCNN / Trajectron++ rule);
//! - pedestrian collisions exactly as Trajnet++ `trajnetplusplustools.metrics.collision`;
//! - obstacle collisions as a swept disc against parry2d shapes.

use crate::geometry::{Obstacle, Point, dist};

/// Average displacement error: mean Euclidean distance over the predicted steps.
pub fn ade(pred: &[Point], gt: &[Point]) -> f64 {
    debug_assert_eq!(pred.len(), gt.len());
    pred.iter().zip(gt).map(|(p, g)| dist(*p, *g)).sum::<f64>() / pred.len() as f64
}

/// Final displacement error: distance at the last predicted step.
pub fn fde(pred: &[Point], gt: &[Point]) -> f64 {
    dist(pred[pred.len() - 1], gt[gt.len() - 1])
}

/// Best-of-K for one agent: (min over samples of ADE, min over samples of FDE), each minimum
/// taken on its own (the sample with the best ADE need not be the one with the best FDE).
pub fn min_ade_fde(samples: &[Vec<Point>], gt: &[Point]) -> (f64, f64) {
    samples
        .iter()
        .fold((f64::INFINITY, f64::INFINITY), |(a, f), s| {
            (a.min(ade(s, gt)), f.min(fde(s, gt)))
        })
}

/// Trajnet++ collision parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PedCollisionRule {
    /// Person radius; a collision is a distance ≤ 2 × radius.
    pub person_radius_m: f64,
    /// Parts each step is split into; `inter_parts + 1` parameter-synchronous points per step.
    pub inter_parts: usize,
}

impl Default for PedCollisionRule {
    fn default() -> Self {
        PedCollisionRule {
            person_radius_m: 0.1,
            inter_parts: 2,
        }
    }
}

/// Whether two tracks collide, as `trajnetplusplustools.metrics.collision` decides:
/// keep only the frames both tracks have (in `path1`'s order); for each consecutive pair of
/// those, compare `inter_parts + 1` evenly spaced points of the two steps (same parameter on
/// both, endpoints and midpoint included for 2 parts); collision if any distance ≤ 2 r.
/// Like the original, a single common frame gives no step and so no collision.
pub fn trajnet_collision(
    path1: &[(i64, Point)],
    path2: &[(i64, Point)],
    rule: &PedCollisionRule,
) -> bool {
    let p1: Vec<Point> = path1
        .iter()
        .filter(|(f, _)| path2.iter().any(|(g, _)| g == f))
        .map(|(_, p)| *p)
        .collect();
    let p2: Vec<Point> = path2
        .iter()
        .filter(|(f, _)| path1.iter().any(|(g, _)| g == f))
        .map(|(_, p)| *p)
        .collect();
    if p1.len() != p2.len() {
        // Only possible with repeated frames, which no track has.
        return false;
    }
    let parts = rule.inter_parts.max(1);
    let limit = 2.0 * rule.person_radius_m;
    for i in 0..p1.len().saturating_sub(1) {
        for k in 0..=parts {
            let t = k as f64 / parts as f64;
            let a = [
                p1[i][0] + t * (p1[i + 1][0] - p1[i][0]),
                p1[i][1] + t * (p1[i + 1][1] - p1[i][1]),
            ];
            let b = [
                p2[i][0] + t * (p2[i + 1][0] - p2[i][0]),
                p2[i][1] + t * (p2[i + 1][1] - p2[i][1]),
            ];
            if dist(a, b) <= limit {
                return true;
            }
        }
    }
    false
}

/// Whether a disc of `body_radius_m` moving along `path` (consecutive points joined by straight
/// steps) touches any obstacle. Cheap bounding-box rejection first, then parry2d.
pub fn path_hits_obstacles(
    path: &[Point],
    obstacles: &[Obstacle],
    bounds: &[[f64; 4]],
    body_radius_m: f64,
) -> bool {
    path.windows(2).any(|s| {
        let (a, b) = (s[0], s[1]);
        let lo = [
            a[0].min(b[0]) - body_radius_m,
            a[1].min(b[1]) - body_radius_m,
        ];
        let hi = [
            a[0].max(b[0]) + body_radius_m,
            a[1].max(b[1]) + body_radius_m,
        ];
        obstacles.iter().zip(bounds).any(|(o, bb)| {
            let overlaps = !(hi[0] < bb[0] || lo[0] > bb[2] || hi[1] < bb[1] || lo[1] > bb[3]);
            // A solid polygon can contain the whole path without its box touching the
            // segment's inflated box only if the box overlaps, so the rejection is exact.
            overlaps && o.swept_disc_hits(a, b, body_radius_m)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_track_has_unit_errors() {
        // A straight track shifted sideways by 1 m: every step is 1 m off.
        let gt: Vec<Point> = (0..12).map(|t| [t as f64 * 0.5, 0.0]).collect();
        let pred: Vec<Point> = gt.iter().map(|p| [p[0], p[1] + 1.0]).collect();
        assert!((ade(&pred, &gt) - 1.0).abs() < 1e-12);
        assert!((fde(&pred, &gt) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn midpoint_only_crossing_collides() {
        // Two agents swap places diagonally: at the step ends they are 2 m apart, at the
        // midpoint both are at (1, 1). Only the midpoint check (inter_parts = 2) sees it.
        let a = [(0, [0.0, 0.0]), (10, [2.0, 2.0])];
        let b = [(0, [2.0, 0.0]), (10, [0.0, 2.0])];
        assert!(trajnet_collision(&a, &b, &PedCollisionRule::default()));
        let ends_only = PedCollisionRule {
            inter_parts: 1,
            ..Default::default()
        };
        assert!(!trajnet_collision(&a, &b, &ends_only));
    }

    #[test]
    fn single_common_frame_is_no_collision() {
        // Trajnet++ quirk kept on purpose: one shared frame gives no step to check.
        let a = [(0, [0.0, 0.0]), (10, [1.0, 0.0])];
        let b = [(10, [1.0, 0.0])];
        assert!(!trajnet_collision(&a, &b, &PedCollisionRule::default()));
    }

    #[test]
    fn threshold_is_inclusive() {
        let a = [(0, [0.0, 0.0]), (10, [1.0, 0.0])];
        let b = [(0, [0.0, 0.2]), (10, [1.0, 0.2])];
        assert!(trajnet_collision(&a, &b, &PedCollisionRule::default()));
        let c = [(0, [0.0, 0.2001]), (10, [1.0, 0.2001])];
        assert!(!trajnet_collision(&a, &c, &PedCollisionRule::default()));
    }

    #[test]
    fn best_of_k_minima_are_independent() {
        let gt = vec![[0.0, 0.0], [1.0, 0.0]];
        // Sample A: ADE 0.55, FDE 1.0; sample B: ADE 0.6, FDE 0.2.
        let a = vec![[0.1, 0.0], [1.0, 1.0]];
        let b = vec![[1.0, 0.0], [1.2, 0.0]];
        let (ma, mf) = min_ade_fde(&[a, b], &gt);
        assert!((ma - 0.55).abs() < 1e-12, "{ma}");
        assert!((mf - 0.2).abs() < 1e-12, "{mf}");
    }
}
