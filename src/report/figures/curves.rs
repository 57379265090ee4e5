//! Line plots of curves over epochs (training NLL, validation ADE), one line per run.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{DrawResult, Plot, Swatch, font, legend_box};

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub color: RGBColor,
    pub dashed: bool,
    /// (epoch, value).
    pub points: Vec<(f64, f64)>,
}

/// One panel: axis labels with their units and the curves.
#[derive(Debug, Clone)]
pub struct CurvePanel {
    pub x_label: String,
    /// Ticks at whole numbers only (epochs).
    pub integer_x: bool,
    pub y_label: String,
    pub curves: Vec<Curve>,
}

/// Panels side by side.
pub struct Curves {
    pub title: String,
    pub panels: Vec<CurvePanel>,
}

const PANEL_W: u32 = 520;
const PANEL_H: u32 = 380;

fn dashed(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    // Segments alternately drawn and skipped, 10 pieces per epoch step.
    let mut out = Vec::new();
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        for k in (0..10).step_by(2) {
            let t0 = k as f64 / 10.0;
            let t1 = (k + 1) as f64 / 10.0;
            out.push(vec![
                (a.0 + (b.0 - a.0) * t0, a.1 + (b.1 - a.1) * t0),
                (a.0 + (b.0 - a.0) * t1, a.1 + (b.1 - a.1) * t1),
            ]);
        }
    }
    out
}

impl Plot for Curves {
    fn size(&self) -> (u32, u32) {
        (PANEL_W * self.panels.len().max(1) as u32, PANEL_H + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let body = root.titled(&self.title, font(20))?;
        let areas = body.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let pts = panel.curves.iter().flat_map(|c| c.points.iter());
            let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
            let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
            for &(x, y) in pts {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            if !(x0.is_finite() && x1.is_finite()) {
                (x0, x1) = (0.0, 1.0);
            }
            if !(y0.is_finite() && y1.is_finite()) {
                (y0, y1) = (0.0, 1.0);
            }
            let pad = ((y1 - y0) * 0.08).max(1e-3);
            let xr = if panel.integer_x {
                (x0.min(1.0) - 0.5)..(x1 + 0.5)
            } else {
                let xp = ((x1 - x0) * 0.05).max(1e-3);
                (x0 - xp)..(x1 + xp)
            };
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(xr, y0 - pad..y1 + pad)?;
            let integer = panel.integer_x;
            let ticks = (x1 - x0.min(1.0)) as usize + 2;
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style(font(12));
            if integer {
                mesh.x_labels(ticks).x_label_formatter(&|x| {
                    if (x - x.round()).abs() < 1e-6 {
                        format!("{}", x.round() as i64)
                    } else {
                        String::new()
                    }
                });
            }
            mesh.draw()?;
            for Curve {
                color,
                dashed: is_dashed,
                points,
                ..
            } in &panel.curves
            {
                let c = *color;
                let style = c.stroke_width(2);
                let dash = *is_dashed;
                if dash {
                    chart.draw_series(
                        dashed(points)
                            .into_iter()
                            .map(move |seg| PathElement::new(seg, style)),
                    )?;
                } else {
                    chart.draw_series(LineSeries::new(points.iter().copied(), style))?;
                }
                chart.draw_series(
                    points
                        .iter()
                        .map(move |&(x, y)| Circle::new((x, y), 3, c.filled())),
                )?;
            }
            let entries: Vec<(String, Swatch)> = panel
                .curves
                .iter()
                .map(|c| {
                    let s = if c.dashed {
                        Swatch::Dashed(c.color)
                    } else {
                        Swatch::Line(c.color)
                    };
                    (c.label.clone(), s)
                })
                .collect();
            legend_box(&chart.plotting_area().strip_coord_spec(), &entries)?;
        }
        Ok(())
    }
}
