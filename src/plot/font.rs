//! The one font of the figures, in the binary: DejaVu Sans (assets/fonts, with its
//! license), registered with plotters' ab_glyph text so that a PNG draws its text with no
//! system font and no fontconfig. SVG text names the same family for the viewer.

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

use super::PlotError;

/// The family every text of a figure asks for.
pub const FAMILY: &str = "sans-serif";

static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the font (once per process; later calls return the first outcome).
pub fn register() -> Result<(), PlotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Draw("the embedded font does not load".into()))
    }
}

/// The font itself, for the PNG's text (`glyphs`).
pub fn face() -> Result<ab_glyph::FontRef<'static>, PlotError> {
    ab_glyph::FontRef::try_from_slice(DEJAVU_SANS)
        .map_err(|_| PlotError::Draw("the embedded font does not load".into()))
}
