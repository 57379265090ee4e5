//! The overlap bound: bodies pushed apart after the physics step.
//!
//! rapier2d's contacts are soft: under a dense crowd's pushing, discs sink into each other (the
//! plaza at N = 1000 reached a minimum pair gap of −0.10 m, 7.7 % of samples with a neighbour
//! closer than 0.4 m). With `social_force.separate_bodies` the simulation follows each step with
//! a position projection in the manner of position-based dynamics (Müller et al. 2007): every
//! overlapping pair is moved apart along its line of centres, half the overlap each, in a few
//! Gauss–Seidel sweeps; a move that would bring a body nearer than its radius to an obstacle is
//! not made (the obstacle wins). Velocities are left to the next step's forces. Before the
//! pairs, a body that sank into an obstacle by more than the simulator's tolerance is moved out
//! of it ([`push_out_of_obstacles`]).
//!
//! Pairs are separated to the sum of their radii plus [`SKIN_M`], not to touching: projected
//! to exactly touching, the N = 1000 plaza's bodies were left overlapping by fractions of a
//! millimetre (the sweeps' residue, positions stored as f32 by rapier, written to 0.1 mm), so
//! 2.35 % of its recorded samples had a neighbour closer than 0.4 m although only 0.008 % were
//! closer than 0.399 m. The skin is far below anything the forces or the metrics resolve.

use super::forces::V2;

/// Sweeps per step; each removes most of what the previous left (three bring the N = 1000
/// plaza's deepest overlap from about 0.1 m to about a millimetre).
pub const SWEEPS: usize = 3;

/// Gap the projection leaves between the discs it separates, metres (module doc).
pub const SKIN_M: f64 = 0.001;

/// Moves overlapping discs apart (module doc). `free(i, p)` says whether disc `i` may stand at
/// `p` (clear of obstacles). Pairs are found on a grid of cell `2·max radius`; they are visited
/// in index order, so the result depends only on the order of the input. Stops early after a
/// sweep that moved nothing. Returns the number of pair moves made.
pub fn separate(
    pos: &mut [V2],
    radius: &[f64],
    sweeps: usize,
    free: &dyn Fn(usize, V2) -> bool,
) -> usize {
    let n = pos.len();
    if n < 2 {
        return 0;
    }
    let cell = 2.0 * radius.iter().copied().fold(0.0, f64::max).max(1e-3);
    let mut moves = 0;
    for _ in 0..sweeps {
        let before = moves;
        let grid = Buckets::new(pos, cell);
        for i in 0..n {
            for j in grid.around(pos[i]) {
                if j > i {
                    moves += push_apart(pos, radius, i, j, free) as usize;
                }
            }
        }
        if moves == before {
            break;
        }
    }
    moves
}

/// The discs bucketed by grid cell (`(cell x, cell y, index)`, sorted), as they stood when built.
struct Buckets {
    lo: V2,
    cell: f64,
    sorted: Vec<(i64, i64, usize)>,
}

impl Buckets {
    fn new(pos: &[V2], cell: f64) -> Buckets {
        let lo = pos
            .iter()
            .fold([f64::INFINITY; 2], |m, p| [m[0].min(p[0]), m[1].min(p[1])]);
        let mut sorted: Vec<(i64, i64, usize)> = pos
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let (x, y) = Self::cell_of(p, lo, cell);
                (x, y, i)
            })
            .collect();
        sorted.sort_unstable();
        Buckets { lo, cell, sorted }
    }

    fn cell_of(p: V2, lo: V2, cell: f64) -> (i64, i64) {
        (
            ((p[0] - lo[0]) / cell).floor() as i64,
            ((p[1] - lo[1]) / cell).floor() as i64,
        )
    }

    /// The indices bucketed in the 3 × 3 cells around `p` (row by row, each cell in index order).
    fn around(&self, p: V2) -> impl Iterator<Item = usize> + '_ {
        let (ci, cj) = Self::cell_of(p, self.lo, self.cell);
        (-1i64..=1)
            .flat_map(move |dj| (-1i64..=1).map(move |di| (ci + di, cj + dj)))
            .flat_map(move |key| {
                let start = self.sorted.partition_point(|b| (b.0, b.1) < key);
                self.sorted[start..]
                    .iter()
                    .take_while(move |b| (b.0, b.1) == key)
                    .map(|b| b.2)
            })
    }
}

