//! Plain-text table of score rows for the terminal.

use crate::eval::ScoreRow;

fn f(x: Option<f64>, digits: usize) -> String {
    x.map(|v| format!("{v:.digits$}"))
        .unwrap_or_else(|| "-".into())
}

/// Formats rows as an aligned table (one line per scene, the average last).
pub fn format_rows(rows: &[ScoreRow]) -> String {
    let header = [
        "model",
        "scene",
        "windows",
        "agents",
        "ADE m",
        "FDE m",
        "minADE",
        "minFDE",
        "Col-I %",
        "Col-II %",
        "GT Col %",
        "Obst %",
        "GT Obst %",
    ];
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.model.clone(),
                r.scene.clone(),
                r.windows.to_string(),
                r.agents.to_string(),
                f(r.ade_m, 3),
                f(r.fde_m, 3),
                f(r.min_ade_m, 3),
                f(r.min_fde_m, 3),
                f(r.col_pred_pct, 2),
                f(r.col_gt_pct, 2),
                f(r.gt_col_gt_pct, 2),
                f(r.obstacle_col_pct, 2),
                f(r.gt_obstacle_col_pct, 2),
            ]
        })
        .collect();
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            body.iter()
                .map(|r| r[c].len())
                .chain([header[c].len()])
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
    };
    let mut out = line(header.iter().map(|s| s.to_string()).collect());
    out.push('\n');
    for r in body {
        out.push_str(&line(r));
        out.push('\n');
    }
    out
}
