//! `bench stress`'s report: per level and model the obstacle collisions (all agents and the
//! obstacle-critical ones), ADE/FDE and Col-I/Col-II, with the ground truth's own rates; and the
//! figure of collision rate against obstacle density.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::figures::curves::{Curve, CurvePanel, Curves};
use super::figures::{FigureFile, GROUND_TRUTH, model_color, render};
use super::output::{json_text, write_dir_atomic, write_file};
use super::{ReportError, fmt_opt, pair};
use crate::eval::{CRITICAL_RULE, ScoreRow};
use crate::train::TrainConfig;

/// One level of the family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Level {
    pub name: String,
    pub file: String,
    pub description: String,
    pub sha256: String,
    pub seed: u64,
    /// Obstacle area, m² (walls count 0).
    pub obstacle_m2: f64,
    /// The bounds minus the obstacles, m².
    pub walkable_m2: f64,
    /// `obstacle_m2 / walkable_m2`.
    pub density: f64,
    /// What the level's rows score.
    pub test_set: Option<String>,
    pub windows: usize,
    pub agents: usize,
    /// Why the level failed, if it did.
    pub error: Option<String>,
}

/// A learned model's run on the family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StressRun {
    pub model: String,
    pub dir: String,
    pub status: String,
    pub config: TrainConfig,
    pub data_digest: String,
    pub epochs_done: usize,
    pub best_epoch: Option<usize>,
    pub best_val_ade_m: Option<f64>,
    pub train_s: Option<f64>,
}

/// One model on one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelRow {
    pub level: String,
    pub row: ScoreRow,
}

/// `stress.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StressReport {
    pub family: String,
    /// The folder or prefix the levels came from.
    pub pattern: String,
    pub preset: String,
    pub models: Vec<String>,
    pub crowdbench_version: String,
    pub git_commit: String,
    pub rules: serde_json::Value,
    pub levels: Vec<Level>,
    pub runs: Vec<StressRun>,
    pub rows: Vec<LevelRow>,
    /// Levels (or evaluations) that failed, with their scenario file.
    pub failures: Vec<String>,
    pub figures: Vec<FigureFile>,
    /// Wall clock (the only field that changes between runs of the same inputs).
    pub wall_s: f64,
}

impl StressReport {
    pub fn row(&self, model: &str, level: &str) -> Option<&ScoreRow> {
        self.rows
            .iter()
            .find(|r| r.row.model == model && r.level == level)
            .map(|r| &r.row)
    }

    /// Levels with rows, by increasing density.
    fn levels_by_density(&self) -> Vec<&Level> {
        let mut l: Vec<&Level> = self.levels.iter().filter(|l| l.error.is_none()).collect();
        l.sort_by(|a, b| a.density.total_cmp(&b.density).then(a.name.cmp(&b.name)));
        l
    }

    /// The H-H-O targets on the densest level, in words (when both models were run).
    pub fn target_lines(&self) -> Vec<String> {
        let Some(dense) = self.levels_by_density().last().map(|l| l.name.clone()) else {
            return Vec::new();
        };
        let (Some(hh), Some(hho)) = (self.row("hh", &dense), self.row("hho", &dense)) else {
            return Vec::new();
        };
        let (Some(a), Some(b), Some(gt)) = (
            hh.obstacle_col_pct,
            hho.obstacle_col_pct,
            hho.gt_obstacle_col_pct,
        ) else {
            return Vec::new();
        };
        let yes = |ok: bool| if ok { "met" } else { "not met" };
        vec![
            format!(
                "On the densest level ({dense}), H-H-O's obstacle-collision rate is {b:.2} % against H-H's {a:.2} % (target: at most half, {:.2} %): {}.",
                a / 2.0,
                yes(b <= a / 2.0)
            ),
            format!(
                "Against the ground truth's own {gt:.2} % (target: at most 1 point above): {}.",
                yes(b <= gt + 1.0)
            ),
            format!(
                "ADE: H-H-O {} m, H-H {} m (target: no worse than H-H): {}.",
                fmt_opt(hho.ade_m, 3),
                fmt_opt(hh.ade_m, 3),
                yes(hho.ade_m.zip(hh.ade_m).is_some_and(|(x, y)| x <= y))
            ),
        ]
    }