/// Moves discs `i` and `j` apart to [`SKIN_M`] between them if they are closer than half of
/// it; whether anything moved.
fn push_apart(
    pos: &mut [V2],
    radius: &[f64],
    i: usize,
    j: usize,
    free: &dyn Fn(usize, V2) -> bool,
) -> bool {
    let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
    let dist = d[0].hypot(d[1]);
    // Pushed when closer than half the skin beyond touching, so that a pair left at the skin
    // is not pushed again, sweep after sweep, for the f32 rounding of its positions.
    let overlap = radius[i] + radius[j] + SKIN_M - dist;
    if overlap <= 0.5 * SKIN_M {
        return false;
    }
    // Coincident centres: separate along x (deterministic).
    let u = if dist > 1e-9 {
        [d[0] / dist, d[1] / dist]
    } else {
        [1.0, 0.0]
    };
    let h = 0.5 * overlap;
    let pi = [pos[i][0] - u[0] * h, pos[i][1] - u[1] * h];
    let pj = [pos[j][0] + u[0] * h, pos[j][1] + u[1] * h];
    let (fi, fj) = (free(i, pi), free(j, pj));
    match (fi, fj) {
        (true, true) => {
            pos[i] = pi;
            pos[j] = pj;
        }
        // One side is against an obstacle: the other takes the whole overlap if it can.
        (false, true) => {
            let pj2 = [pos[j][0] + u[0] * overlap, pos[j][1] + u[1] * overlap];
            pos[j] = if free(j, pj2) { pj2 } else { pj };
        }
        (true, false) => {
            let pi2 = [pos[i][0] - u[0] * overlap, pos[i][1] - u[1] * overlap];
            pos[i] = if free(i, pi2) { pi2 } else { pi };
        }
        (false, false) => return false,
    }
    true
}

/// Moves every disc that has sunk into an obstacle by more than `tol`, and by at most half its
/// radius, out of it: to its radius plus [`SKIN_M`] from the boundary, along the boundary's
/// normal; returns how many moved. `boundary(p)` is the boundary point of the obstacle `p` is
/// deepest in (the smallest signed distance; negative inside a solid obstacle,
/// [`crate::geometry::Obstacle::boundary_point`]), `None` when no obstacle is near. A move that
/// `free` refuses (into another obstacle, out of the bounds) is not made.
///
/// Why: rapier's contact with an obstacle is soft too. Crowded against a wall beside a door, a
/// walker can sink into it by more than the simulator's 1 cm tolerance, which fails the whole
/// run ("the contact physics failed"; it ended a calibration of the benchmark's eth after its
/// first simulation, 1.7 cm deep). Deeper than half the radius it is left alone, and the run
/// still fails: a centre that crossed a wall (a line, with no inside) or entered a solid
/// obstacle is the physics failing, and which side it belongs on is no longer known. Only discs
/// past the tolerance move, so a run whose discs never were changes nowhere; one that was,
/// only between steps (deep after the physics step, then freed by the pairs' separation, or on
/// the step it left the scene), gets other tracks. In the shipped scenes none was (their files
/// came out the same bytes, docs/performance.md, "The overlap bound").
pub fn push_out_of_obstacles(
    pos: &mut [V2],
    radius: &[f64],
    tol: f64,
    boundary: &dyn Fn(V2) -> Option<(V2, f64)>,
    free: &dyn Fn(usize, V2) -> bool,
) -> usize {
    let mut moved = 0;
    for i in 0..pos.len() {
        let Some((b, sd)) = boundary(pos[i]) else {
            continue;
        };
        let depth = radius[i] - sd;
        if depth <= tol || depth > 0.5 * radius[i] {
            continue;
        }
        // The outward normal: from the boundary towards the centre outside, away from it inside.
        let d = [pos[i][0] - b[0], pos[i][1] - b[1]];
        let n = [d[0] / sd, d[1] / sd];
        let out = radius[i] + SKIN_M;
        let target = [b[0] + n[0] * out, b[1] + n[1] * out];
        if free(i, target) {
            pos[i] = target;
            moved += 1;
        }
    }
    moved
}

