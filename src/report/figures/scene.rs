//! Scenes: the obstacles with every track over them, and panels of chosen windows with the
//! observed path, the ground truth and two models' predictions (our version of the paper's
//! Figure 3). Axes are in metres with equal scale on both.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{DrawResult, GROUND_TRUTH, Plot, font};
use crate::geometry::{Geometry, Obstacle, ObstacleKind, Point};

fn kind_color(kind: ObstacleKind) -> RGBColor {
    match kind {
        ObstacleKind::LampPost => RGBColor(68, 68, 68),
        ObstacleKind::Tree => RGBColor(46, 125, 50),
        ObstacleKind::Bench => RGBColor(141, 110, 99),
        ObstacleKind::Wall => RGBColor(0, 0, 0),
        ObstacleKind::Building => RGBColor(120, 120, 120),
        ObstacleKind::Car => RGBColor(21, 101, 192),
        ObstacleKind::ShopEntrance => RGBColor(106, 27, 154),
    }
}

fn disc(center: Point, r: f64) -> Vec<(f64, f64)> {
    (0..32)
        .map(|i| {
            let a = i as f64 / 32.0 * std::f64::consts::TAU;
            (center[0] + r * a.cos(), center[1] + r * a.sin())
        })
        .collect()
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws every obstacle in its real shape (doors as orange circles).
fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    obstacles: &[Obstacle],
) -> DrawResult<DB> {
    for o in obstacles {
        let c = kind_color(o.kind);
        let series: Vec<DynElement<'static, DB, (f64, f64)>> = match &o.geometry {
            Geometry::Disc { center, radius_m } => {
                vec![Polygon::new(disc(*center, *radius_m), c.filled()).into_dyn()]
            }
            Geometry::Rect { .. } | Geometry::Polygon { .. } => {
                let pts: Vec<(f64, f64)> = o.outline().iter().map(|p| (p[0], p[1])).collect();
                vec![Polygon::new(pts, c.mix(0.8).filled()).into_dyn()]
            }
            Geometry::Walls { chains } => chains
                .iter()
                .map(|ch| {
                    let pts: Vec<(f64, f64)> = ch.iter().map(|p| (p[0], p[1])).collect();
                    PathElement::new(pts, c.stroke_width(3)).into_dyn()
                })
                .collect(),
        };
        chart.draw_series(series)?;
        if let Some(door) = &o.door {
            let orange = RGBColor(255, 111, 0);
            chart.draw_series(std::iter::once(PathElement::new(
                disc(door.center, 0.5 * door.width_m)
                    .into_iter()
                    .chain(std::iter::once((
                        door.center[0] + 0.5 * door.width_m,
                        door.center[1],
                    )))
                    .collect::<Vec<_>>(),
                orange.stroke_width(2),
            )))?;
        }
    }
    Ok(())
}

/// The extent `[min_x, min_y, max_x, max_y]` of points and obstacles, with a margin.
pub fn extent<'a>(
    points: impl Iterator<Item = &'a Point>,
    obstacles: &[Obstacle],
    margin: f64,
) -> [f64; 4] {
    let mut e = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut add = |x: f64, y: f64| {
        e[0] = e[0].min(x);
        e[1] = e[1].min(y);
        e[2] = e[2].max(x);
        e[3] = e[3].max(y);
    };
    for p in points {
        add(p[0], p[1]);
    }
    for o in obstacles {
        let b = o.bounds();
        add(b[0], b[1]);
        add(b[2], b[3]);
    }
    if !e.iter().all(|v| v.is_finite()) {
        return [-1.0, -1.0, 1.0, 1.0];
    }
    [e[0] - margin, e[1] - margin, e[2] + margin, e[3] + margin]
}

/// Pixel size of a plot area of `extent` at equal scale, the longer side `long_px`.
fn equal_scale(extent: [f64; 4], long_px: f64) -> (u32, u32) {
    let w = (extent[2] - extent[0]).max(1e-6);
    let h = (extent[3] - extent[1]).max(1e-6);
    let s = long_px / w.max(h);
    (
        (w * s).round().max(200.0) as u32,
        (h * s).round().max(200.0) as u32,
    )
}

