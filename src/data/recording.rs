//! The canonical `Recording`: one trajectory file's table of (frame, pedestrian, x, y) rows at a
//! fixed frame step, the scene's static obstacles, and where it came from.
//!
//! Real ETH/UCY files and simulator output become the same type, so windows, models and
//! metrics cannot tell them apart.

use std::collections::BTreeMap;

use crate::geometry::{Obstacle, Point};

/// One observation: pedestrian `ped` at `(x, y)` metres in video frame `frame`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub frame: i64,
    pub ped: i64,
    pub x: f64,
    pub y: f64,
}

/// Where a recording came from.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Provenance {
    /// The file it was read from, or the scenario that made it.
    pub source: String,
    /// Data lines in the source.
    pub lines: usize,
    /// SHA-256 of the source bytes (hex).
    pub sha256: String,
}

/// A trajectory table plus obstacles and provenance.
#[derive(Debug, Clone)]
pub struct Recording {
    /// Recording name (the file stem: `biwi_hotel`, `crowds_zara01_train`).
    pub name: String,
    /// Frames between consecutive samples of one pedestrian (10 for ETH/UCY).
    pub frame_step: i64,
    /// Seconds per frame step (0.4 s).
    pub dt_s: f64,
    /// Rows sorted by (frame, ped); each (frame, ped) at most once.
    pub rows: Vec<Row>,
    /// The scene's static obstacles (world frame, metres).
    pub obstacles: Vec<Obstacle>,
    pub provenance: Provenance,
}

impl Recording {
    /// Builds a recording, sorting rows by (frame, ped). The caller guarantees uniqueness
    /// (the reader checks it).
    pub fn new(name: String, frame_step: i64, dt_s: f64, mut rows: Vec<Row>) -> Self {
        rows.sort_by_key(|r| (r.frame, r.ped));
        Recording {
            name,
            frame_step,
            dt_s,
            rows,
            obstacles: Vec::new(),
            provenance: Provenance::default(),
        }
    }

    /// The distinct frames with at least one pedestrian, ascending.
    pub fn frames(&self) -> Vec<i64> {
        let mut f: Vec<i64> = self.rows.iter().map(|r| r.frame).collect();
        f.dedup();
        f
    }

    /// The rows of each frame, as index ranges into `rows`, in frame order.
    pub fn frame_ranges(&self) -> Vec<(i64, std::ops::Range<usize>)> {
        let mut out: Vec<(i64, std::ops::Range<usize>)> = Vec::new();
        for (i, r) in self.rows.iter().enumerate() {
            match out.last_mut() {
                Some((f, range)) if *f == r.frame => range.end = i + 1,
                _ => out.push((r.frame, i..i + 1)),
            }
        }
        out
    }

    /// Each pedestrian's (frame, position) samples in frame order.
    pub fn tracks(&self) -> BTreeMap<i64, Vec<(i64, Point)>> {
        let mut t: BTreeMap<i64, Vec<(i64, Point)>> = BTreeMap::new();
        for r in &self.rows {
            t.entry(r.ped).or_default().push((r.frame, [r.x, r.y]));
        }
        t
    }

    /// Number of distinct pedestrians.
    pub fn num_peds(&self) -> usize {
        self.tracks().len()
    }
}
