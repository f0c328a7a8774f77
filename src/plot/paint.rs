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

/// Ticks as a person writes them: as many decimals as ticks `span` apart need (about
/// a fifth of the axis, plus one for steps of 2.5), trailing zeros trimmed.
pub fn tick_in(v: f64, span: f64) -> String {
    let a = v.abs();
    // A tick at 0 that the axis's arithmetic left at 1e-17 is 0.
    if span.is_finite() && a < span.abs() * 1e-9 {
        return "0".into();
    }
    if a != 0.0 && !(1e-4..1e7).contains(&a) {
        return format!("{v:.2e}");
    }
    let step = span / 5.0;
    let decimals = if step.is_finite() && step > 0.0 {
        ((-step.log10()).ceil().max(0.0) as usize + 1).min(8)
    } else {
        4
    };
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// A single value (a colour bar's end, a band's percentage): four significant digits.
pub fn tick(v: f64) -> String {
    tick_in(v, v.abs().max(1e-12) * 5e-3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks() {
        assert_eq!(tick_in(1999.2, 1.2), "1999.2");
        assert_eq!(tick_in(1999.25, 1.2), "1999.25");
        assert_eq!(tick_in(-0.255, 0.03), "-0.255");
        assert_eq!(tick_in(20.0, 30.0), "20");
        assert_eq!(tick_in(2.5, 30.0), "2.5");
        assert_eq!(tick_in(-0.0, 1.0), "0");
        assert_eq!(tick_in(-5.551115123125783e-17, 0.8), "0");
        assert_eq!(tick_in(2e-5, 1e-4), "2.00e-5");
        assert_eq!(tick(5.0), "5");
        assert_eq!(tick(0.6000000000000001), "0.6");
        assert_eq!(tick(9.2874), "9.2874");
    }
}