/// The deepest overlap over all pairs (0 when none).
pub fn deepest_overlap(pos: &[V2], radius: &[f64], cell: f64) -> f64 {
    let grid = Buckets::new(pos, cell);
    let mut worst: f64 = 0.0;
    for i in 0..pos.len() {
        for j in grid.around(pos[i]).filter(|&j| j > i) {
            let d = (pos[j][0] - pos[i][0]).hypot(pos[j][1] - pos[i][1]);
            worst = worst.max(radius[i] + radius[j] - d);
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_overlapping_pair_is_moved_apart_symmetrically_to_the_skin() {
        let mut p = vec![[0.0, 0.0], [0.3, 0.0]];
        assert_eq!(separate(&mut p, &[0.2, 0.2], 1, &|_, _| true), 1);
        assert_eq!(deepest_overlap(&p, &[0.2, 0.2], 0.4), 0.0);
        let h = 0.05 + SKIN_M / 2.0;
        assert!(
            (p[0][0] + h).abs() < 1e-12 && (p[1][0] - 0.3 - h).abs() < 1e-12,
            "{p:?}"
        );
    }

    #[test]
    fn touching_discs_are_moved_to_the_skin_and_discs_beyond_it_are_not() {
        let mut touching = vec![[0.0, 0.0], [0.4, 0.0]];
        assert_eq!(separate(&mut touching, &[0.2, 0.2], 1, &|_, _| true), 1);
        let gap = touching[1][0] - touching[0][0] - 0.4;
        assert!((gap - SKIN_M).abs() < 1e-12, "{gap}");
        // Left at the skin, or within its outer half, a pair is not pushed again.
        assert_eq!(separate(&mut touching, &[0.2, 0.2], 3, &|_, _| true), 0);
        let mut apart = vec![[0.0, 0.0], [0.4 + 0.6 * SKIN_M, 0.0]];
        assert_eq!(separate(&mut apart, &[0.2, 0.2], 3, &|_, _| true), 0);
        assert_eq!(apart, vec![[0.0, 0.0], [0.4 + 0.6 * SKIN_M, 0.0]]);
    }

    #[test]
    fn a_packed_cluster_is_left_with_at_most_a_centimetre_of_overlap() {
        // 49 discs of r 0.2 on a 0.3 m lattice: every neighbour overlaps by 0.1 m.
        let mut p: Vec<V2> = (0..49)
            .map(|k| [(k % 7) as f64 * 0.3, (k / 7) as f64 * 0.3])
            .collect();
        let r = vec![0.2; p.len()];
        let before = deepest_overlap(&p, &r, 0.4);
        assert!((before - 0.1).abs() < 1e-9);
        separate(&mut p, &r, 30, &|_, _| true);
        let left = deepest_overlap(&p, &r, 0.4);
        assert!(left < 0.01, "{left}");
    }

    /// The wall y = 0 (a line), as `boundary` answers for it.
    fn wall(p: V2) -> Option<(V2, f64)> {
        Some(([p[0], 0.0], p[1].abs()))
    }

    #[test]
    fn a_disc_sunk_into_a_wall_is_moved_out_to_the_skin_and_a_shallow_one_is_not() {
        // 2 cm into the wall from above, 0.5 cm, and 2 cm from below (a line has two sides).
        let mut p = vec![[0.0, 0.18], [1.0, 0.195], [2.0, -0.18]];
        let r = [0.2; 3];
        let moved = push_out_of_obstacles(&mut p, &r, 0.01, &wall, &|_, _| true);
        assert_eq!(moved, 2);
        assert!((p[0][1] - (0.2 + SKIN_M)).abs() < 1e-12, "{p:?}");
        assert_eq!(p[1], [1.0, 0.195]);
        assert!((p[2][1] + 0.2 + SKIN_M).abs() < 1e-12, "{p:?}");
        assert_eq!((p[0][0], p[2][0]), (0.0, 2.0));
    }

    #[test]
    fn a_disc_sunk_deeper_than_half_its_radius_or_refused_is_left_alone() {
        // The half-plane y < 0 as a solid obstacle: inside, the signed distance is negative.
        let solid = |p: V2| Some(([p[0], 0.0], p[1]));
        // 8 cm into it is moved out; 15 cm (past half the radius), and a centre inside, are not.
        let mut p = vec![[0.0, 0.12], [1.0, 0.05], [2.0, -0.05]];
        let moved = push_out_of_obstacles(&mut p, &[0.2; 3], 0.01, &solid, &|_, _| true);
        assert_eq!(moved, 1);
        assert!((p[0][1] - (0.2 + SKIN_M)).abs() < 1e-12, "{p:?}");
        assert_eq!((p[1], p[2]), ([1.0, 0.05], [2.0, -0.05]));
        // Refused by `free`, or with no obstacle near, nothing moves.
        let mut q = vec![[0.0, 0.1]];
        assert_eq!(
            push_out_of_obstacles(&mut q, &[0.2], 0.01, &wall, &|_, _| false),
            0
        );
        assert_eq!(
            push_out_of_obstacles(&mut q, &[0.2], 0.01, &|_| None, &|_, _| true),
            0
        );
        assert_eq!(q[0], [0.0, 0.1]);
    }

    #[test]
    fn a_disc_against_a_wall_stays_and_the_other_takes_the_whole_overlap() {
        // Disc 0 may not move left of x = 0 (a wall); disc 1 overlaps it by 0.1 m.
        let mut p = vec![[0.0, 0.0], [0.3, 0.0]];
        separate(&mut p, &[0.2, 0.2], 1, &|i, q| i != 0 || q[0] >= 0.0);
        assert_eq!(deepest_overlap(&p, &[0.2, 0.2], 0.4), 0.0);
        assert_eq!(p[0], [0.0, 0.0]);
        assert!((p[1][0] - 0.4 - SKIN_M).abs() < 1e-12, "{p:?}");
    }
}
