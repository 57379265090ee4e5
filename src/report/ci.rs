//! `bench ci`'s summary (`reports/ci/summary.json`, `summary.md`) and its gates
//! (`reports/ci/gates.json`, committed).
//!
//! The gates are data: every threshold lives in the gates file with a `why` saying where its
//! number comes from, and [`check_gates`] is a pure function of the summary and the gates, so a
//! threshold tightened past the measured value fails (tested).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::run::TransferRow;
use super::{ReportError, fmt_opt, pair};

/// One crowd-statistic distance of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Distance {
    pub statistic: String,
    pub unit: String,
    pub w1: Option<f64>,
    pub w1_over_sigma: Option<f64>,
}

/// A learned model's ADE in one cell of a scenario's transfer matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnedAde {
    pub model: String,
    pub trained_on: String,
    pub test: String,
    pub ade_m: Option<f64>,
}

/// One scenario's `bench run`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CiScenario {
    pub name: String,
    pub file: String,
    pub real_scene: Option<String>,
    /// The report directory (`reports/ci/<name>/`).
    pub report: String,
    pub wall_s: f64,
    /// The run's failure, if it failed.
    pub error: Option<String>,
    pub obstacle_penetrations: Option<u64>,
    pub transfer: Vec<TransferRow>,
    pub learned: Vec<LearnedAde>,
    pub distances: Vec<Distance>,
}

/// One level of a stress family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CiLevel {
    pub name: String,
    pub density: f64,
    pub obstacle_penetrations: Option<u64>,
    pub error: Option<String>,
    /// Obstacle-collision rate per model (and `ground_truth`), %.
    pub obstacle_col_pct: Vec<(String, Option<f64>)>,
}

/// One family's `bench stress`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CiFamily {
    pub name: String,
    pub pattern: String,
    pub report: String,
    pub wall_s: f64,
    pub error: Option<String>,
    pub levels: Vec<CiLevel>,
}

/// CVM on a real scene's full test part (no training: the numbers are exact).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CvmReference {
    pub scene: String,
    pub ade_m: Option<f64>,
    pub fde_m: Option<f64>,
}

/// One checked gate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GateResult {
    /// `simulation`, `cvm_reference`, `learned_ade`, `crowd_stats`.
    pub gate: String,
    /// What it was checked on (`hotel_like: hho trained on real, tested on real`).
    pub subject: String,
    pub measured: Option<f64>,
    /// The limit (`measured ≤ limit` passes; for `cvm_reference`, `|measured − limit| ≤ 1e-9`).
    pub limit: f64,
    pub passed: bool,
    pub why: String,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CiSummary {
    pub crowdbench_version: String,
    pub git_commit: String,
    pub preset: String,
    pub scenarios: Vec<CiScenario>,
    pub families: Vec<CiFamily>,
    pub cvm_reference: Vec<CvmReference>,
    pub gates: Vec<GateResult>,
    /// Runs that failed outright (scenario or family), with the error.
    pub failures: Vec<String>,
    pub wall_s: f64,
}