    /// `stress.md`.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "# Stress test: family `{}` (preset `{}`)\n\n",
            self.family, self.preset
        );
        if self.preset == "quick" {
            s += "> **Preset `quick`**: a smoke test (tiny models, fewer samples and windows); its numbers are not results.\n\n";
        }
        s += &format!(
            "As obstacles get denser, which predictor keeps off them? Levels from `{}`; every learned model trained once on all levels' train parts together and tested on each level's test part. Obstacle density: {}.\n\n",
            self.pattern,
            self.rules["density"].as_str().unwrap_or("")
        );
        for t in self.target_lines() {
            s += &format!("- {t}\n");
        }
        s += "\n## Levels\n\n| level | obstacle m² | walkable m² | density | test windows | agents | what it probes |\n|---|---|---|---|---|---|---|\n";
        for l in &self.levels {
            s += &format!(
                "| {} | {:.1} | {:.1} | {:.4} | {} | {} | {} |\n",
                l.name,
                l.obstacle_m2,
                l.walkable_m2,
                l.density,
                l.windows,
                l.agents,
                l.error
                    .as_ref()
                    .map(|e| format!("**failed:** {e}"))
                    .unwrap_or_else(|| l.description.clone())
            );
        }
        s += "\n## Obstacle collisions (% of trajectories) by level\n\n";
        let levels = self.levels_by_density();
        s += &format!(
            "| model | {} |\n|---|{}\n",
            levels
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(levels.len())
        );
        for m in &self.models {
            let cells: Vec<String> = levels
                .iter()
                .map(|l| fmt_opt(self.row(m, &l.name).and_then(|r| r.obstacle_col_pct), 2))
                .collect();
            s += &format!("| {m} | {} |\n", cells.join(" | "));
        }
        let gt: Vec<String> = levels
            .iter()
            .map(|l| {
                fmt_opt(
                    self.rows
                        .iter()
                        .find(|r| r.level == l.name)
                        .and_then(|r| r.row.gt_obstacle_col_pct),
                    2,
                )
            })
            .collect();
        s += &format!("| *ground truth* | {} |\n", gt.join(" | "));
        s += &format!("\n## Every level and model\n\ncrit: {CRITICAL_RULE}.\n\n");
        s += "| level | model | ADE/FDE m | Col-I % | Col-II % | Obst % | crit agents | crit ADE/FDE m | crit Obst % |\n|---|---|---|---|---|---|---|---|---|\n";
        for l in &levels {
            for m in &self.models {
                if let Some(r) = self.row(m, &l.name) {
                    s += &format!(
                        "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                        l.name,
                        r.model_label(),
                        pair(r.ade_m, r.fde_m),
                        fmt_opt(r.col_pred_pct, 2),
                        fmt_opt(r.col_gt_pct, 2),
                        fmt_opt(r.obstacle_col_pct, 2),
                        r.critical_agents,
                        pair(r.critical_ade_m, r.critical_fde_m),
                        fmt_opt(r.critical_obstacle_col_pct, 2)
                    );
                }
            }
            if let Some(r) = self.rows.iter().find(|r| r.level == l.name) {
                s += &format!(
                    "| {} | *ground truth* | | | {} | {} | | | 0.00 |\n",
                    l.name,
                    fmt_opt(r.row.gt_col_gt_pct, 2),
                    fmt_opt(r.row.gt_obstacle_col_pct, 2)
                );
            }
        }
        if !self.failures.is_empty() {
            s += "\n## Failures\n\n";
            for f in &self.failures {
                s += &format!("- {f}\n");
            }
        }
        s += "\n## Figures\n";
        for f in &self.figures {
            s += &format!(
                "\n![{}](figures/{})\n\n{} (Also as [SVG](figures/{}).)\n",
                f.title,
                f.png(),
                f.caption,
                f.svg()
            );
        }
        if !self.runs.is_empty() {
            s += "\n## Runs\n\n| model | run directory | status | epochs | best epoch | best val ADE m |\n|---|---|---|---|---|---|\n";
            for r in &self.runs {
                s += &format!(
                    "| {} | `{}` | {} | {} | {} | {} |\n",
                    r.model,
                    r.dir,
                    r.status,
                    r.epochs_done,
                    r.best_epoch
                        .map(|b| b.to_string())
                        .unwrap_or_else(|| "–".into()),
                    fmt_opt(r.best_val_ade_m, 3)
                );
            }
        }
        s += &format!(
            "\ncrowdbench {} (git {}); wall time {:.1} s.\n",
            self.crowdbench_version, self.git_commit, self.wall_s
        );
        s
    }

    fn figure(&self, dir: &Path) -> Result<FigureFile, ReportError> {
        let levels = self.levels_by_density();
        let curve = |m: &str, f: fn(&ScoreRow) -> Option<f64>| Curve {
            label: m.to_string(),
            color: model_color(m),
            dashed: false,
            points: levels
                .iter()
                .filter_map(|l| self.row(m, &l.name).and_then(f).map(|v| (l.density, v)))
                .collect(),
        };
        let gt = Curve {
            label: "ground truth".into(),
            color: GROUND_TRUTH,
            dashed: true,
            points: levels
                .iter()
                .filter_map(|l| {
                    self.rows
                        .iter()
                        .find(|r| r.level == l.name)
                        .and_then(|r| r.row.gt_obstacle_col_pct)
                        .map(|v| (l.density, v))
                })
                .collect(),
        };
        let x_label = "obstacle area per m² of walkable space".to_string();
        let mut all: Vec<Curve> = self
            .models
            .iter()
            .map(|m| curve(m, |r| r.obstacle_col_pct))
            .collect();
        all.push(gt);
        let plot = Curves {
            title: format!(
                "Stress family {}: obstacle collisions against obstacle density ({})",
                self.family, self.preset
            ),
            panels: vec![
                CurvePanel {
                    x_label: x_label.clone(),
                    integer_x: false,
                    y_label: "obstacle collisions (% of trajectories)".into(),
                    curves: all,
                },
                CurvePanel {
                    x_label,
                    integer_x: false,
                    y_label: "obstacle collisions on obstacle-critical agents (%)".into(),
                    curves: self
                        .models
                        .iter()
                        .map(|m| curve(m, |r| r.critical_obstacle_col_pct))
                        .collect(),
                },
            ],
        };
        let stem = "collisions_vs_density".to_string();
        render(&plot, dir, &stem)?;
        Ok(FigureFile {
            stem,
            title: "Obstacle collisions against obstacle density".into(),
            caption: "Left: % of deterministic predictions whose swept disc (r 0.2 m) touches an obstacle, per model, and the ground truth's own rate (dashed). Right: the same on the obstacle-critical agents (constant velocity hits an obstacle there by construction, the ground truth never does).".into(),
        })
    }
}

/// Writes `stress.json`, `stress.md` and `figures/` to `out`, atomically.
pub fn write(out: &Path, report: &mut StressReport) -> Result<(), ReportError> {
    write_dir_atomic(out, |dir| {
        report.figures = vec![report.figure(&dir.join("figures"))?];
        write_file(dir, "stress.md", report.markdown().as_bytes())?;
        let jp = dir.join("stress.json");
        write_file(dir, "stress.json", json_text(&jp, report)?.as_bytes())
    })
}
