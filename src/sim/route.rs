//! Routing around obstacles: a floor field per destination.
//!
//! The scene is rasterised once into cells of about 0.2 m with each cell's clearance (distance to
//! the nearest obstacle). Dijkstra from the destination's cells (8-connected, no corner cutting,
//! cells near obstacles cost more, cells a body cannot occupy are blocked) gives every cell its
//! walking distance to the goal; each cell then stores a *waypoint*: the farthest cell along its
//! steepest-descent chain (up to [`LOOKAHEAD`] cells) that is in straight, clear sight. The
//! driving term steers towards the waypoint of the agent's cell, so a goal behind a bench or
//! across a building is reached around it, along a taut path.
//!
//! We chose a grid field over a visibility graph because its cost is per destination, not per
//! agent (the N = 1000 plaza spawns thousands of agents), and it handles walls, doors and
//! non-convex buildings without special cases.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::forces::{V2, grid_index};
use crate::geometry::Obstacle;
use crate::scenario::{Rect, Region};

/// Cells followed down the descent chain when looking for a waypoint.
pub const LOOKAHEAD: usize = 20;
/// Extra clearance beyond the body radius within which cells cost more (keeps paths off walls).
pub const COMFORT_M: f64 = 0.5;

/// The rasterised scene: cell geometry and clearance per cell.
#[derive(Debug, Clone)]
pub struct Raster {
    pub origin: V2,
    pub cell_m: f64,
    pub nx: usize,
    pub ny: usize,
    /// Distance from each cell centre to the nearest obstacle, capped at 5 m.
    pub clearance: Vec<f32>,
    /// The same, counting the edge of the bounds as an obstacle too: paths keep off the
    /// invisible frame where there is room (cost and sight lines), but the edge blocks nothing.
    pub comfort: Vec<f32>,
}

/// The raster of `bounds`: cell size (metres) and cells in x and y, as floats so that the
/// scenario limits can size an absurd scene without overflowing (`scenario::limits`).
pub fn raster_dims(bounds: &Rect) -> (f64, f64, f64) {
    let w = bounds.max[0] - bounds.min[0];
    let h = bounds.max[1] - bounds.min[1];
    let cell_m = 0.2f64.max((w * h / 250_000.0).sqrt());
    (
        cell_m,
        (w / cell_m).ceil().max(1.0),
        (h / cell_m).ceil().max(1.0),
    )
}

impl Raster {
    /// Rasterises `bounds` with cells of about 0.2 m (coarser for huge scenes, at most ~250 000
    /// cells).
    pub fn new(bounds: &Rect, obstacles: &[Obstacle]) -> Raster {
        let (cell_m, nx, ny) = raster_dims(bounds);
        let (nx, ny) = (nx as usize, ny as usize);
        let boxes: Vec<[f64; 4]> = obstacles.iter().map(|o| o.bounds()).collect();
        let mut clearance = vec![5.0f32; nx * ny];
        let mut comfort = vec![5.0f32; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let p = [
                    bounds.min[0] + (i as f64 + 0.5) * cell_m,
                    bounds.min[1] + (j as f64 + 0.5) * cell_m,
                ];
                let mut c = 5.0f64;
                for (o, b) in obstacles.iter().zip(&boxes) {
                    let dx = (b[0] - p[0]).max(p[0] - b[2]).max(0.0);
                    let dy = (b[1] - p[1]).max(p[1] - b[3]).max(0.0);
                    if dx * dx + dy * dy < c * c {
                        c = c.min(o.distance(p));
                    }
                }
                clearance[j * nx + i] = c as f32;
                let edge = (p[0] - bounds.min[0])
                    .min(bounds.max[0] - p[0])
                    .min(p[1] - bounds.min[1])
                    .min(bounds.max[1] - p[1])
                    .max(0.0);
                comfort[j * nx + i] = c.min(edge) as f32;
            }
        }
        Raster {
            origin: bounds.min,
            cell_m,
            nx,
            ny,
            clearance,
            comfort,
        }
    }

    /// The cell containing `p` (clamped to the grid).
    #[inline]
    pub fn cell(&self, p: V2) -> usize {
        let i = grid_index(p[0] - self.origin[0], self.cell_m, self.nx);
        let j = grid_index(p[1] - self.origin[1], self.cell_m, self.ny);
        j * self.nx + i
    }

    #[inline]
    pub fn center(&self, c: usize) -> V2 {
        [
            self.origin[0] + ((c % self.nx) as f64 + 0.5) * self.cell_m,
            self.origin[1] + ((c / self.nx) as f64 + 0.5) * self.cell_m,
        ]
    }
}