/// `gates.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gates {
    pub description: String,
    pub simulation: SimulationGate,
    pub cvm_reference: CvmGate,
    pub learned_ade: LearnedGate,
    pub crowd_stats: StatsGate,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationGate {
    pub why: String,
    pub max_obstacle_penetrations: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CvmGate {
    pub why: String,
    pub tolerance_m: f64,
    pub scenes: Vec<CvmEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CvmEntry {
    pub scene: String,
    pub ade_m: f64,
    pub fde_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnedGate {
    pub why: String,
    pub tolerance_m: f64,
    pub thresholds: Vec<LearnedEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnedEntry {
    pub scenario: String,
    pub model: String,
    pub trained_on: String,
    pub test: String,
    pub ade_m: f64,
    pub why: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatsGate {
    pub why: String,
    pub thresholds: Vec<StatsEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatsEntry {
    pub scenario: String,
    pub statistic: String,
    pub w1_over_sigma: f64,
    pub why: String,
}

/// Reads a gates file (bad JSON or an unknown field: an error naming the line and column).
pub fn read_gates(path: &Path) -> Result<Gates, crate::error::InvalidFile> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        crate::error::InvalidFile::new(
            path,
            vec![crate::error::Problem::new(
                "file",
                e,
                "a readable gates file",
            )],
        )
    })?;
    serde_json::from_str(&text).map_err(|e| {
        crate::error::InvalidFile::new(
            path,
            vec![crate::error::Problem::new(
                format!("line {}, column {}", e.line(), e.column()),
                e,
                "the gates format (reports/ci/gates.json)",
            )],
        )
    })
}

/// Checks every gate against the summary. A threshold whose subject was not measured (its
/// scenario failed or was not run) fails with no measured value.
pub fn check_gates(s: &CiSummary, g: &Gates) -> Vec<GateResult> {
    let mut out = Vec::new();
    let max_pen = g.simulation.max_obstacle_penetrations as f64;
    let mut sim = |subject: String, pen: Option<u64>| {
        let measured = pen.map(|p| p as f64);
        out.push(GateResult {
            gate: "simulation".into(),
            subject,
            measured,
            limit: max_pen,
            passed: measured.is_some_and(|m| m <= max_pen),
            why: g.simulation.why.clone(),
        });
    };
    for sc in &s.scenarios {
        sim(
            format!("{}: obstacle penetrations", sc.name),
            sc.obstacle_penetrations,
        );
    }
    for f in &s.families {
        for l in &f.levels {
            sim(
                format!("{}/{}: obstacle penetrations", f.name, l.name),
                l.obstacle_penetrations,
            );
        }
    }
    for e in &g.cvm_reference.scenes {
        let m = s.cvm_reference.iter().find(|c| c.scene == e.scene);
        for (what, measured, want) in [
            ("ADE", m.and_then(|m| m.ade_m), e.ade_m),
            ("FDE", m.and_then(|m| m.fde_m), e.fde_m),
        ] {
            out.push(GateResult {
                gate: "cvm_reference".into(),
                subject: format!("cvm {what} on the {} test part", e.scene),
                measured,
                limit: want,
                passed: measured.is_some_and(|x| (x - want).abs() <= g.cvm_reference.tolerance_m),
                why: g.cvm_reference.why.clone(),
            });
        }
    }
    for t in &g.learned_ade.thresholds {
        let measured = s
            .scenarios
            .iter()
            .find(|sc| sc.name == t.scenario)
            .and_then(|sc| {
                sc.learned.iter().find(|l| {
                    l.model == t.model && l.trained_on == t.trained_on && l.test == t.test
                })
            })
            .and_then(|l| l.ade_m);
        let limit = t.ade_m + g.learned_ade.tolerance_m;
        out.push(GateResult {
            gate: "learned_ade".into(),
            subject: format!(
                "{}: {} trained on {}, tested on {} (ADE m)",
                t.scenario, t.model, t.trained_on, t.test
            ),
            measured,
            limit,
            passed: measured.is_some_and(|m| m <= limit),
            why: t.why.clone(),
        });
    }
    for t in &g.crowd_stats.thresholds {
        let measured = s
            .scenarios
            .iter()
            .find(|sc| sc.name == t.scenario)
            .and_then(|sc| sc.distances.iter().find(|d| d.statistic == t.statistic))
            .and_then(|d| d.w1_over_sigma);
        out.push(GateResult {
            gate: "crowd_stats".into(),
            subject: format!("{}: {} (W1 / sd real)", t.scenario, t.statistic),
            measured,
            limit: t.w1_over_sigma,
            passed: measured.is_some_and(|m| m <= t.w1_over_sigma),
            why: t.why.clone(),
        });
    }
    out
}

impl GateResult {
    /// `gate subject: measured X, limit Y`.
    pub fn line(&self) -> String {
        format!(
            "{} {}: measured {}, limit {}{}",
            self.gate,
            self.subject,
            self.measured
                .map(|m| format!("{m:.6}"))
                .unwrap_or_else(|| "nothing (not measured)".into()),
            self.limit,
            if self.gate == "cvm_reference" {
                " (must equal it)"
            } else {
                ""
            }
        )
    }
}

impl CiSummary {
    /// `summary.md`.
    pub fn markdown(&self) -> String {
        let failed: Vec<&GateResult> = self.gates.iter().filter(|g| !g.passed).collect();
        let mut s = format!(
            "# CI summary: real versus synthetic (preset `{}`)\n\ncrowdbench {} (git {}); `bench ci` took {:.1} s. {} of {} gates passed{}.\n",
            self.preset,
            self.crowdbench_version,
            self.git_commit,
            self.wall_s,
            self.gates.len() - failed.len(),
            self.gates.len(),
            if self.failures.is_empty() {
                String::new()
            } else {
                format!("; {} run(s) failed", self.failures.len())
            }
        );
        if self.preset == "quick" {
            s += "\n> Preset `quick`: every learned model is a smoke-test model (seconds of training); its ADE gates catch regressions of the pipeline, not the quality of the method.\n";
        }
        if !failed.is_empty() || !self.failures.is_empty() {
            s += "\n## Failed\n\n";
            for g in &failed {
                s += &format!("- {}\n", g.line());
            }
            for f in &self.failures {
                s += &format!("- {f}\n");
            }
        }
        s += "\n## Scenarios: the same models on both test sets\n\nADE/FDE (m) of the deterministic prediction; `syn → real` = trained on the synthetic crowd, tested on the real scene; Δ = synthetic test set − real test set for the same run.\n";
        for sc in &self.scenarios {
            s += &format!(
                "\n### {} (beside {}; {:.1} s; [report]({}/report.md))\n\n",
                sc.name,
                sc.real_scene.as_deref().unwrap_or("–"),
                sc.wall_s,
                sc.report
            );
            if let Some(e) = &sc.error {
                s += &format!("**Failed:** {e}\n");
                continue;
            }
            s += "| model | syn → syn | syn → real | real → syn | real → real | Δ test (syn-trained) | Δ test (real-trained) |\n|---|---|---|---|---|---|---|\n";
            let d = |v: Option<f64>| v.map(|x| format!("{x:+.2}")).unwrap_or_else(|| "–".into());
            for t in &sc.transfer {
                let c = |a: usize, b: usize| pair(t.cells[a][b].ade_m, t.cells[a][b].fde_m);
                if t.learned {
                    s += &format!(
                        "| {} | {} | {} | {} | {} | {} | {} |\n",
                        t.model,
                        c(0, 0),
                        c(0, 1),
                        c(1, 0),
                        c(1, 1),
                        d(t.delta_test_ade_m[0]),
                        d(t.delta_test_ade_m[1])
                    );
                } else {
                    s += &format!(
                        "| {} | {} | | | {} | {} | |\n",
                        t.model,
                        c(0, 0),
                        c(0, 1),
                        d(t.delta_test_ade_m[0])
                    );
                }
            }
            s += "\nCrowd statistics, W1 / sd of the real distribution: ";
            s += &sc
                .distances
                .iter()
                .map(|d| format!("{} {}", d.statistic, fmt_opt(d.w1_over_sigma, 2)))
                .collect::<Vec<_>>()
                .join(", ");
            s += &format!(
                ". Obstacle penetrations in the simulation: {}.\n",
                sc.obstacle_penetrations
                    .map(|p| p.to_string())
                    .unwrap_or_else(|| "–".into())
            );
        }
        s += "\n## Stress families\n";
        for f in &self.families {
            s += &format!(
                "\n### {} ({:.1} s; [report]({}/stress.md))\n\n",
                f.name, f.wall_s, f.report
            );
            if let Some(e) = &f.error {
                s += &format!("**Failed:** {e}\n");
                continue;
            }
            s += &format!(
                "![obstacle collisions against density]({}/figures/collisions_vs_density.png)\n\n",
                f.report
            );
            let models: Vec<String> = f
                .levels
                .first()
                .map(|l| l.obstacle_col_pct.iter().map(|(m, _)| m.clone()).collect())
                .unwrap_or_default();
            s += &format!(
                "| level | density | {} |\n|---|---|{}\n",
                models.join(" | "),
                "---|".repeat(models.len())
            );
            for l in &f.levels {
                s += &format!(
                    "| {} | {:.4} | {} |\n",
                    l.name,
                    l.density,
                    l.obstacle_col_pct
                        .iter()
                        .map(|(_, v)| fmt_opt(*v, 2))
                        .collect::<Vec<_>>()
                        .join(" | ")
                );
            }
        }
        s += "\n## CVM on the real test parts (exact reference values)\n\n| scene | ADE m | FDE m |\n|---|---|---|\n";
        for c in &self.cvm_reference {
            s += &format!(
                "| {} | {} | {} |\n",
                c.scene,
                fmt_opt(c.ade_m, 6),
                fmt_opt(c.fde_m, 6)
            );
        }
        s +=
            "\n## Gates\n\n| gate | subject | measured | limit | passed |\n|---|---|---|---|---|\n";
        for g in &self.gates {
            s += &format!(
                "| {} | {} | {} | {} | {} |\n",
                g.gate,
                g.subject,
                fmt_opt(g.measured, 4),
                g.limit,
                if g.passed { "yes" } else { "**no**" }
            );
        }
        s += "\nWhere each limit comes from: `reports/ci/gates.json` (`why`).\n";
        s
    }
}

/// Writes `summary.json` and `summary.md` into `dir` (each atomically; the directory also holds
/// the committed gates file and the per-run reports, so it is not replaced as a whole).
pub fn write(dir: &Path, s: &CiSummary) -> Result<(), ReportError> {
    let jp = dir.join("summary.json");
    let text = super::output::json_text(&jp, s)?;
    crate::fsutil::write_atomic(&jp, text.as_bytes()).map_err(|e| ReportError::io(&jp, &e))?;
    let mp = dir.join("summary.md");
    crate::fsutil::write_atomic(&mp, s.markdown().as_bytes()).map_err(|e| ReportError::io(&mp, &e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(ade: f64, w: f64) -> CiSummary {
        CiSummary {
            crowdbench_version: "x".into(),
            git_commit: "x".into(),
            preset: "quick".into(),
            scenarios: vec![CiScenario {
                name: "s".into(),
                file: "s.json".into(),
                real_scene: Some("hotel".into()),
                report: "reports/ci/s".into(),
                wall_s: 1.0,
                error: None,
                obstacle_penetrations: Some(0),
                transfer: vec![],
                learned: vec![LearnedAde {
                    model: "hho".into(),
                    trained_on: "real".into(),
                    test: "real".into(),
                    ade_m: Some(ade),
                }],
                distances: vec![Distance {
                    statistic: "speed_m_s".into(),
                    unit: "m/s".into(),
                    w1: Some(0.1),
                    w1_over_sigma: Some(w),
                }],
            }],
            families: vec![],
            cvm_reference: vec![CvmReference {
                scene: "hotel".into(),
                ade_m: Some(0.3226),
                fde_m: Some(0.6169),
            }],
            gates: vec![],
            failures: vec![],
            wall_s: 1.0,
        }
    }

    fn gates(ade: f64, w: f64) -> Gates {
        Gates {
            description: "t".into(),
            simulation: SimulationGate {
                why: "w".into(),
                max_obstacle_penetrations: 0,
            },
            cvm_reference: CvmGate {
                why: "w".into(),
                tolerance_m: 1e-9,
                scenes: vec![CvmEntry {
                    scene: "hotel".into(),
                    ade_m: 0.3226,
                    fde_m: 0.6169,
                }],
            },
            learned_ade: LearnedGate {
                why: "w".into(),
                tolerance_m: 0.05,
                thresholds: vec![LearnedEntry {
                    scenario: "s".into(),
                    model: "hho".into(),
                    trained_on: "real".into(),
                    test: "real".into(),
                    ade_m: ade,
                    why: "w".into(),
                }],
            },
            crowd_stats: StatsGate {
                why: "w".into(),
                thresholds: vec![StatsEntry {
                    scenario: "s".into(),
                    statistic: "speed_m_s".into(),
                    w1_over_sigma: w,
                    why: "w".into(),
                }],
            },
        }
    }

    #[test]
    fn gates_pass_at_the_measured_values_and_fail_when_tightened_past_them() {
        let s = summary(1.25, 0.30);
        assert!(check_gates(&s, &gates(1.25, 0.30)).iter().all(|g| g.passed));
        // ADE 1.25 m against a threshold of 1.19 m + 0.05 m tolerance: fails.
        let r = check_gates(&s, &gates(1.19, 0.30));
        let failed: Vec<_> = r.iter().filter(|g| !g.passed).collect();
        assert_eq!(failed.len(), 1, "{failed:?}");
        assert_eq!(failed[0].gate, "learned_ade");
        assert!(
            failed[0].line().contains("measured 1.250000"),
            "{}",
            failed[0].line()
        );
        let r = check_gates(&s, &gates(1.25, 0.29));
        assert!(r.iter().any(|g| g.gate == "crowd_stats" && !g.passed));
        // A CVM value off by more than the tolerance fails; a penetration fails.
        let mut off = summary(1.25, 0.30);
        off.cvm_reference[0].ade_m = Some(0.3227);
        off.scenarios[0].obstacle_penetrations = Some(1);
        let r = check_gates(&off, &gates(1.25, 0.30));
        assert!(r.iter().any(|g| g.gate == "cvm_reference" && !g.passed));
        assert!(r.iter().any(|g| g.gate == "simulation" && !g.passed));
        // A threshold whose scenario was not measured fails.
        let mut missing = summary(1.25, 0.30);
        missing.scenarios.clear();
        let r = check_gates(&missing, &gates(1.25, 0.30));
        assert!(
            r.iter()
                .any(|g| g.gate == "learned_ade" && !g.passed && g.measured.is_none())
        );
    }
}
