//! Plain-text tables of score rows for the terminal. Column names match the README's.

use crate::eval::ScoreRow;

fn f(x: Option<f64>, digits: usize) -> String {
    x.map(|v| format!("{v:.digits$}"))
        .unwrap_or_else(|| "-".into())
}

/// The header of [`format_rows`], in order.
pub const COLUMNS: [&str; 19] = [
    "model",
    "scene",
    "windows",
    "agents",
    "ADE m",
    "FDE m",
    "minADE m",
    "minFDE m",
    "paper ADE m",
    "paper FDE m",
    "NLL",
    "Col-I %",
    "Col-II %",
    "GT Col-II %",
    "Obst %",
    "GT Obst %",
    "crit",
    "crit ADE m",
    "crit Obst %",
];

/// Formats rows as an aligned table (one line per scene, the average last). A `quick` row's
/// model reads `hho (quick)`.
pub fn format_rows(rows: &[ScoreRow]) -> String {
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.model_label(),
                r.scene.clone(),
                r.windows.to_string(),
                r.agents.to_string(),
                f(r.ade_m, 3),
                f(r.fde_m, 3),
                f(r.min_ade_m, 3),
                f(r.min_fde_m, 3),
                f(r.paper_ade_m, 3),
                f(r.paper_fde_m, 3),
                f(r.nll_nats, 3),
                f(r.col_pred_pct, 2),
                f(r.col_gt_pct, 2),
                f(r.gt_col_gt_pct, 2),
                f(r.obstacle_col_pct, 2),
                f(r.gt_obstacle_col_pct, 2),
                r.critical_agents.to_string(),
                f(r.critical_ade_m, 3),
                f(r.critical_obstacle_col_pct, 2),
            ]
        })
        .collect();
    let widths: Vec<usize> = (0..COLUMNS.len())
        .map(|c| {
            body.iter()
                .map(|r| r[c].chars().count())
                .chain([COLUMNS[c].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: Vec<String>| {
        cells
            .iter()
            .enumerate()
            .map(|(c, s)| {
                if c < 2 {
                    format!("{s:<w$}", w = widths[c])
                } else {
                    format!("{s:>w$}", w = widths[c])
                }
            })
            .collect::<Vec<_>>()
            .join("  ")
            .trim_end()
            .to_string()
    };
    let mut out = line(COLUMNS.iter().map(|s| s.to_string()).collect());
    out.push('\n');
    for r in body {
        out.push_str(&line(r));
        out.push('\n');
    }
    out
}
