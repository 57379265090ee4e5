//! Figures, drawn with plotters: every figure is one [`Plot`] rendered twice, to SVG and to PNG,
//! from the same drawing code (so the two cannot disagree). Text uses the DejaVu Sans font
//! committed under `assets/fonts/` (registered with plotters' `ab_glyph` engine: no system font
//! library is needed, and the same bytes come out on every machine).
//!
//! - [`scene`]: a scene's obstacles and tracks (real or synthetic), and panels of selected
//!   windows with the ground truth and two models' predictions;
//! - [`bars`]: metrics per model, real beside synthetic;
//! - [`curves`]: training and validation curves;
//! - [`dots`]: one dot per draw of the crowd, per model, beside reference lines;
//! - [`hist`]: histograms of two distributions, one over the other.

pub mod bars;
pub mod curves;
pub mod dots;
pub mod hist;
pub mod scene;

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::ReportError;

/// The font of every figure.
const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static FONT_ONCE: Once = Once::new();

fn register_font() {
    FONT_ONCE.call_once(|| {
        // The bundled file is a valid TrueType font; a failure would only lose the text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The result type of drawing code on backend `DB`.
pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A figure's drawing code, run once per backend.
pub trait Plot {
    /// Pixel size `(width, height)`.
    fn size(&self) -> (u32, u32);
    /// Draws on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// A rendered figure: `<stem>.svg` and `<stem>.png` in the report's `figures/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FigureFile {
    /// File stem (`scene_synthetic`).
    pub stem: String,
    pub title: String,
    /// What the figure shows, for the report's text.
    pub caption: String,
}

impl FigureFile {
    pub fn png(&self) -> String {
        format!("{}.png", self.stem)
    }
    pub fn svg(&self) -> String {
        format!("{}.svg", self.stem)
    }
}

/// Renders `plot` to SVG text and PNG bytes.
pub fn render_bytes(plot: &impl Plot, stem: &str) -> Result<(String, Vec<u8>), ReportError> {
    register_font();
    let err = |what: &str, e: String| ReportError::Draw {
        figure: format!("{stem}.{what}"),
        message: e,
    };
    let (w, h) = plot.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err("svg", e.to_string()))?;
        plot.draw(&root).map_err(|e| err("svg", e.to_string()))?;
        root.present().map_err(|e| err("svg", e.to_string()))?;
    }
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err("png", e.to_string()))?;
        plot.draw(&root).map_err(|e| err("png", e.to_string()))?;
        root.present().map_err(|e| err("png", e.to_string()))?;
    }
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        &rgb,
        w,
        h,
        image::ColorType::Rgb8,
    )
    .map_err(|e| err("png", e.to_string()))?;
    Ok((svg, png))
}

/// Renders `plot` into `dir/<stem>.svg` and `dir/<stem>.png`.
pub fn render(plot: &impl Plot, dir: &Path, stem: &str) -> Result<(), ReportError> {
    let (svg, png) = render_bytes(plot, stem)?;
    std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, &e))?;
    for (ext, bytes) in [("svg", svg.as_bytes()), ("png", png.as_slice())] {
        let p = dir.join(format!("{stem}.{ext}"));
        std::fs::write(&p, bytes).map_err(|e| ReportError::io(&p, &e))?;
    }
    Ok(())
}

/// The colours of the models, always the same per model across figures.
pub fn model_color(model: &str) -> RGBColor {
    match model {
        "hh" => RGBColor(31, 119, 180),
        "hho" => RGBColor(214, 39, 40),
        "hh_cv" => RGBColor(174, 199, 232),
        "hho_cv" => RGBColor(255, 152, 150),
        "srnn" => RGBColor(148, 103, 189),
        "social_attention" => RGBColor(140, 86, 75),
        "cvm" => RGBColor(127, 127, 127),
        "linear" => RGBColor(188, 189, 34),
        _ => RGBColor(23, 190, 207),
    }
}

/// Real (dark) and synthetic (light) data.
pub const REAL: RGBColor = RGBColor(33, 33, 33);
pub const SYNTHETIC: RGBColor = RGBColor(255, 127, 14);
/// The ground truth in trajectory panels.
pub const GROUND_TRUTH: RGBColor = RGBColor(44, 160, 44);

/// A title font of `px` pixels.
pub fn font(px: u32) -> TextStyle<'static> {
    ("sans-serif", px).into_font().color(&BLACK)
}

/// What a legend entry shows.
#[derive(Debug, Clone, Copy)]
pub enum Swatch {
    Line(RGBColor),
    Dashed(RGBColor),
    Fill(RGBColor),
}

/// A legend box in the top-right corner of `area` (pixel coordinates). plotters' own series
/// labels draw no swatches with the `ab_glyph` font engine, so the figures draw their legends
/// here.
pub fn legend_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Swatch)],
) -> DrawResult<DB> {
    if entries.is_empty() {
        return Ok(());
    }
    let style = font(12);
    let text_w = entries
        .iter()
        .map(|(l, _)| area.estimate_text_size(l, &style).map(|(w, _)| w as i32))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .max()
        .unwrap_or(0);
    let (w, _) = area.dim_in_pixel();
    let row = 18;
    let bw = text_w + 44;
    let bh = row * entries.len() as i32 + 8;
    let x0 = w as i32 - bw - 8;
    let y0 = 8;
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + bw, y0 + bh)],
        WHITE.mix(0.9).filled(),
    ))?;
    area.draw(&Rectangle::new([(x0, y0), (x0 + bw, y0 + bh)], BLACK))?;
    for (i, (label, swatch)) in entries.iter().enumerate() {
        let y = y0 + 4 + row * i as i32 + row / 2;
        let (sx, ex) = (x0 + 8, x0 + 30);
        match *swatch {
            Swatch::Line(c) => {
                area.draw(&PathElement::new(vec![(sx, y), (ex, y)], c.stroke_width(2)))?
            }
            Swatch::Dashed(c) => {
                for k in 0..3 {
                    let a = sx + k * 8;
                    area.draw(&PathElement::new(
                        vec![(a, y), (a + 5, y)],
                        c.stroke_width(2),
                    ))?;
                }
            }
            Swatch::Fill(c) => {
                area.draw(&Rectangle::new(
                    [(sx, y - 5), (ex, y + 5)],
                    c.mix(0.6).filled(),
                ))?;
                area.draw(&Rectangle::new(
                    [(sx, y - 5), (ex, y + 5)],
                    c.stroke_width(1),
                ))?;
            }
        }
        area.draw(&Text::new(
            label.clone(),
            (ex + 6, y),
            style.pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))?;
    }
    Ok(())
}
