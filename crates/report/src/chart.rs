//! Figures of line charts stacked vertically, drawn alike into PNG (the
//! bitmap backend, glyphs from the embedded font) and SVG.

use crate::error::{ReportError, Result};
use crate::font;
use plotters::coord::ranged1d::ValueFormatter;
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
    /// Join the points by a line (`false`: markers only, a scatter).
    pub line: bool,
    /// A text beside each point's marker (empty: none), by point.
    pub labels: Vec<String>,
}

impl Series {
    /// A line through `x`, `y`.
    pub fn line(name: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            markers: false,
            line: true,
            labels: Vec::new(),
        }
    }

    /// The same with a marker at every point.
    pub fn with_markers(mut self) -> Series {
        self.markers = true;
        self
    }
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
    /// Logarithmic abscissa (points at `x <= 0` are left out).
    pub log_x: bool,
    /// Logarithmic ordinate (points at `y <= 0` are left out).
    pub log_y: bool,
    /// Room above the data for the legend, as a fraction of the
    /// ordinate's span (of its decades on a log axis); 0: none.
    pub legend_room: f64,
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
#[cfg(test)]
fn points(s: &Series) -> Vec<(f64, f64)> {
    points_on(s, false, false)
}

/// The finite points of a series drawable on the axes (positive along a
/// logarithmic one), thinned to [`MAX_POINTS`].
fn points_on(s: &Series, log_x: bool, log_y: bool) -> Vec<(f64, f64)> {
    let p: Vec<(f64, f64)> =
        s.x.iter()
            .zip(&s.y)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .filter(|(&x, &y)| (!log_x || x > 0.0) && (!log_y || y > 0.0))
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

/// A logarithmic range holding the positive values of `v`, padded by 5 %
/// of its decades (half a decade about a constant).
fn log_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = range(v.filter(|x| *x > 0.0).map(f64::log10));
    if (lo, hi) == (0.0, 1.0) {
        // Nothing positive: one decade.
        return (1.0, 10.0);
    }
    (10f64.powf(lo), 10f64.powf(hi))
}

/// Ticks of a log axis over `[lo, hi]`: labelled ones at 1, 1.2, 1.5 and
/// 2 to 9 times the powers of ten within 0.6 decades, at 1, 2, 3, 5, 7 times them
/// within a decade or so, 1, 2, 5 within three,
/// the powers alone beyond; unlabelled grid lines at 1 to 9 times them.
/// (plotters' own log ticks start at the first power of ten of the range,
/// leaving a range within a decade unlabelled.)
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let decades = (hi / lo).log10();
    let labelled: &[f64] = if decades <= 0.6 {
        &[1.0, 1.2, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    } else if decades <= 1.2 {
        &[1.0, 2.0, 3.0, 5.0, 7.0]
    } else if decades <= 3.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    let inside = |v: f64| v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12);
    for k in lo.log10().floor() as i32..=hi.log10().ceil() as i32 {
        let p = 10f64.powi(k);
        light.extend((1..10).map(|m| m as f64 * p).filter(|&v| inside(v)));
        bold.extend(labelled.iter().map(|m| m * p).filter(|&v| inside(v)));
    }
    (bold, light)
}

/// `v` with `digits` decimals, trailing zeros (and a bare point) trimmed.
fn plain(v: f64, digits: usize) -> String {
    let t = format!("{v:.digits$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// A tick label: three significant figures, plain where that reads well.
fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        plain(v, (2 - a.log10().floor() as i32).max(0) as usize)
    } else {
        format!("{v:.2e}")
    }
}

/// A tick label on a linear axis spanning `[a, b]`: one notation for the
/// whole axis, so that its labels read alike (not `0.001` beside
/// `8.00e-4`). Plain where the axis's largest magnitude is in
/// `[1e-3, 1e5)`, with one decimal more than the tick step needs (trailing
/// zeros trimmed); else scientific with two decimals.
fn axis_tick(v: f64, (a, b): (f64, f64)) -> String {
    let m = a.abs().max(b.abs());
    let step = (b - a).abs() / 10.0;
    if v == 0.0 || !(m.is_finite() && step > 0.0) {
        return tick(v);
    }
    if (1e-3..1e5).contains(&m) {
        plain(v, (1.0 - step.log10().floor()).clamp(0.0, 9.0) as usize)
    } else {
        format!("{v:.2e}")
    }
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
    let pts: Vec<Vec<(f64, f64)>> = panel
        .series
        .iter()
        .map(|s| points_on(s, panel.log_x, panel.log_y))
        .collect();
    let xs = pts
        .iter()
        .flatten()
        .map(|p| p.0)
        .chain(panel.marks.iter().map(|m| m.x));
    let (x0, x1) = if panel.log_x {
        log_range(xs)
    } else {
        range(xs)
    };
    let ys = pts.iter().flatten().map(|p| p.1);
    let (y0, y1) = if panel.log_y {
        log_range(ys)
    } else {
        range(ys)
    };
    // Room for the legend above the data, and for the labels of labelled
    // points on the right.
    let grow = |a: f64, b: f64, f: f64, log: bool| {
        if log {
            b * (b / a).powf(f)
        } else {
            b + f * (b - a)
        }
    };
    let y1 = grow(y0, y1, panel.legend_room, panel.log_y);
    let x1 = if panel.series.iter().any(|s| !s.labels.is_empty()) {
        grow(x0, x1, 0.12, panel.log_x)
    } else {
        x1
    };
    let mut b = ChartBuilder::on(area);
    b.margin(12).x_label_area_size(52).y_label_area_size(96);
    let y = (y0, y1);
    let log = |a: f64, b: f64| {
        let (bold, light) = log_ticks(a, b);
        (a..b)
            .log_scale()
            .with_key_points(bold)
            .with_light_points(light)
    };
    match (panel.log_x, panel.log_y) {
        (false, false) => fill(
            b.build_cartesian_2d(x0..x1, y0..y1)?,
            panel,
            &pts,
            (x0, x1),
            y,
        ),
        (true, false) => fill(
            b.build_cartesian_2d(log(x0, x1), y0..y1)?,
            panel,
            &pts,
            (x0, x1),
            y,
        ),
        (false, true) => fill(
            b.build_cartesian_2d(x0..x1, log(y0, y1))?,
            panel,
            &pts,
            (x0, x1),
            y,
        ),
        (true, true) => fill(
            b.build_cartesian_2d(log(x0, x1), log(y0, y1))?,
            panel,
            &pts,
            (x0, x1),
            y,
        ),
    }
}

