//! One part of a scene's split with its windows: the bundle every evaluation consumes.
//!
//! The recordings and the windows cut from them travel together (a window only names its
//! recording by index), with the labels that say what was scored: which dataset, which scene's
//! leave-one-out split, which part, which files.

use std::path::PathBuf;

use sha2::{Digest, Sha256};

use super::{DataError, Dataset, Part, Protocol, Recording, Window, windows_of};

/// A scored set: one part of one scene's split, cut into windows.
#[derive(Debug, Clone)]
pub struct WindowSet {
    /// The dataset's card name (`eth_ucy`, `hotel_like`).
    pub dataset: String,
    /// The dataset directory it was read from.
    pub dataset_root: PathBuf,
    /// The scene whose leave-one-out split this part belongs to.
    pub scene: String,
    pub part: Part,
    pub protocol: Protocol,
    pub recordings: Vec<Recording>,
    pub windows: Vec<Window>,
    /// Windows the recordings yield before any subsampling ([`WindowSet::subsample`]).
    pub windows_available: usize,
}

impl WindowSet {
    /// Loads `part` of `scene`'s split and cuts it into windows.
    pub fn load(
        ds: &Dataset,
        scene: &str,
        part: Part,
        protocol: &Protocol,
    ) -> Result<WindowSet, DataError> {
        let recordings = ds.load(scene, part)?;
        let windows = windows_of(&recordings, protocol);
        Ok(WindowSet {
            dataset: ds.card.name.clone(),
            dataset_root: ds.root.clone(),
            scene: scene.to_string(),
            part,
            protocol: *protocol,
            windows_available: windows.len(),
            recordings,
            windows,
        })
    }

    /// Keeps at most `max` windows, evenly spaced over the set (window `i·n/k` for `i < k`),
    /// and fewer when the windows are crowded: `k` is also at most `max_pairs` divided by the
    /// mean number of agent pairs (`agents²`) per window, so that a dense crowd costs about what
    /// a sparse one does (at least one window is kept). `None` keeps all. Deterministic.
    pub fn subsample(mut self, max: Option<usize>, max_pairs: Option<usize>) -> WindowSet {
        let n = self.windows.len();
        if n == 0 {
            return self;
        }
        let mean_pairs = self
            .windows
            .iter()
            .map(|w| w.agents.len().pow(2))
            .sum::<usize>() as f64
            / n as f64;
        let by_pairs = max_pairs.map(|p| ((p as f64 / mean_pairs.max(1.0)) as usize).max(1));
        let k = match (max, by_pairs) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        if let Some(k) = k.filter(|&k| k < n) {
            let keep: Vec<Window> = (0..k).map(|i| self.windows[i * n / k].clone()).collect();
            self.windows = keep;
        }
        self
    }

    /// Whether the set was subsampled.
    pub fn is_subsampled(&self) -> bool {
        self.windows.len() < self.windows_available
    }

    /// Evaluated agents (counted pedestrians over all windows).
    pub fn agents(&self) -> usize {
        self.windows.iter().map(|w| w.agents.len()).sum()
    }

    /// The recording names, in load order.
    pub fn files(&self) -> Vec<String> {
        self.recordings.iter().map(|r| r.name.clone()).collect()
    }

    /// What was scored, for a reader: `eth_ucy, hotel split, test part (biwi_hotel)`.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "{}, {} split, {} part ({})",
            self.dataset,
            self.scene,
            self.part.name(),
            self.files().join(", ")
        );
        if self.is_subsampled() {
            s += &format!(
                "; {} of its {} windows, evenly spaced",
                self.windows.len(),
                self.windows_available
            );
        }
        s
    }

    /// SHA-256 over what determines the scores: the part, the protocol, the recordings (names
    /// and content digests, obstacles included through their files' digests in the dataset) and
    /// which windows were kept.
    pub fn digest(&self) -> String {
        let mut h = Sha256::new();
        h.update(
            format!(
                "{}\t{}\t{}\tobs {} pred {}\n",
                self.dataset,
                self.scene,
                self.part.name(),
                self.protocol.obs,
                self.protocol.pred
            )
            .as_bytes(),
        );
        for r in &self.recordings {
            h.update(format!("{}\t{}\t", r.name, r.provenance.sha256).as_bytes());
            // The obstacles enter the metrics: hash their geometry as loaded.
            for o in &r.obstacles {
                h.update(
                    format!("{:?} {} {:?} {:?}\n", o.kind, o.label, o.geometry, o.door).as_bytes(),
                );
            }
        }
        for w in &self.windows {
            h.update(format!("{}:{}\n", w.recording, w.frames[0]).as_bytes());
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }

    /// Why the set has no window, when it has none (`None` otherwise).
    pub fn empty_reason(&self) -> Option<String> {
        if !self.windows.is_empty() {
            return None;
        }
        let len = self.protocol.len();
        let frames: usize = self.recordings.iter().map(|r| r.frames().len()).sum();
        let longest = self
            .recordings
            .iter()
            .map(|r| r.frames().len())
            .max()
            .unwrap_or(0);
        Some(if longest < len {
            format!(
                "{}: no window: its recordings have {frames} frames with somebody in view (at most {longest} in one recording), fewer than the {len} (obs {} + pred {}) one window needs",
                self.describe(),
                self.protocol.obs,
                self.protocol.pred
            )
        } else {
            format!(
                "{}: no window: no {len} consecutive frames have at least 2 pedestrians present in all of them (the SGAN rule)",
                self.describe()
            )
        })
    }
}
