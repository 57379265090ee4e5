//! `report.md`, rendered from the typed report (every number in it is in `report.json`).

use super::runs::runs_table;
use super::{RunReport, Side};
use crate::eval::{CRITICAL_RULE, ScoreRow};
use crate::model::predict::Sampling;
use crate::report::{fmt_opt, pair};

fn side_title(side: Side) -> &'static str {
    match side {
        Side::Synthetic => "synthetic",
        Side::Real => "real",
    }
}

fn trained(t: Option<Side>) -> &'static str {
    match t {
        Some(Side::Synthetic) => "synthetic",
        Some(Side::Real) => "real",
        None => "– (baseline)",
    }
}

/// The rows tested on `side`, learned models first (trained on synthetic, then real).
fn rows_on(r: &RunReport, side: Side) -> Vec<(Option<Side>, &ScoreRow)> {
    let mut out = Vec::new();
    for m in &r.provenance.models {
        for t in [Some(Side::Synthetic), Some(Side::Real), None] {
            if let Some(row) = r.row(m, t, side) {
                out.push((t, row));
            }
        }
    }
    out
}

fn metrics_table(r: &RunReport, side: Side) -> String {
    let rows = rows_on(r, side);
    let samples = r.rules["sampling"]["settings"]["samples"]
        .as_u64()
        .unwrap_or(0);
    let k = r.rules["sampling"]["settings"]["best_of"]
        .as_u64()
        .unwrap_or(0);
    let drawn = match Sampling::of_settings(&r.rules["sampling"]["settings"]) {
        Sampling::AroundMean => ", around the mean rollout",
        Sampling::Sequential => "",
    };
    let mut s = format!(
        "| model | trained on | ADE/FDE m | paper protocol ({samples} samples{drawn}) | best-of-{k} | NLL | Col-I % | Col-II % | Obst % |\n|---|---|---|---|---|---|---|---|---|\n"
    );
    for (t, row) in &rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            row.model_label(),
            trained(*t),
            pair(row.ade_m, row.fde_m),
            pair(row.paper_ade_m, row.paper_fde_m),
            pair(row.min_ade_m, row.min_fde_m),
            fmt_opt(row.nll_nats, 3),
            fmt_opt(row.col_pred_pct, 2),
            fmt_opt(row.col_gt_pct, 2),
            fmt_opt(row.obstacle_col_pct, 2),
        );
    }
    if let Some((_, row)) = rows.first() {
        s += &format!(
            "| *ground truth (the floor)* | | | | | | | {} | {} |\n",
            fmt_opt(row.gt_col_gt_pct, 2),
            fmt_opt(row.gt_obstacle_col_pct, 2)
        );
    }
    s
}

fn transfer_table(r: &RunReport) -> String {
    let mut s = String::from(
        "| model | syn → syn | syn → real | real → syn | real → real | Δ test, syn-trained | Δ test, real-trained | Δ train, on syn | Δ train, on real |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let d = |v: Option<f64>| v.map(|x| format!("{x:+.2}")).unwrap_or_else(|| "–".into());
    for t in &r.transfer {
        let c = |a: usize, b: usize| pair(t.cells[a][b].ade_m, t.cells[a][b].fde_m);
        if t.learned {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                t.model,
                c(0, 0),
                c(0, 1),
                c(1, 0),
                c(1, 1),
                d(t.delta_test_ade_m[0]),
                d(t.delta_test_ade_m[1]),
                d(t.delta_train_ade_m[0]),
                d(t.delta_train_ade_m[1])
            );
        } else {
            s += &format!(
                "| {} (baseline) | {} | | | {} | {} | | | |\n",
                t.model,
                c(0, 0),
                c(0, 1),
                d(t.delta_test_ade_m[0])
            );
        }
    }
    s
}

fn critical_table(r: &RunReport) -> String {
    let mut s = String::new();
    for side in Side::BOTH {
        let rows = rows_on(r, side);
        let Some((_, first)) = rows.first() else {
            continue;
        };
        s += &format!(
            "\n**{} test set**: {} obstacle-critical agents in {} windows (of {} agents).\n\n| model | trained on | ADE/FDE m on them | Obst % on them | Obst % on all |\n|---|---|---|---|---|\n",
            side_title(side),
            first.critical_agents,
            first.critical_windows,
            first.agents
        );
        for (t, row) in &rows {
            s += &format!(
                "| {} | {} | {} | {} | {} |\n",
                row.model_label(),
                trained(*t),
                pair(row.critical_ade_m, row.critical_fde_m),
                fmt_opt(row.critical_obstacle_col_pct, 2),
                fmt_opt(row.obstacle_col_pct, 2)
            );
        }
    }
    s
}

