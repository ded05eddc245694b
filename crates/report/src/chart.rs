//! Figures of line charts stacked vertically, drawn alike into PNG (the
//! bitmap backend, glyphs from the embedded font) and SVG.

use crate::error::{ReportError, Result};
use crate::font;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One line of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (non-finite values are left out).
    pub y: Vec<f64>,
    /// Draw a marker at every point as well (for short series).
    pub markers: bool,
}

/// A vertical marker line with a label.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// Where (abscissa).
    pub x: f64,
    /// Its legend entry.
    pub label: String,
    /// Colour index (the palette's; a series' index to match its colour).
    pub color: usize,
}

/// One chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Abscissa label, with units.
    pub x_label: String,
    /// Ordinate label, with units.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Vertical markers.
    pub marks: Vec<Mark>,
}

/// A figure: a title and panels from top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title across the top.
    pub title: String,
    /// Panels, top first.
    pub panels: Vec<Panel>,
    /// Size in pixels (SVG user units alike).
    pub size: (u32, u32),
}

/// Colours of the lines, in order (Tableau 10: distinct in print and for
/// the common colour-vision deficiencies).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Points kept per series: longer series keep each bucket's extremes, so
/// the envelope of a noisy signal survives and the SVG stays small.
const MAX_POINTS: usize = 4000;

/// The finite points of a series, thinned to [`MAX_POINTS`].
fn points(s: &Series) -> Vec<(f64, f64)> {
    let p: Vec<(f64, f64)> =
        s.x.iter()
            .zip(&s.y)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(&x, &y)| (x, y))
            .collect();
    if p.len() <= MAX_POINTS {
        return p;
    }
    let buckets = MAX_POINTS / 2;
    let per = p.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(MAX_POINTS);
    for b in p.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, q) in b.iter().enumerate() {
            if q.1 < b[lo].1 {
                lo = i;
            }
            if q.1 > b[hi].1 {
                hi = i;
            }
        }
        let (a, c) = (lo.min(hi), lo.max(hi));
        out.push(b[a]);
        if c != a {
            out.push(b[c]);
        }
    }
    out
}

/// A range holding `v`, padded by 5 % (a unit range about a constant).
fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn draw_err<E: std::error::Error + Send + Sync>(
    path: &Path,
    e: DrawingAreaErrorKind<E>,
) -> ReportError {
    ReportError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Draw `panel` into `area`.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let pts: Vec<Vec<(f64, f64)>> = panel.series.iter().map(points).collect();
    let xs = pts
        .iter()
        .flatten()
        .map(|p| p.0)
        .chain(panel.marks.iter().map(|m| m.x));
    let (x0, x1) = range(xs);
    let (y0, y1) = range(pts.iter().flatten().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(52)
        .y_label_area_size(96)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((font::FAMILY, 18))
        .axis_desc_style((font::FAMILY, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (i, (s, p)) in panel.series.iter().zip(&pts).enumerate() {
        let c = color(i);
        chart
            .draw_series(LineSeries::new(p.iter().copied(), c.stroke_width(2)))?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
        if s.markers {
            chart.draw_series(p.iter().map(|&q| Circle::new(q, 4, c.filled())))?;
        }
    }
    for m in &panel.marks {
        let c = color(m.color);
        chart
            .draw_series(LineSeries::new(
                [(m.x, y0), (m.x, y1)],
                c.mix(0.6).stroke_width(1),
            ))?
            .label(m.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x + 12, y - 8), (x + 12, y + 8)], c.stroke_width(2))
            });
    }
    if panel.series.len() + panel.marks.len() > 0 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((font::FAMILY, 18))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let root = root.titled(fig.title.as_str(), (font::FAMILY, 24))?;
    let n = fig.panels.len().max(1);
    for (area, panel) in root.split_evenly((n, 1)).iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    root.present()?;
    Ok(())
}

/// Write `fig` as `<stem>.png` and `<stem>.svg`; returns the two paths.
pub fn write_figure(fig: &Figure, stem: &Path) -> Result<[PathBuf; 2]> {
    font::register()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
            path: dir.display().to_string(),
            source,
        })?;
    }
    draw_figure(BitMapBackend::new(&png, fig.size).into_drawing_area(), fig)
        .map_err(|e| draw_err(&png, e))?;
    draw_figure(SVGBackend::new(&svg, fig.size).into_drawing_area(), fig)
        .map_err(|e| draw_err(&svg, e))?;
    Ok([png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_series_keep_their_extremes() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let y: Vec<f64> = (0..n)
            .map(|i| {
                if i == 54_321 {
                    9.0
                } else {
                    (i as f64 * 0.01).sin()
                }
            })
            .collect();
        let p = points(&Series {
            name: String::new(),
            x,
            y,
            markers: false,
        });
        assert!(p.len() <= MAX_POINTS);
        assert!(p.contains(&(54_321.0, 9.0)));
        assert!(p.windows(2).all(|w| w[1].0 > w[0].0));
    }

    #[test]
    fn ranges_pad_and_survive_constants() {
        assert_eq!(range([1.0, 3.0].into_iter()), (0.9, 3.1));
        let (a, b) = range([0.0, 0.0].into_iter());
        assert!(a < 0.0 && b > 0.0);
        assert_eq!(range([f64::NAN].into_iter()), (0.0, 1.0));
    }
}
