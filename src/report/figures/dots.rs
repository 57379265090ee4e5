//! Dots per category (model), one per draw of the synthetic crowd, beside horizontal reference
//! lines (a baseline's figure, a run trained on real data): how far the draws spread.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::bars::{Categories, category_label};
use super::{DrawResult, Plot, Swatch, font, legend_box};

/// One panel: a column of dots per category.
#[derive(Debug, Clone)]
pub struct DotPanel {
    pub title: String,
    /// Axis label with its unit (`ADE (m)`).
    pub y_label: String,
    /// (label, colour, one value per draw; `None` draws no dot).
    pub categories: Vec<(String, RGBColor, Vec<Option<f64>>)>,
    /// A short black tick across one category's column: (category index, value).
    pub ticks: Vec<(usize, f64)>,
    /// Dashed lines across the panel: (colour, value).
    pub lines: Vec<(RGBColor, f64)>,
    /// The legend of this panel's ticks and lines.
    pub legend: Vec<(String, Swatch)>,
}

/// Panels of dots side by side.
pub struct DotPlot {
    pub title: String,
    pub panels: Vec<DotPanel>,
}

const PANEL_W: u32 = 460;
const PANEL_H: u32 = 420;

impl Plot for DotPlot {
    fn size(&self) -> (u32, u32) {
        (PANEL_W * self.panels.len().max(1) as u32, PANEL_H + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let body = root.titled(&self.title, font(20))?;
        let areas = body.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(panel, area)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    panel: &DotPanel,
    area: &DrawingArea<DB, Shift>,
) -> DrawResult<DB> {
    let n = panel.categories.len().max(1);
    let values = panel
        .categories
        .iter()
        .flat_map(|(_, _, v)| v.iter().flatten().copied())
        .chain(panel.ticks.iter().map(|t| t.1))
        .chain(panel.lines.iter().map(|l| l.1));
    let ymax = values.fold(0.0f64, f64::max);
    let ymax = if ymax > 0.0 { ymax * 1.25 } else { 1.0 };
    let labels: Vec<String> = panel.categories.iter().map(|c| c.0.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title.as_str(), font(15))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(Categories { n }, 0.0..ymax)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&|x| category_label(&labels, *x))
        .x_label_style(font(12))
        .y_label_style(font(12))
        .draw()?;
    for &(color, v) in &panel.lines {
        let x0 = -0.5;
        let x1 = n as f64 - 0.5;
        let dash = (x1 - x0) / 60.0;
        let segments = (0..30).map(|k| {
            let a = x0 + 2.0 * k as f64 * dash;
            PathElement::new(vec![(a, v), (a + dash, v)], color.stroke_width(2))
        });
        chart.draw_series(segments)?;
    }
    for &(i, v) in &panel.ticks {
        let c = i as f64;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(c - 0.35, v), (c + 0.35, v)],
            BLACK.stroke_width(2),
        )))?;
    }
    for (i, (_, color, vals)) in panel.categories.iter().enumerate() {
        let k = vals.len().max(1) as f64;
        // The draws side by side across the column, in seed order.
        let dots = vals.iter().enumerate().filter_map(|(d, v)| {
            v.map(|v| {
                let x = i as f64 - 0.25 + 0.5 * (d as f64 + 0.5) / k;
                Circle::new((x, v), 5, color.filled())
            })
        });
        chart.draw_series(dots)?;
    }
    // Below the panel's title, inside the plot's top right (the y range leaves room there).
    legend_box(&area.margin(34, 0, 0, 14), &panel.legend)
}
