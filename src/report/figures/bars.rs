//! Grouped bars: one group per category (model), one bar per series (test set), one panel per
//! metric.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;

use super::{DrawResult, Plot, font};

/// One metric's panel.
#[derive(Debug, Clone)]
pub struct BarPanel {
    /// Axis label with its unit (`ADE (m)`).
    pub y_label: String,
    pub categories: Vec<String>,
    /// (series label, colour, one value per category; `None` draws no bar).
    pub series: Vec<(String, RGBColor, Vec<Option<f64>>)>,
}

/// An x axis of `n` categories centred on 0, 1, …, n − 1, with a tick at each centre.
pub(super) struct Categories {
    pub(super) n: usize,
}

impl Ranged for Categories {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let (lo, hi) = (-0.5, self.n as f64 - 0.5);
        let t = (v - lo) / (hi - lo);
        limit.0 + (t * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        (0..self.n).map(|i| i as f64).collect()
    }

    fn range(&self) -> Range<f64> {
        -0.5..self.n as f64 - 0.5
    }
}

/// The label of category tick `x`: the category's at a centre, none between.
pub(super) fn category_label(labels: &[String], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() < 1e-6 && i >= 0.0 {
        labels.get(i as usize).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

/// Panels of grouped bars side by side.
pub struct GroupedBars {
    pub title: String,
    pub panels: Vec<BarPanel>,
}

const PANEL_W: u32 = 420;
const PANEL_H: u32 = 380;

impl Plot for GroupedBars {
    fn size(&self) -> (u32, u32) {
        (PANEL_W * self.panels.len().max(1) as u32, PANEL_H + 70)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let body = root.titled(&self.title, font(20))?;
        let (body, legend) = body.split_vertically(PANEL_H);
        let areas = body.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let n = panel.categories.len().max(1);
            let ymax = panel
                .series
                .iter()
                .flat_map(|(_, _, v)| v.iter().flatten())
                .fold(0.0f64, |a, &b| a.max(b));
            let ymax = if ymax > 0.0 { ymax * 1.15 } else { 1.0 };
            let cats = panel.categories.clone();
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(60)
                .y_label_area_size(55)
                .build_cartesian_2d(Categories { n }, 0.0..ymax)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .y_desc(panel.y_label.as_str())
                .x_label_formatter(&|x| category_label(&cats, *x))
                .x_label_style(font(12))
                .y_label_style(font(12))
                .draw()?;
            let k = panel.series.len().max(1) as f64;
            let width = 0.8 / k;
            for (s, (_, color, values)) in panel.series.iter().enumerate() {
                let bars = values.iter().enumerate().filter_map(|(i, v)| {
                    v.map(|v| {
                        let x0 = i as f64 - 0.4 + s as f64 * width;
                        Rectangle::new([(x0, 0.0), (x0 + width * 0.92, v)], color.filled())
                    })
                });
                chart.draw_series(bars)?;
                let labels = values.iter().enumerate().filter_map(|(i, v)| {
                    v.map(|v| {
                        let x0 = i as f64 - 0.4 + s as f64 * width;
                        Text::new(
                            format!("{v:.2}"),
                            (x0, v + ymax * 0.01),
                            font(10).pos(plotters::style::text_anchor::Pos::new(
                                plotters::style::text_anchor::HPos::Left,
                                plotters::style::text_anchor::VPos::Bottom,
                            )),
                        )
                    })
                });
                chart.draw_series(labels)?;
            }
        }
        let mut x = 20;
        if let Some(p) = self.panels.first() {
            for (label, color, _) in &p.series {
                legend.draw(&Rectangle::new([(x, 12), (x + 18, 28)], color.filled()))?;
                legend.draw(&Text::new(label.clone(), (x + 24, 13), font(13)))?;
                x += 40 + 8 * label.len() as i32;
            }
        }
        Ok(())
    }
}