fn stats_table(r: &RunReport) -> String {
    let Some(dists) = r.crowd_stats["distances"].as_array() else {
        return "No crowd statistics.\n".into();
    };
    let g = |v: &serde_json::Value, k: &str| v[k].as_f64();
    let mut s = String::from(
        "| statistic | unit | real: median (mean ± sd), n | synthetic: median (mean ± sd), n | W1 | W1 / sd real |\n|---|---|---|---|---|---|\n",
    );
    let summary = |v: &serde_json::Value| {
        format!(
            "{} ({} ± {}), {}",
            fmt_opt(g(v, "p50"), 3),
            fmt_opt(g(v, "mean"), 3),
            fmt_opt(g(v, "std"), 3),
            v["n"].as_u64().unwrap_or(0)
        )
    };
    for d in dists {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            d["name"].as_str().unwrap_or(""),
            d["unit"].as_str().unwrap_or(""),
            summary(&d["real"]),
            summary(&d["other"]),
            fmt_opt(d["w1"].as_f64(), 3),
            fmt_opt(d["w1_over_sigma"].as_f64(), 2)
        );
    }
    s += "\nRules (the same for both sides):\n\n";
    if let Some(stats) = r.crowd_stats["real"]["stats"].as_array() {
        for st in stats {
            s += &format!(
                "- `{}` ({}): {}\n",
                st["name"].as_str().unwrap_or(""),
                st["unit"].as_str().unwrap_or(""),
                st["rule"].as_str().unwrap_or("")
            );
        }
    }
    s
}

