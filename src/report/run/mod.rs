//! `bench run`'s report: a scenario's synthetic dataset beside its paired real scene.
//!
//! [`RunReport`] is the typed document (`report.json`); [`markdown`] renders `report.md` from
//! it; [`figures`] draws `figures/` from it and the data it was computed on. Everything but the
//! `timing` section is a function of the scenario, the seeds, the preset and the code: the same
//! inputs give the same bytes (tested).

pub mod draws;
mod draws_figure;
pub mod figures;
pub mod markdown;
mod runs;

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::ReportError;
use super::figures::FigureFile;
use super::output::{json_text, write_dir_atomic, write_file};
use crate::eval::ScoreRow;
use crate::train::{EpochRecord, TrainConfig};

/// Which side of the comparison a dataset is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Synthetic,
    Real,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Synthetic => "synthetic",
            Side::Real => "real",
        }
    }
    pub const BOTH: [Side; 2] = [Side::Synthetic, Side::Real];
}

/// The scenario behind the synthetic side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioRef {
    pub name: String,
    pub file: String,
    pub description: String,
    pub sha256: String,
    pub seed: u64,
    /// The paired real scene.
    pub real_scene: String,
}

/// Where and with what the report was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub crowdbench_version: String,
    /// The commit the binary was built from (`-dirty`: with uncommitted changes to tracked
    /// files), or `unknown`.
    pub git_commit: String,
    /// burn's backend.
    pub backend: String,
    /// Cores the machine offers (`available_parallelism`).
    pub cores: usize,
    pub preset: String,
    pub models: Vec<String>,
    /// Seed of the learned models' sampled rollouts.
    pub sample_seed: u64,
    pub synthetic_dataset: String,
    pub real_dataset: String,
    /// The CPU the report was made on ([`crate::machine`]; absent in reports written before
    /// 2026-12-24).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu: Option<crate::machine::Cpu>,
}

/// A test set of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestSet {
    pub side: Side,
    pub dataset: String,
    pub scene: String,
    pub part: String,
    pub files: Vec<String>,
    /// What it is, in words.
    pub description: String,
    pub windows: usize,
    pub windows_available: usize,
    pub agents: usize,
    /// SHA-256 of its recordings, protocol and kept windows.
    pub digest: String,
    /// Why it has no window, when it has none.
    pub empty_reason: Option<String>,
}

/// A learned model's training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunEntry {
    pub model: String,
    pub trained_on: Side,
    pub dataset: String,
    pub scene: String,
    pub dir: String,
    pub config: TrainConfig,
    pub data_digest: String,
    pub weights_sha256: String,
    /// The training code's revision the run was trained by ([`crate::train::REVISION`]).
    #[serde(default)]
    pub training_revision: u64,
    pub epochs_done: usize,
    pub best_epoch: Option<usize>,
    pub best_val_ade_m: Option<f64>,
    pub finished: Option<String>,
    /// The loss curve (the seconds per epoch are in `timing.runs`).
    pub history: Vec<EpochPoint>,
}

/// One epoch of a run's curve, without its time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochPoint {
    pub epoch: usize,
    pub train_nll: f64,
    pub val_ade_m: Option<f64>,
    pub val_fde_m: Option<f64>,
    pub train_windows: usize,
}

impl From<&EpochRecord> for EpochPoint {
    fn from(e: &EpochRecord) -> EpochPoint {
        EpochPoint {
            epoch: e.epoch,
            train_nll: e.train_nll,
            val_ade_m: e.val_ade_m,
            val_fde_m: e.val_fde_m,
            train_windows: e.train_windows,
        }
    }
}

/// One scored (model, training side, test side).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportRow {
    pub test: Side,
    /// `None` for a baseline.
    pub trained_on: Option<Side>,
    pub row: ScoreRow,
}

/// ADE / FDE of one cell of the transfer matrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub ade_m: Option<f64>,
    pub fde_m: Option<f64>,
    pub obstacle_col_pct: Option<f64>,
}

/// A model's transfer matrix: trained on {synthetic, real} × tested on {synthetic, real}
/// (a baseline has one training side: none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferRow {
    pub model: String,
    pub learned: bool,
    /// `[trained on synthetic, trained on real]` × `[tested on synthetic, tested on real]`;
    /// a baseline fills only the first row.
    pub cells: [[Cell; 2]; 2],
    /// Per training side: ADE on the synthetic test set − ADE on the real one (how much easier
    /// or harder the synthetic crowd is to predict).
    pub delta_test_ade_m: [Option<f64>; 2],
    /// Per test side: ADE when trained on synthetic − ADE when trained on real (the cost of
    /// training on synthetic crowds; on the real test set: the sim-to-real gap).
    pub delta_train_ade_m: [Option<f64>; 2],
}

/// Time of one stage, and whether it came from its cache.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageTime {
    pub stage: String,
    pub wall_s: f64,
    /// What happened: `cached`, `simulated`, `2 trained, 2 reused`, …
    pub detail: String,
}

/// Everything that depends on the clock or on what was cached (excluded from the determinism
/// guarantee).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Timing {
    pub stages: Vec<StageTime>,
    /// Per run: status (`trained`, `resumed`, `reused`), training seconds, windows/s.
    pub runs: Vec<serde_json::Value>,
    /// Per evaluation: cached or computed, seconds.
    pub evaluations: Vec<serde_json::Value>,
    pub total_s: f64,
}

/// `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    pub title: String,
    pub scenario: ScenarioRef,
    pub provenance: Provenance,
    /// The metric rules, the sampling rules, the crowd-statistics rules.
    pub rules: serde_json::Value,
    pub test_sets: Vec<TestSet>,
    pub runs: Vec<RunEntry>,
    pub rows: Vec<ReportRow>,
    pub transfer: Vec<TransferRow>,
    /// With `--seeds N` (N ≥ 2): every draw of the synthetic crowd, the first being the one the
    /// sections above are of ([`draws`]); absent with one draw.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub draws: Vec<draws::Draw>,
    /// Each model's ADE over the draws (median, range, draws below constant velocity).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub draw_spreads: Vec<draws::DrawSpread>,
    /// The crowd statistics of both datasets and the distances between them.
    pub crowd_stats: serde_json::Value,
    pub figures: Vec<FigureFile>,
    pub warnings: Vec<String>,
    pub timing: Timing,
}

impl RunReport {
    /// The row of `model` trained on `trained_on` tested on `test`.
    pub fn row(&self, model: &str, trained_on: Option<Side>, test: Side) -> Option<&ScoreRow> {
        self.rows
            .iter()
            .find(|r| r.row.model == model && r.trained_on == trained_on && r.test == test)
            .map(|r| &r.row)
    }

    /// The test set of a side.
    pub fn test_set(&self, side: Side) -> Option<&TestSet> {
        self.test_sets.iter().find(|t| t.side == side)
    }

    /// Whether the preset is `quick` (a smoke test).
    pub fn is_quick(&self) -> bool {
        self.provenance.preset == "quick"
    }
}

/// Writes `report.json`, `report.md` and `figures/` to `out`, atomically.
pub fn write(
    out: &Path,
    report: &mut RunReport,
    data: &figures::FigureData,
) -> Result<(), ReportError> {
    write_dir_atomic(out, |dir| {
        report.figures = figures::draw_all(&dir.join("figures"), report, data)?;
        let md = markdown::markdown(report);
        write_file(dir, "report.md", md.as_bytes())?;
        let jp = dir.join("report.json");
        write_file(dir, "report.json", json_text(&jp, report)?.as_bytes())
    })
}