/// Every pedestrian's track in `recs`, cut where a frame is missing.
pub fn track_pieces(recs: &[crate::data::Recording]) -> Vec<(i64, Vec<Point>)> {
    let mut out = Vec::new();
    for rec in recs {
        for (ped, track) in rec.tracks() {
            let mut piece: Vec<Point> = Vec::new();
            let mut last = i64::MIN;
            for (frame, p) in track {
                if frame != last.wrapping_add(rec.frame_step) && piece.len() > 1 {
                    out.push((ped, std::mem::take(&mut piece)));
                } else if frame != last.wrapping_add(rec.frame_step) {
                    piece.clear();
                }
                piece.push(p);
                last = frame;
            }
            if piece.len() > 1 {
                out.push((ped, piece));
            }
        }
    }
    out
}

/// A scene's obstacles and every track over them.
pub struct SceneTracks<'a> {
    pub title: String,
    pub obstacles: &'a [Obstacle],
    /// One polyline per continuous piece of a pedestrian's track, with the pedestrian id.
    pub tracks: Vec<(i64, Vec<Point>)>,
}

const LABELS_X: u32 = 45;
const LABELS_Y: u32 = 55;
const CAPTION: u32 = 40;

impl SceneTracks<'_> {
    fn extent(&self) -> [f64; 4] {
        extent(
            self.tracks.iter().flat_map(|(_, t)| t.iter()),
            self.obstacles,
            0.5,
        )
    }
}

impl Plot for SceneTracks<'_> {
    fn size(&self) -> (u32, u32) {
        let (w, h) = equal_scale(self.extent(), 900.0);
        (w + LABELS_Y + 30 + 150, h + LABELS_X + CAPTION + 20)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let e = self.extent();
        let (w, _) = self.size();
        let (plot_area, legend_area) = root.split_horizontally(w - 150);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(&self.title, font(20))
            .margin(10)
            .x_label_area_size(LABELS_X)
            .y_label_area_size(LABELS_Y)
            .build_cartesian_2d(e[0]..e[2], e[1]..e[3])?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(font(13))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for (ped, t) in &self.tracks {
            let hue = ((*ped * 137).rem_euclid(360)) as f64 / 360.0;
            let c = HSLColor(hue, 0.7, 0.45);
            chart.draw_series(std::iter::once(PathElement::new(
                t.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                c.mix(0.55).stroke_width(1),
            )))?;
        }
        draw_obstacles(&mut chart, self.obstacles)?;
        // The legend beside the plot: obstacle kinds, and what the lines are.
        let mut kinds: Vec<ObstacleKind> = self.obstacles.iter().map(|o| o.kind).collect();
        kinds.dedup();
        let mut y = 60;
        legend_area.draw(&Text::new("legend", (5, y - 25), font(14)))?;
        legend_area.draw(&PathElement::new(
            vec![(5, y), (25, y)],
            HSLColor(0.6, 0.7, 0.45).stroke_width(2),
        ))?;
        legend_area.draw(&Text::new("track (one colour", (30, y - 7), font(12)))?;
        legend_area.draw(&Text::new("per pedestrian)", (30, y + 7), font(12)))?;
        let mut seen = Vec::new();
        for k in kinds {
            if seen.contains(&k) {
                continue;
            }
            seen.push(k);
            y += 28;
            legend_area.draw(&Rectangle::new(
                [(5, y - 6), (25, y + 6)],
                kind_color(k).filled(),
            ))?;
            legend_area.draw(&Text::new(k.name(), (30, y - 7), font(12)))?;
        }
        if self.obstacles.iter().any(|o| o.door.is_some()) {
            y += 28;
            legend_area.draw(&Circle::new(
                (15, y),
                6,
                RGBColor(255, 111, 0).stroke_width(2),
            ))?;
            legend_area.draw(&Text::new("door (gap)", (30, y - 7), font(12)))?;
        }
        Ok(())
    }
}

/// One window of a prediction figure.
#[derive(Debug, Clone)]
pub struct WindowPanel {
    pub title: String,
    pub center: Point,
    /// Half the side of the square shown, metres.
    pub half_extent_m: f64,
    pub observed: Vec<Point>,
    /// The ground-truth future.
    pub truth: Vec<Point>,
    /// (label, colour, predicted future).
    pub predictions: Vec<(String, RGBColor, Vec<Point>)>,
    /// The other pedestrians' positions over the window (grey).
    pub others: Vec<Vec<Point>>,
}

