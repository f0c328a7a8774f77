//! A `Figure` to SVG text (vector: plotters' SVG backend writes `<text>`) or to PNG bytes
//! (drawn by the bitmap backend with the embedded font), and to a file by its extension.

use std::path::Path;

use plotters::prelude::*;

use super::chart::{Figure, MAX_SIZE_PX, MIN_SIZE_PX};
use super::glyphs::Glyphs;
use super::{draw, font, paint, PlotError};

/// The formats `write` knows, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    /// `.svg` or `.png` (any case); `None` for anything else.
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "svg" => Some(Format::Svg),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
}

/// A size the renderer accepts.
pub fn check_size(w: u32, h: u32) -> Result<(), PlotError> {
    let ok = (MIN_SIZE_PX.0..=MAX_SIZE_PX.0).contains(&w) && (MIN_SIZE_PX.1..=MAX_SIZE_PX.1).contains(&h);
    if ok {
        Ok(())
    } else {
        Err(PlotError::Usage(format!(
            "size {w}x{h}: must be {}x{} to {}x{} px",
            MIN_SIZE_PX.0, MIN_SIZE_PX.1, MAX_SIZE_PX.0, MAX_SIZE_PX.1
        )))
    }
}

fn check(fig: &Figure) -> Result<(), PlotError> {
    check_size(fig.width_px, fig.height_px)?;
    let [a, b] = fig.x_range;
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(PlotError::Usage(format!("the time axis {a}..{b} is empty")));
    }
    if fig.panels.is_empty() {
        return Err(PlotError::Usage("nothing to plot: no panel has data".into()));
    }
    font::register()
}

pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    check(fig)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (fig.width_px, fig.height_px)).into_drawing_area();
        draw::figure(&root, fig)?;
        root.present().map_err(paint::err)?;
    }
    Ok(text)
}

/// RGB, 8 bits a channel.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    check(fig)?;
    let (w, h) = (fig.width_px, fig.height_px);
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let backend = Glyphs::new(BitMapBackend::with_buffer(&mut rgb, (w, h)), font::face()?);
        let root = backend.into_drawing_area();
        draw::figure(&root, fig)?;
        root.present().map_err(paint::err)?;
    }
    let mut out = Vec::new();
    let png_err = |e: png::EncodingError| PlotError::Draw(format!("cannot encode the PNG: {e}"));
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(png_err)?;
    writer.write_image_data(&rgb).map_err(png_err)?;
    writer.finish().map_err(png_err)?;
    Ok(out)
}

/// Renders by `path`'s extension and writes the file (whole, or not at all: a temporary
/// file beside it is renamed over it).
pub fn write(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let bytes = match Format::of(path) {
        Some(Format::Svg) => render_svg(fig)?.into_bytes(),
        Some(Format::Png) => render_png(fig)?,
        None => return Err(PlotError::Extension(path.to_path_buf())),
    };
    write_new(path, &bytes, true)
}

/// Writes `bytes` to `path`. With `replace`, through a temporary file beside it renamed
/// over it (a reader never sees half a figure); without, only under a name that is free
/// (`create_new`: an existing file is an `AlreadyExists` error and stays as it was).
pub fn write_new(path: &Path, bytes: &[u8], replace: bool) -> Result<(), PlotError> {
    use std::io::Write;
    let io = |cause: std::io::Error| PlotError::Io {
        path: path.to_path_buf(),
        cause,
    };
    if !replace {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(io)?;
        return f.write_all(bytes).and_then(|()| f.sync_all()).map_err(|e| {
            let _ = std::fs::remove_file(path);
            io(e)
        });
    }
    let name = path
        .file_name()
        .map_or_else(|| "plot".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// `--size 1200x800` → `(1200, 800)`, within the renderer's bounds.
pub fn parse_size(s: &str) -> Result<(u32, u32), PlotError> {
    let bad = || {
        PlotError::Usage(format!(
            "--size {s:?}: expected WxH in px, e.g. 1200x900 ({}x{} to {}x{})",
            MIN_SIZE_PX.0, MIN_SIZE_PX.1, MAX_SIZE_PX.0, MAX_SIZE_PX.1
        ))
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    check_size(w, h).map_err(|_| bad())?;
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_formats() {
        assert_eq!(parse_size("1200x900").ok(), Some((1200, 900)));
        assert_eq!(parse_size("320X240").ok(), Some((320, 240)));
        for bad in [
            "", "1200", "x9", "0x0", "100x100", "9000x900", "-5x300", "1e3x900",
        ] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
        assert_eq!(Format::of(Path::new("a/b.SVG")), Some(Format::Svg));
        assert_eq!(Format::of(Path::new("b.png")), Some(Format::Png));
        assert_eq!(Format::of(Path::new("b.pdf")), None);
        assert_eq!(Format::of(Path::new("svg")), None);
    }
}
