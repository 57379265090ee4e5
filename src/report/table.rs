//! `bench table`'s report: the paper's Table 1 for our runs, as JSON and Markdown.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{fmt_opt, pair};
use crate::eval::{CRITICAL_RULE, ScoreRow};
use crate::model::predict::Sampling;
use crate::pipeline::predictor::CheckpointRef;
use crate::train::TrainConfig;

/// Time spent on one (model, scene) job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobTiming {
    pub model: String,
    pub scene: String,
    /// How the run came to be (`trained`, `resumed`, `reused`; `null` for a baseline); for a
    /// seed ensemble each member's, joined by `+` in seed order (`reused+trained+trained`).
    pub run: Option<String>,
    /// Seconds of training this command spent (`null` for a reused run; an ensemble's: the sum
    /// over the members it trained or resumed).
    pub train_s: Option<f64>,
    pub train_windows_per_s: Option<f64>,
    /// Seconds of the evaluation when it was computed (read back with it when cached).
    pub eval_s: f64,
    /// The evaluation was read from the cache, not computed by this command.
    #[serde(default)]
    pub eval_cached: bool,
    /// The runs scored, in member order, each with its seed and weights' SHA-256 (empty for a
    /// baseline; absent in tables written before 2026-12-22's member list).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub checkpoints: Vec<CheckpointRef>,
}

/// The dataset a table scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetRef {
    pub name: String,
    pub path: String,
}

/// `table.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableReport {
    pub crowdbench_version: String,
    pub protocol: serde_json::Value,
    pub sampling: serde_json::Value,
    pub dataset: DatasetRef,
    pub preset: String,
    pub scenes: Vec<String>,
    pub models: Vec<String>,
    /// What each scene's row scores (dataset, split, part, files, windows kept).
    pub test_sets: Vec<String>,
    pub train_configs: BTreeMap<String, TrainConfig>,
    pub timing: Vec<JobTiming>,
    pub jobs_side_by_side: usize,
    pub wall_s: f64,
    /// Per scene, the datasets whose train parts were added to its learned runs' training data
    /// (`bench table --augment`; absent when none).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub augment: BTreeMap<String, Vec<String>>,
    /// The CPU the table was computed on ([`crate::machine`]; absent in tables written before
    /// 2026-12-24). Each run's own `run.json` says the CPU it was trained on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu: Option<crate::machine::Cpu>,
    pub rows: Vec<ScoreRow>,
}

/// The paper's Table 1 (its 30-sample protocol), quoted for comparison.
pub const PAPER_TABLE_1: &str = "| Method | ETH | HOTEL | ZARA1 | ZARA2 | UNIV | AVG |\n|---|---|---|---|---|---|---|\n\
| Structural-RNN | 2.72/4.60 | 0.85/1.35 | 1.05/2.20 | 1.60/3.50 | 1.45/3.00 | 1.53/2.93 |\n\
| Social Attention | 3.60/4.70 | 0.79/1.44 | 1.30/2.66 | 0.95/2.05 | 1.00/2.14 | 1.53/3.52 |\n\
| H-H | 1.19/2.00 | 0.39/0.96 | 0.55/1.56 | 0.58/1.50 | 0.74/1.89 | 0.69/1.58 |\n\
| H-H-O | 1.24/2.35 | 0.48/0.80 | 0.51/1.15 | 0.56/1.13 | 0.69/1.45 | 0.70/1.38 |\n\
| Social-STGCNN best-of-20 (its paper; average only quoted here) | | | | | | 0.44/0.75 |\n";

impl TableReport {
    /// A row's method as the tables print it: marked `(quick)` at the smoke-test preset.
    fn label(&self, model: &str) -> String {
        if self.preset == "quick" {
            format!("{model} (quick)")
        } else {
            model.to_string()
        }
    }

    /// The section naming each learned row's runs and seeds (empty when no row has any, as in a
    /// table of baselines or one written before the member list).
    fn runs_markdown(&self) -> String {
        let learned: Vec<&JobTiming> = self
            .timing
            .iter()
            .filter(|t| !t.checkpoints.is_empty())
            .collect();
        if learned.is_empty() {
            return String::new();
        }
        let mut out = String::from(
            "\n## Runs scored\n\nThe learned rows' runs in member order (their weights' SHA-256 in table.json, `timing[].checkpoints`):\n\n| Method | scene | seeds | runs |\n|---|---|---|---|\n",
        );
        for t in learned {
            let seeds: Vec<String> = t.checkpoints.iter().map(|c| c.seed.to_string()).collect();
            // A `|` in a path would end the cell.
            let dirs: Vec<String> = t
                .checkpoints
                .iter()
                .map(|c| format!("`{}`", c.dir.replace('|', "\\|")))
                .collect();
            out += &format!(
                "| {} | {} | {} | {} |\n",
                self.label(&t.model),
                t.scene,
                seeds.join(", "),
                dirs.join(", ")
            );
        }
        out
    }

