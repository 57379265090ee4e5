//! Sliding windows over a recording: the Social-GAN / Social-STGCNN rule.
//!
//! Windows are 20 (= obs 8 + pred 12) consecutive *present* frames of the recording (frames
//! with nobody in view are skipped, as the SGAN loader does), stride 1. A pedestrian counts if
//! it is present in all 20 frames; a window is kept if at least 2 pedestrians count. Counted
//! pedestrians are the window's `agents` (each evaluated as a primary); everybody else seen in
//! the window is kept in `others`, with the frames they have, for the collision metrics.

use serde::{Deserialize, Serialize};

use super::recording::Recording;
use crate::geometry::Point;

/// Observation and prediction lengths, in frame steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Protocol {
    pub obs: usize,
    pub pred: usize,
}

impl Default for Protocol {
    fn default() -> Self {
        Protocol { obs: 8, pred: 12 }
    }
}

impl Protocol {
    pub fn len(&self) -> usize {
        self.obs + self.pred
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A pedestrian present in every frame of the window.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentTrack {
    pub ped: i64,
    /// obs + pred positions, metres.
    pub xy: Vec<Point>,
}

impl AgentTrack {
    pub fn observed(&self, p: &Protocol) -> &[Point] {
        &self.xy[..p.obs]
    }

    pub fn future(&self, p: &Protocol) -> &[Point] {
        &self.xy[p.obs..]
    }
}

/// A pedestrian present in only some frames of the window.
#[derive(Debug, Clone, PartialEq)]
pub struct PartialTrack {
    pub ped: i64,
    /// One entry per window frame; `None` where the pedestrian is absent.
    pub xy: Vec<Option<Point>>,
}

/// One evaluation window.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// Index of the recording in the list the windows were cut from.
    pub recording: usize,
    /// The window's frame ids (obs + pred).
    pub frames: Vec<i64>,
    /// Counted pedestrians, ascending id.
    pub agents: Vec<AgentTrack>,
    /// Everybody else present in some frame of the window, ascending id.
    pub others: Vec<PartialTrack>,
}

/// Cuts `rec` into windows under the SGAN rule. `recording` is stored in each window.
pub fn windows(rec: &Recording, recording: usize, protocol: &Protocol) -> Vec<Window> {
    let len = protocol.len();
    let ranges = rec.frame_ranges();
    if ranges.len() < len {
        return Vec::new();
    }
    let mut out = Vec::new();
    for start in 0..=ranges.len() - len {
        let span = &ranges[start..start + len];
        // ped → positions per window frame.
        let mut peds: std::collections::BTreeMap<i64, Vec<Option<Point>>> = Default::default();
        for (k, (_, range)) in span.iter().enumerate() {
            for r in &rec.rows[range.clone()] {
                peds.entry(r.ped).or_insert_with(|| vec![None; len])[k] = Some([r.x, r.y]);
            }
        }
        let mut agents = Vec::new();
        let mut others = Vec::new();
        for (ped, xy) in peds {
            if xy.iter().all(Option::is_some) {
                agents.push(AgentTrack {
                    ped,
                    xy: xy.into_iter().flatten().collect(),
                });
            } else {
                others.push(PartialTrack { ped, xy });
            }
        }
        if agents.len() >= 2 {
            out.push(Window {
                recording,
                frames: span.iter().map(|(f, _)| *f).collect(),
                agents,
                others,
            });
        }
    }
    out
}

/// Windows of a list of recordings (each window knows its recording's index).
pub fn windows_of(recs: &[Recording], protocol: &Protocol) -> Vec<Window> {
    recs.iter()
        .enumerate()
        .flat_map(|(i, r)| windows(r, i, protocol))
        .collect()
}
