//! The embedded font: DejaVu Sans (the `dejavu` crate's copy), registered
//! with plotters' ab_glyph text renderer, so that no system font, font
//! configuration or font library is needed to draw text.

use crate::error::{ReportError, Result};
use plotters::style::FontStyle;
use std::sync::OnceLock;

/// The family every text of the figures is set in.
pub const FAMILY: &str = "sans-serif";

/// Register the font once per process.
pub fn register() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(ReportError::Font)
    }
}