    /// The Markdown document: one table per protocol (rows = models, columns = scenes and the
    /// average), the collisions and the obstacle-critical subset per scene, the paper's table.
    pub fn markdown(&self) -> String {
        let find = |m: &str, s: &str| self.rows.iter().find(|r| r.model == m && r.scene == s);
        let mut cols: Vec<String> = self.scenes.clone();
        if self.scenes.len() > 1 {
            cols.push("average".into());
        }
        let quick = self.preset == "quick";
        let mut out = format!(
            "# Table 1, our runs: {} (preset `{}`)\n\n",
            self.dataset.name, self.preset
        );
        if quick {
            out += "**Preset `quick`: a smoke test of the pipeline (tiny models, a few seconds of training, fewer samples and windows), not a result.**\n\n";
        }
        out += "ADE/FDE in metres. Each scene's column scores the test part of that scene's leave-one-scene-out split:\n\n";
        for t in &self.test_sets {
            out += &format!("- {t}\n");
        }
        if let Some(cpu) = &self.cpu {
            // The learned figures depend on the CPU (crate::machine).
            out += &format!("\nComputed on CPU {}.\n", cpu.describe());
        }
        if !self.augment.is_empty() {
            out += "\nThe learned rows were trained on each split's train part plus the train parts of (`bench table --augment`; a crowd fitted to the held-out scene is left out of that scene's runs):\n\n";
            for (scene, names) in &self.augment {
                let added = if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                };
                out += &format!("- {scene}: {added}\n");
            }
        }
        type Pick = fn(&ScoreRow) -> (Option<f64>, Option<f64>);
        let samples = self.sampling["settings"]["samples"].as_u64().unwrap_or(0);
        let best_of = self.sampling["settings"]["best_of"].as_u64().unwrap_or(0);
        let drawn = Sampling::of_settings(&self.sampling["settings"]).describe();
        let protocols: [(String, Pick); 3] = [
            ("Deterministic (the mean fed back)".into(), |r| {
                (r.ade_m, r.fde_m)
            }),
            (
                format!(
                    "Paper protocol (mean over {samples} sampled rollouts, {drawn}; baselines: deterministic)"
                ),
                |r| r.paper_or_deterministic(),
            ),
            (
                format!("Best-of-{best_of} per agent (learned models only)"),
                |r| (r.min_ade_m, r.min_fde_m),
            ),
        ];
        for (name, pick) in protocols {
            out += &format!(
                "\n## {name}\n\n| Method | {} |\n|---|{}\n",
                cols.join(" | "),
                "---|".repeat(cols.len())
            );
            for m in &self.models {
                let cells: Vec<String> = cols
                    .iter()
                    .map(|s| {
                        find(m, s)
                            .map(|r| {
                                let (a, f) = pick(r);
                                pair(a, f)
                            })
                            .unwrap_or_else(|| "–".into())
                    })
                    .collect();
                out += &format!("| {} | {} |\n", self.label(m), cells.join(" | "));
            }
        }
        out += "\n## Collisions and obstacle-critical agents (deterministic prediction)\n\n";
        out += &format!(
            "Col-I, Col-II, obstacle: % of agents. crit: {CRITICAL_RULE}; crit ADE in m, crit obstacle in % of those agents.\n\n"
        );
        out += "| Method | scene | NLL | Col-I | Col-II | obstacle | GT obstacle | crit | crit ADE | crit obstacle |\n|---|---|---|---|---|---|---|---|---|---|\n";
        for m in &self.models {
            for s in &cols {
                if let Some(r) = find(m, s) {
                    out += &format!(
                        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                        r.model_label(),
                        s,
                        fmt_opt(r.nll_nats, 3),
                        fmt_opt(r.col_pred_pct, 2),
                        fmt_opt(r.col_gt_pct, 2),
                        fmt_opt(r.obstacle_col_pct, 2),
                        fmt_opt(r.gt_obstacle_col_pct, 2),
                        r.critical_agents,
                        fmt_opt(r.critical_ade_m, 2),
                        fmt_opt(r.critical_obstacle_col_pct, 2),
                    );
                }
            }
        }
        out += &self.runs_markdown();
        out += "\n## The paper's Table 1 (30 sampled rollouts), for comparison\n\n";
        out += PAPER_TABLE_1;
        out
    }
}
