//! How well a scene's obstacles fit its ground-truth tracks: the curation check.
//!
//! Two shares, both of the ground truth itself: positions strictly inside a solid obstacle
//! (disc, bench, building or car polygon), and steps (consecutive samples of one pedestrian)
//! whose straight segment crosses a wall line (walls have no inside). Shop entrances are walls
//! with a door gap, so walking in through the door counts as neither.

use serde::Serialize;

use super::recording::Recording;

/// The measured fit of obstacles to tracks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleFit {
    pub positions: usize,
    pub positions_inside: usize,
    pub inside_pct: f64,
    pub steps: usize,
    pub steps_crossing_walls: usize,
    pub wall_crossing_pct: f64,
    /// Positions inside, per obstacle label (only those with any).
    pub inside_by_obstacle: Vec<(String, usize)>,
}

/// Measures the fit over recordings (each with its own obstacles).
pub fn obstacle_fit(recs: &[Recording]) -> ObstacleFit {
    let mut positions = 0;
    let mut inside = 0;
    let mut steps = 0;
    let mut crossing = 0;
    let mut by: std::collections::BTreeMap<String, usize> = Default::default();
    for rec in recs {
        for r in &rec.rows {
            positions += 1;
            let hits: Vec<&crate::geometry::Obstacle> = rec
                .obstacles
                .iter()
                .filter(|o| o.contains([r.x, r.y]))
                .collect();
            if !hits.is_empty() {
                inside += 1;
            }
            for o in hits {
                *by.entry(o.label.clone()).or_default() += 1;
            }
        }
        for track in rec.tracks().values() {
            for s in track.windows(2) {
                steps += 1;
                if rec
                    .obstacles
                    .iter()
                    .any(|o| o.segment_crosses_wall(s[0].1, s[1].1))
                {
                    crossing += 1;
                }
            }
        }
    }
    let pct = |n: usize, d: usize| {
        if d == 0 {
            0.0
        } else {
            100.0 * n as f64 / d as f64
        }
    };
    ObstacleFit {
        positions,
        positions_inside: inside,
        inside_pct: pct(inside, positions),
        steps,
        steps_crossing_walls: crossing,
        wall_crossing_pct: pct(crossing, steps),
        inside_by_obstacle: by.into_iter().collect(),
    }
}
