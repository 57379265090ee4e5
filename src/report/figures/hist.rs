//! Histograms of two (or more) distributions over the same bins, drawn as outlines over each
//! other (one translucent fill each), normalised to shares so that datasets of different sizes
//! compare.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{DrawResult, Plot, Swatch, font, legend_box};

/// One panel: bin edges and, per series, the share of samples per bin.
#[derive(Debug, Clone)]
pub struct HistPanel {
    /// The quantity and its unit (`walking speed (m/s)`).
    pub x_label: String,
    /// `bins + 1` edges.
    pub edges: Vec<f64>,
    /// (label, colour, share of samples per bin, in %).
    pub series: Vec<(String, RGBColor, Vec<f64>)>,
}

/// Panels side by side.
pub struct Histograms {
    pub title: String,
    pub panels: Vec<HistPanel>,
}

const PANEL_W: u32 = 520;
const PANEL_H: u32 = 380;

impl Plot for Histograms {
    fn size(&self) -> (u32, u32) {
        (PANEL_W * self.panels.len().max(1) as u32, PANEL_H + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let body = root.titled(&self.title, font(20))?;
        let areas = body.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let (Some(&x0), Some(&x1)) = (panel.edges.first(), panel.edges.last()) else {
                continue;
            };
            let ymax = panel
                .series
                .iter()
                .flat_map(|(_, _, v)| v.iter())
                .fold(0.0f64, |a, &b| a.max(b))
                .max(1e-9)
                * 1.1;
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(x0..x1, 0.0..ymax)?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc("share of samples (%)")
                .label_style(font(12))
                .draw()?;
            for (_, color, shares) in &panel.series {
                let c = *color;
                chart.draw_series(shares.iter().enumerate().map(|(i, &v)| {
                    Rectangle::new(
                        [(panel.edges[i], 0.0), (panel.edges[i + 1], v)],
                        c.mix(0.25).filled(),
                    )
                }))?;
                // The outline as a step line.
                let mut pts = vec![(x0, 0.0)];
                for (i, &v) in shares.iter().enumerate() {
                    pts.push((panel.edges[i], v));
                    pts.push((panel.edges[i + 1], v));
                }
                pts.push((x1, 0.0));
                chart.draw_series(std::iter::once(PathElement::new(pts, c.stroke_width(2))))?;
            }
            let entries: Vec<(String, Swatch)> = panel
                .series
                .iter()
                .map(|(l, c, _)| (l.clone(), Swatch::Fill(*c)))
                .collect();
            legend_box(&chart.plotting_area().strip_coord_spec(), &entries)?;
        }
        Ok(())
    }
}
