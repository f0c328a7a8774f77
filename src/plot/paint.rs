//! What the drawing code shares: errors, colours, text styles, axis ranges and ticks.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::Rgb;
use super::font::FAMILY;
use super::PlotError;

pub type Area<DB> = DrawingArea<DB, Shift>;

/// Room for the y axis's tick labels and description, px.
pub const Y_LABELS_PX: u32 = 78;

pub fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

pub fn colour(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

pub fn text_style(size: u32, c: Rgb) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&colour(c))
}

/// `lo..hi` with a margin; a flat or empty extent gets a unit's room.
pub fn padded(e: Option<(f64, f64)>) -> (f64, f64) {
    match e {
        Some((lo, hi)) if hi > lo => {
            let m = (hi - lo) * 0.06;
            (lo - m, hi + m)
        }
        Some((v, _)) => {
            let m = if v == 0.0 { 1.0 } else { v.abs() * 0.1 };
            (v - m, v + m)
        }
        None => (0.0, 1.0),
    }
}

/// Ticks as a person writes them: few digits, no trailing zeros.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    let s = if a == 0.0 {
        "0".to_string()
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    };
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
