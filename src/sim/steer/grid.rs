//! The neighbour grid of the steering step: agent indices by cell of the pedestrian cutoff,
//! rebuilt every step (split from `steer` when it passed 400 lines).

use super::{AgentState, PED_CUTOFF_M};
use crate::sim::forces::{V2, grid_index};

/// A uniform grid of agent indices (cell = the interaction cutoff), rebuilt every step. Agents
/// go into their cells in id order, so neighbour sums do not depend on the order of the input.
/// It also holds each agent's next step `v·Δt` of the elliptical repulsion and its length,
/// computed once per step rather than once per pair.
#[derive(Debug, Default)]
pub struct Grid {
    origin: V2,
    pub(super) nx: usize,
    pub(super) ny: usize,
    pub(super) start: Vec<u32>,
    pub(super) items: Vec<u32>,
    cell_of: Vec<u32>,
    pub(super) order: Vec<u32>,
    pub(super) steps: Vec<(V2, f64)>,
}

impl Grid {
    pub(super) fn build(&mut self, agents: &[AgentState], lo: V2, hi: V2) {
        self.origin = [lo[0] - PED_CUTOFF_M, lo[1] - PED_CUTOFF_M];
        self.nx = (((hi[0] - self.origin[0]) / PED_CUTOFF_M).ceil() as usize + 1).max(1);
        self.ny = (((hi[1] - self.origin[1]) / PED_CUTOFF_M).ceil() as usize + 1).max(1);
        let ncell = self.nx * self.ny;
        self.start.clear();
        self.start.resize(ncell + 1, 0);
        self.cell_of.clear();
        for a in agents {
            let c = self.cell(a.pos);
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.start[c + 1] += self.start[c];
        }
        self.order.clear();
        self.order.extend(0..agents.len() as u32);
        if !agents.windows(2).all(|w| w[0].id < w[1].id) {
            self.order.sort_by_key(|&i| agents[i as usize].id);
        }
        self.items.clear();
        self.items.resize(agents.len(), 0);
        let mut fill: Vec<u32> = self.start[..ncell].to_vec();
        for &i in &self.order {
            let c = self.cell_of[i as usize] as usize;
            self.items[fill[c] as usize] = i;
            fill[c] += 1;
        }
    }

    #[inline]
    pub(super) fn cell(&self, p: V2) -> usize {
        let i = grid_index(p[0] - self.origin[0], PED_CUTOFF_M, self.nx);
        let j = grid_index(p[1] - self.origin[1], PED_CUTOFF_M, self.ny);
        j * self.nx + i
    }
}