/// The floor field of one destination for bodies of one radius.
#[derive(Debug, Clone)]
pub struct Field {
    /// Walking distance (weighted) to the destination per cell; infinite where unreachable.
    pub dist: Vec<f32>,
    /// Waypoint per cell (see the module doc).
    pub waypoint: Vec<[f32; 2]>,
    /// Fallback target when a cell is unreachable: the destination's centre.
    pub goal: V2,
}

fn region_center(r: &Region) -> V2 {
    match r {
        Region::Rect(r) => r.center(),
        Region::Door { center, .. } => *center,
    }
}

impl Field {
    /// Builds the field of `dest` for bodies of `radius_m`.
    pub fn new(raster: &Raster, dest: &Region, radius_m: f64) -> Field {
        let n = raster.nx * raster.ny;
        let hard = radius_m as f32 + 0.02;
        let blocked: Vec<bool> = raster.clearance.iter().map(|&c| c < hard).collect();
        let cost: Vec<f32> = raster
            .comfort
            .iter()
            .map(|&c| {
                let excess = (c as f64 - radius_m) / COMFORT_M;
                (1.0 + 3.0 * (1.0 - excess).clamp(0.0, 1.0)) as f32
            })
            .collect();
        let mut dist = vec![f32::INFINITY; n];
        let mut heap = BinaryHeap::new();
        let mut goal_cells = Vec::new();
        for (c, &b) in blocked.iter().enumerate() {
            if !b && dest.reached(raster.center(c)) {
                goal_cells.push(c);
            }
        }
        if goal_cells.is_empty() {
            // A door narrower than the grid resolution: use the cell of its centre.
            goal_cells.push(raster.cell(region_center(dest)));
        }
        for &c in &goal_cells {
            dist[c] = 0.0;
            heap.push(Reverse((0u32, c)));
        }
        let (nx, ny) = (raster.nx as isize, raster.ny as isize);
        const NB: [(isize, isize, f32); 8] = [
            (1, 0, 1.0),
            (-1, 0, 1.0),
            (0, 1, 1.0),
            (0, -1, 1.0),
            (1, 1, std::f32::consts::SQRT_2),
            (1, -1, std::f32::consts::SQRT_2),
            (-1, 1, std::f32::consts::SQRT_2),
            (-1, -1, std::f32::consts::SQRT_2),
        ];
        // Distances as ordered bits: non-negative f32 compare like their bit patterns.
        while let Some(Reverse((db, c))) = heap.pop() {
            let d = f32::from_bits(db);
            if d > dist[c] {
                continue;
            }
            let (ci, cj) = ((c % raster.nx) as isize, (c / raster.nx) as isize);
            for (di, dj, len) in NB {
                let (i, j) = (ci + di, cj + dj);
                if i < 0 || j < 0 || i >= nx || j >= ny {
                    continue;
                }
                let m = (j * nx + i) as usize;
                if blocked[m] {
                    continue;
                }
                if di != 0 && dj != 0 {
                    let a = (cj * nx + i) as usize;
                    let b = (j * nx + ci) as usize;
                    if blocked[a] || blocked[b] {
                        continue;
                    }
                }
                let nd = d + len * 0.5 * (cost[c] + cost[m]);
                if nd < dist[m] {
                    dist[m] = nd;
                    heap.push(Reverse((nd.to_bits(), m)));
                }
            }
        }
        // Next hop: the neighbour with the smallest distance.
        let next: Vec<usize> = (0..n)
            .map(|c| {
                let (ci, cj) = ((c % raster.nx) as isize, (c / raster.nx) as isize);
                let mut best = (dist[c], c);
                for (di, dj, _) in NB {
                    let (i, j) = (ci + di, cj + dj);
                    if i < 0 || j < 0 || i >= nx || j >= ny {
                        continue;
                    }
                    let m = (j * nx + i) as usize;
                    if di != 0 && dj != 0 {
                        let a = (cj * nx + i) as usize;
                        let b = (j * nx + ci) as usize;
                        if blocked[a] || blocked[b] {
                            continue;
                        }
                    }
                    if dist[m] < best.0 {
                        best = (dist[m], m);
                    }
                }
                best.1
            })
            .collect();
        let sight = (radius_m + 0.25) as f32;
        let waypoint = (0..n)
            .map(|c| {
                let p = raster.center(c);
                if !dist[c].is_finite() {
                    return [p[0] as f32, p[1] as f32];
                }
                let need = sight.min(raster.comfort[c]);
                let mut best = next[c];
                let mut cur = next[c];
                for _ in 0..LOOKAHEAD {
                    if !clear_line(raster, p, raster.center(cur), need) {
                        break;
                    }
                    best = cur;
                    if dist[cur] == 0.0 {
                        break;
                    }
                    cur = next[cur];
                }
                let w = raster.center(best);
                [w[0] as f32, w[1] as f32]
            })
            .collect();
        Field {
            dist,
            waypoint,
            goal: region_center(dest),
        }
    }

