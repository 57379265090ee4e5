//! The draws figure of `bench run --seeds N` (split from `draws.rs`, which keeps the typed
//! section and its markdown): per model, one dot per draw.

use super::{RunReport, Side};

/// The draws figure: per model, one dot per draw, on the real test set (beside constant
/// velocity's figure and the run trained on real data) and on each draw's own test set.
/// `None` with one draw.
pub fn figure(
    dir: &std::path::Path,
    r: &RunReport,
) -> Result<Option<crate::report::figures::FigureFile>, crate::report::ReportError> {
    use crate::report::figures::dots::{DotPanel, DotPlot};
    use crate::report::figures::{FigureFile, Swatch, model_color, render};
    if r.draws.len() < 2 {
        return Ok(None);
    }
    let n = r.draws.len();
    let column = |test: Side, learned_only: bool| {
        r.draw_spreads
            .iter()
            .filter(|s| s.test == test && (!learned_only || s.trained_on.is_some()))
            .map(|s| (s.model.clone(), model_color(&s.model), s.ade_m.clone()))
            .collect::<Vec<_>>()
    };
    let real_cols = column(Side::Real, true);
    let ticks = real_cols
        .iter()
        .enumerate()
        .filter_map(|(i, (m, _, _))| {
            r.transfer
                .iter()
                .find(|t| &t.model == m)
                .and_then(|t| t.cells[1][1].ade_m)
                .map(|a| (i, a))
        })
        .collect::<Vec<_>>();
    let cvm_real = r
        .transfer
        .iter()
        .find(|t| t.model == "cvm")
        .and_then(|t| t.cells[0][1].ade_m);
    let mut legend = Vec::new();
    if !ticks.is_empty() {
        legend.push((
            "trained on real".to_string(),
            Swatch::Line(plotters::style::BLACK),
        ));
    }
    if let Some(c) = cvm_real {
        legend.push((
            format!("cvm ({c:.2} m)"),
            Swatch::Dashed(model_color("cvm")),
        ));
    }
    let quick = if r.is_quick() {
        " (quick: smoke test)"
    } else {
        ""
    };
    let plot = DotPlot {
        title: format!(
            "{}: ADE over {n} draws of the synthetic crowd (seeds {}–{}){quick}",
            r.scenario.name,
            r.draws[0].seed,
            r.draws[n - 1].seed
        ),
        panels: vec![
            DotPanel {
                title: "tested on the real test set".into(),
                y_label: "ADE (m)".into(),
                categories: real_cols,
                ticks,
                lines: cvm_real
                    .map(|c| vec![(model_color("cvm"), c)])
                    .unwrap_or_default(),
                legend,
            },
            DotPanel {
                title: "tested on each draw's own test set".into(),
                y_label: "ADE (m)".into(),
                categories: column(Side::Synthetic, false),
                ticks: Vec::new(),
                lines: Vec::new(),
                legend: Vec::new(),
            },
        ],
    };
    let stem = "draws".to_string();
    render(&plot, dir, &stem)?;
    Ok(Some(FigureFile {
        stem,
        title: format!("ADE over {n} draws of the synthetic crowd"),
        caption: format!(
            "One dot per draw (seeds {}, left to right in each column). Left: each learned model trained on a draw and tested on the real test set, beside the same model trained on real data (black tick) and constant velocity on the real test set (dashed). Right: every model on each draw's own test set, the learned ones trained on that draw. Deterministic ADE.",
            r.draws
                .iter()
                .map(|d| d.seed.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }))
}