/// Panels of windows side by side, over the scene's obstacles.
pub struct PredictionPanels<'a> {
    pub title: String,
    pub obstacles: &'a [Obstacle],
    pub panels: Vec<WindowPanel>,
}

const PANEL_PX: u32 = 430;

impl Plot for PredictionPanels<'_> {
    fn size(&self) -> (u32, u32) {
        (PANEL_PX * self.panels.len().max(1) as u32, PANEL_PX + 80)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let body = root.titled(&self.title, font(20))?;
        let (body, legend) = body.split_vertically(PANEL_PX + 10);
        let areas = body.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let c = panel.center;
            let h = panel.half_extent_m;
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, font(13))
                .margin(8)
                .x_label_area_size(35)
                .y_label_area_size(45)
                .build_cartesian_2d(c[0] - h..c[0] + h, c[1] - h..c[1] + h)?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .label_style(font(11))
                .light_line_style(WHITE.mix(0.0))
                .draw()?;
            // Clip: draw only what lies near the square (plotters does not clip elements).
            let inside = |p: &Point| (p[0] - c[0]).abs() <= h && (p[1] - c[1]).abs() <= h;
            for o in &panel.others {
                let pts: Vec<(f64, f64)> = o
                    .iter()
                    .filter(|p| inside(p))
                    .map(|p| (p[0], p[1]))
                    .collect();
                chart.draw_series(std::iter::once(PathElement::new(
                    pts,
                    RGBColor(170, 170, 170).stroke_width(1),
                )))?;
            }
            let near: Vec<Obstacle> = self
                .obstacles
                .iter()
                .filter(|o| {
                    let b = o.bounds();
                    !(b[2] < c[0] - h || b[0] > c[0] + h || b[3] < c[1] - h || b[1] > c[1] + h)
                })
                .cloned()
                .collect();
            draw_obstacles(&mut chart, &near)?;
            let line = |pts: &[Point], from: Option<Point>| -> Vec<(f64, f64)> {
                from.into_iter()
                    .chain(pts.iter().copied())
                    .filter(|p| inside(p))
                    .map(|p| (p[0], p[1]))
                    .collect()
            };
            let last = panel.observed.last().copied();
            chart.draw_series(std::iter::once(PathElement::new(
                line(&panel.observed, None),
                BLACK.stroke_width(2),
            )))?;
            chart.draw_series(
                panel
                    .observed
                    .iter()
                    .filter(|p| inside(p))
                    .map(|p| Circle::new((p[0], p[1]), 2, BLACK.filled())),
            )?;
            chart.draw_series(std::iter::once(PathElement::new(
                line(&panel.truth, last),
                GROUND_TRUTH.stroke_width(2),
            )))?;
            for (_, color, pred) in &panel.predictions {
                chart.draw_series(std::iter::once(PathElement::new(
                    line(pred, last),
                    color.stroke_width(2),
                )))?;
                chart.draw_series(
                    pred.iter()
                        .filter(|p| inside(p))
                        .map(|p| Circle::new((p[0], p[1]), 2, color.filled())),
                )?;
            }
        }
        // One legend for all panels.
        let mut entries: Vec<(String, RGBColor)> = vec![
            ("observed (8 steps)".into(), BLACK),
            ("ground truth (12 steps)".into(), GROUND_TRUTH),
        ];
        if let Some(p) = self.panels.first() {
            entries.extend(p.predictions.iter().map(|(l, c, _)| (l.clone(), *c)));
        }
        entries.push(("other pedestrians".into(), RGBColor(170, 170, 170)));
        let mut x = 20;
        for (label, color) in entries {
            legend.draw(&PathElement::new(
                vec![(x, 20), (x + 24, 20)],
                color.stroke_width(3),
            ))?;
            legend.draw(&Text::new(label.clone(), (x + 30, 13), font(13)))?;
            x += 40 + 8 * label.len() as i32;
        }
        Ok(())
    }
}