/// A few sentences read off the tables: the best model on each test set, the sim-to-real gap
/// of each learned model, the crowd statistic furthest from the real one.
fn summary(r: &RunReport) -> String {
    let mut s = String::new();
    for side in Side::BOTH {
        let best = rows_on(r, side)
            .into_iter()
            .filter_map(|(t, row)| row.ade_m.map(|a| (a, t, row)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((ade, t, row)) = best {
            s += &format!(
                "- Lowest deterministic ADE on the {} test set: **{}**{} with {ade:.2} m (FDE {}).\n",
                side_title(side),
                row.model_label(),
                t.map(|t| format!(" trained on {}", side_title(t)))
                    .unwrap_or_default(),
                fmt_opt(row.fde_m, 2)
            );
        }
    }
    for t in r.transfer.iter().filter(|t| t.learned) {
        if let (Some(gap), Some(real)) = (t.delta_train_ade_m[1], t.cells[1][1].ade_m) {
            s += &format!(
                "- {} trained on the synthetic crowd scores {} m ADE on the real test set, against {real:.2} m trained on real data ({}).\n",
                t.model,
                fmt_opt(t.cells[0][1].ade_m, 2),
                if gap <= 0.0 {
                    format!("{:.2} m better", -gap)
                } else {
                    format!("{gap:.2} m worse")
                }
            );
        }
    }
    for line in super::draws::summary_lines(r) {
        s += &format!("- {line}\n");
    }
    if r.draws.is_empty() && r.transfer.iter().any(|t| t.learned) {
        s += &format!(
            "- One draw of the synthetic crowd (seed {}): the figures of the models trained on it are one sample of the crowd; `bench run --seeds N` gives their median and range over N draws.\n",
            r.scenario.seed
        );
    }
    if let Some(far) = r.crowd_stats["distances"].as_array().and_then(|d| {
        d.iter()
            .filter(|x| x["w1_over_sigma"].is_number())
            .max_by(|a, b| {
                a["w1_over_sigma"]
                    .as_f64()
                    .unwrap_or(0.0)
                    .total_cmp(&b["w1_over_sigma"].as_f64().unwrap_or(0.0))
            })
    }) {
        s += &format!(
            "- The crowd statistic furthest from the real one: `{}` (W1 = {} real standard deviations).\n",
            far["name"].as_str().unwrap_or(""),
            fmt_opt(far["w1_over_sigma"].as_f64(), 2)
        );
    }
    s
}

/// The whole document.
pub fn markdown(r: &RunReport) -> String {
    let mut s = format!("# crowdbench report: {}\n\n", r.title);
    if r.is_quick() {
        s += "> **Preset `quick`**: a smoke test of the pipeline (tiny models, seconds of training, fewer samples and windows). Its numbers are not results.\n\n";
    }
    s += &format!(
        "The synthetic crowd of scenario `{}` ({}; seed {}) beside the real recordings of **{}**. {}\n\n\
         Every learned model is trained twice, on the synthetic dataset's train/val parts and on the real scene's leave-one-scene-out split, and both runs are tested on both test sets; the baselines are tested on both. ADE/FDE in metres.\n",
        r.scenario.file,
        r.scenario.name,
        r.scenario.seed,
        r.scenario.real_scene,
        r.scenario.description
    );
    s += &format!("\n## Summary\n\n{}", summary(r));
    s += "\n## Test sets\n\n| side | what | windows | agents |\n|---|---|---|---|\n";
    for t in &r.test_sets {
        s += &format!(
            "| {} | {} | {} | {} |\n",
            t.side.name(),
            t.description,
            t.windows,
            t.agents
        );
    }
    for w in &r.warnings {
        s += &format!("\n**Warning:** {w}\n");
    }
    for side in Side::BOTH {
        let name = r
            .test_set(side)
            .map(|t| format!("{} / {}", t.dataset, t.scene))
            .unwrap_or_default();
        s += &format!(
            "\n## Metrics on the {} test set ({name})\n\n{}",
            side_title(side),
            metrics_table(r, side)
        );
    }
    s += &format!(
        "\nRules: {}. Paper protocol: {}. Col-I/Col-II as Trajnet++ (% of agents), Obst: swept disc of radius {} m against the obstacles (parry2d), % of trajectories.\n",
        r.rules["sampling"]["text"].as_str().unwrap_or(""),
        r.rules["sampling"]["paper_rule"].as_str().unwrap_or(""),
        r.rules["metrics"]["obstacle_collision"]["body_radius_m"]
    );
    s += "\n## Transfer: trained on {synthetic, real} × tested on {synthetic, real}\n\nADE/FDE of the deterministic prediction. Δ test = ADE on the synthetic test set − ADE on the real one, for the same run (how much easier the synthetic crowd is to predict). Δ train = ADE of the synthetic-trained run − ADE of the real-trained run, on the same test set (on the real test set: the sim-to-real gap).\n\n";
    s += &transfer_table(r);
    let draws = super::draws::section(r);
    if !draws.is_empty() {
        s += "\n";
        s += &draws;
    }
    s += &format!(
        "\n## Obstacle-critical agents\n\n{CRITICAL_RULE}. The sharpest test of obstacle awareness: a model that ignores obstacles walks into them here.\n"
    );
    s += &critical_table(r);
    s += "\n## Crowd statistics, real vs synthetic\n\nW1: the Wasserstein-1 distance between the two sample distributions (in the statistic's unit); W1 / sd real: the same divided by the real distribution's standard deviation.\n\n";
    s += &stats_table(r);
    s += "\n## Figures\n";
    for f in &r.figures {
        s += &format!(
            "\n### {}\n\n![{}](figures/{})\n\n{} (Also as [SVG](figures/{}).)\n",
            f.title,
            f.title,
            f.png(),
            f.caption,
            f.svg()
        );
    }
    s += "\n## Runs\n\n";
    s += &runs_table(r);
    let p = &r.provenance;
    s += &format!(
        "\n## Provenance\n\n- crowdbench {} (git {}), burn backend `{}`, {} cores{}\n- scenario `{}`, sha256 `{}`, seed {}\n- synthetic dataset `{}`; real dataset `{}`\n- preset `{}`; models {}; sample seed {}\n- test sets: {}\n",
        p.crowdbench_version,
        p.git_commit,
        p.backend,
        p.cores,
        p.cpu
            .as_ref()
            .map(|c| format!("; CPU {}", c.describe()))
            .unwrap_or_default(),
        r.scenario.file,
        r.scenario.sha256,
        r.scenario.seed,
        p.synthetic_dataset,
        p.real_dataset,
        p.preset,
        p.models.join(", "),
        p.sample_seed,
        r.test_sets
            .iter()
            .map(|t| format!(
                "{} `{}`",
                t.side.name(),
                &t.digest[..16.min(t.digest.len())]
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += "\n## Timing\n\nWall clock of this run (the only part of the report that changes between runs of the same inputs).\n\n| stage | seconds | what happened |\n|---|---|---|\n";
    for st in &r.timing.stages {
        s += &format!("| {} | {:.1} | {} |\n", st.stage, st.wall_s, st.detail);
    }
    s += &format!("| **total** | {:.1} | |\n", r.timing.total_s);
    s
}