    /// The waypoint an agent at `p` steers to.
    #[inline]
    pub fn waypoint(&self, raster: &Raster, p: V2) -> V2 {
        let c = raster.cell(p);
        if self.dist[c].is_finite() {
            let w = self.waypoint[c];
            return [w[0] as f64, w[1] as f64];
        }
        // Pushed into a blocked cell: take the best reachable neighbour's waypoint.
        let (ci, cj) = ((c % raster.nx) as isize, (c / raster.nx) as isize);
        let mut best: Option<(f32, usize)> = None;
        for dj in -1..=1 {
            for di in -1..=1 {
                let (i, j) = (ci + di, cj + dj);
                if i < 0 || j < 0 || i >= raster.nx as isize || j >= raster.ny as isize {
                    continue;
                }
                let m = (j * raster.nx as isize + i) as usize;
                if self.dist[m].is_finite() && best.is_none_or(|b| self.dist[m] < b.0) {
                    best = Some((self.dist[m], m));
                }
            }
        }
        match best {
            Some((_, m)) => raster.center(m),
            None => self.goal,
        }
    }
}

/// Whether every cell along `a`–`b` (sampled every half cell) has comfort clearance ≥ `need`.
fn clear_line(raster: &Raster, a: V2, b: V2, need: f32) -> bool {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let k = (len / (0.5 * raster.cell_m)).ceil() as usize;
    (0..=k).all(|s| {
        let t = if k == 0 { 0.0 } else { s as f64 / k as f64 };
        let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        raster.comfort[raster.cell(p)] >= need
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Geometry, ObstacleKind};

    fn wall(a: V2, b: V2) -> Obstacle {
        Obstacle::new(
            ObstacleKind::Wall,
            "w".into(),
            Geometry::Walls {
                chains: vec![vec![a, b]],
            },
            None,
        )
    }

    #[test]
    fn field_routes_through_the_gap_in_a_wall() {
        // A 10 m × 10 m room split by a wall at x = 5 with a 2 m gap at y 4..6; the goal is the
        // strip x ≥ 9. From (1, 1) the shortest walk passes the gap's lower end (5, 4.22) (wall
        // end + body radius): |(1,1)→(5,4.22)| + 4 = 5.14 + 4 = 9.14 m, which the 8-connected,
        // comfort-weighted field may exceed by ~10 %; the first waypoint lies up towards the
        // gap, not east into the wall.
        let bounds = Rect {
            min: [0.0, 0.0],
            max: [10.0, 10.0],
        };
        let obstacles = vec![wall([5.0, 0.0], [5.0, 4.0]), wall([5.0, 6.0], [5.0, 10.0])];
        let raster = Raster::new(&bounds, &obstacles);
        let goal = Region::Rect(Rect {
            min: [9.0, 0.0],
            max: [10.0, 10.0],
        });
        let field = Field::new(&raster, &goal, 0.2);
        let d = field.dist[raster.cell([1.0, 1.0])] as f64 * raster.cell_m;
        assert!((9.1..10.5).contains(&d), "walking distance {d}");
        let w = field.waypoint(&raster, [1.0, 1.0]);
        assert!(w[0] <= 5.0 && w[1] > 1.5, "waypoint {w:?}");
        // Behind the wall, right next to it, the way round is long; the straight line would be 0.8 m.
        let behind = field.dist[raster.cell([4.6, 1.0])] as f64 * raster.cell_m;
        assert!(behind > 8.0, "{behind}");
        // Cells a body cannot occupy are unreachable.
        assert!(field.dist[raster.cell([5.0, 2.0])].is_infinite());
    }
}
