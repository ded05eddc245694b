//! Plots of slosh runs and sweeps, as PNG and SVG (docs/report.md).
//!
//! Drawn with plotters: the bitmap backend for PNG, the SVG backend for
//! SVG, text set in DejaVu Sans embedded in the binary and rendered by
//! ab_glyph (`font`), so no system font, fontconfig or font library is
//! needed. `chart` draws figures of stacked line charts; `run` the plots
//! of a run folder ([`run_report`]); `response` a sweep's response curve
//! ([`response_curve`]).

pub mod chart;
pub mod error;
pub mod font;
pub mod response;
pub mod run;

pub use chart::{write_figure, Figure, Mark, Panel, Series};
pub use error::{ReportError, Result};
pub use response::{response_curve, ResponseLine};
pub use run::{run_report, PLOTS_DIR};