/// Draw the mesh, the series (`pts`, those of `panel.series` on the axes)
/// and the marks of `panel` into `chart`, whose abscissae span `x` and
/// ordinates `y`.
fn fill<'a, DB: DrawingBackend + 'a, X, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<X, Y>>,
    panel: &Panel,
    pts: &[Vec<(f64, f64)>],
    x: (f64, f64),
    (y0, y1): (f64, f64),
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&|v| {
            if panel.log_x {
                tick(*v)
            } else {
                axis_tick(*v, x)
            }
        })
        .y_label_formatter(&|v| {
            if panel.log_y {
                tick(*v)
            } else {
                axis_tick(*v, (y0, y1))
            }
        })
        .label_style((font::FAMILY, 18))
        .axis_desc_style((font::FAMILY, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (i, (s, p)) in panel.series.iter().zip(pts).enumerate() {
        let c = color(i);
        let anno = if s.line {
            chart.draw_series(LineSeries::new(p.iter().copied(), c.stroke_width(2)))?
        } else {
            chart.draw_series(p.iter().map(|&q| Circle::new(q, 6, c.filled())))?
        };
        let anno = anno.label(s.name.as_str());
        if s.line {
            anno.legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
            });
        } else {
            anno.legend(move |(x, y)| Circle::new((x + 12, y), 6, c.filled()));
        }
        if s.markers && s.line {
            chart.draw_series(p.iter().map(|&q| Circle::new(q, 4, c.filled())))?;
        }
        if !s.labels.is_empty() {
            // The labels of the points kept (a labelled series is short
            // and fully on the axes, or its labels are left out).
            let all = s.x.len() == p.len();
            chart.draw_series(p.iter().zip(&s.labels).filter(|_| all).map(|(&q, l)| {
                EmptyElement::at(q) + Text::new(l.clone(), (9, -20), (font::FAMILY, 16).into_font())
            }))?;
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
        let p = points(&Series::line("", x, y));
        assert!(p.len() <= MAX_POINTS);
        assert!(p.contains(&(54_321.0, 9.0)));
        assert!(p.windows(2).all(|w| w[1].0 > w[0].0));
    }

    #[test]
    fn an_axis_labels_its_ticks_in_one_notation() {
        // The moment panel of a sphere's run: 1e-3 at the top, 2e-4 steps.
        let span = (-3.5e-4, 1.15e-3);
        let labels: Vec<String> = [-2e-4, 0.0, 4e-4, 1e-3]
            .iter()
            .map(|&v| axis_tick(v, span))
            .collect();
        assert_eq!(labels, ["-0.0002", "0", "0.0004", "0.001"]);
        // Below 1e-3 everywhere: scientific throughout.
        assert_eq!(axis_tick(2.5e-5, (0.0, 5e-5)), "2.50e-5");
        assert_eq!(axis_tick(1.0e-5, (0.0, 5e-5)), "1.00e-5");
        // Ordinary axes as before.
        assert_eq!(axis_tick(0.25, (0.0, 1.0)), "0.25");
        assert_eq!(axis_tick(420.0, (0.0, 800.0)), "420");
    }

    #[test]
    fn ranges_pad_and_survive_constants() {
        assert_eq!(range([1.0, 3.0].into_iter()), (0.9, 3.1));
        let (a, b) = range([0.0, 0.0].into_iter());
        assert!(a < 0.0 && b > 0.0);
        assert_eq!(range([f64::NAN].into_iter()), (0.0, 1.0));
        // Log ranges start at a power of ten (ticked from there on) and
        // leave out what a log axis cannot show.
        let (a, b) = log_range([0.0014, -1.0, 0.0, 0.031].into_iter());
        let pad = 0.05 * (0.031f64 / 0.0014).log10();
        assert!((a.log10() - (0.0014f64.log10() - pad)).abs() < 1e-12, "{a}");
        assert!((b.log10() - (0.031f64.log10() + pad)).abs() < 1e-12, "{b}");
        assert_eq!(log_range([0.0].into_iter()), (1.0, 10.0));
        let (bold, light) = log_ticks(0.0075, 0.018);
        // (0.38 decades: the light ticks and 1.2, 1.5 labelled.)
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15)
        };
        assert!(
            close(&bold, &[0.008, 0.009, 0.01, 0.012, 0.015]),
            "{bold:?}"
        );
        assert!(close(&light, &[0.008, 0.009, 0.01]), "{light:?}");
        let (bold, _) = log_ticks(0.0013, 0.035);
        assert!(close(&bold, &[0.002, 0.005, 0.01, 0.02]), "{bold:?}");
        assert_eq!(tick(0.0020000001), "0.002");
        assert_eq!(tick(12.5), "12.5");
        assert_eq!(tick(2.5e-6), "2.50e-6");
    }
}
