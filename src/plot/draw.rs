//! Drawing a `Figure` on a plotters backend (SVG or bitmap): the header (title, date
//! line, the shades' key), then the panels top to bottom, each with its legend on the
//! right, outside the data. Time panels share the figure's x range; the bottom one
//! carries the x axis's label; event labels go on the top one.

use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::chart::{Dash, Data, Figure, Panel, Rgb, Series};
use super::draw_map::map_panel;
use super::paint::{colour, err, padded, text_style, tick_in, Area, Y_LABELS_PX};
use super::PlotError;

type Chart<'a, 'b, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Header height, px.
const HEADER_PX: u32 = 50;
const LEGEND_LINE_PX: i32 = 15;
/// A map panel's height against a time panel's.
const MAP_WEIGHT: f64 = 1.6;

const INK: Rgb = Rgb(30, 30, 30);
const GREY: Rgb = Rgb(110, 110, 110);

pub fn figure<DB: DrawingBackend>(root: &Area<DB>, fig: &Figure) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(err)?;
    let (head, body) = root.split_vertically(HEADER_PX);
    header(&head, fig)?;
    let legend_w = legend_width(root, fig)?;
    let (w, h) = body.dim_in_pixel();
    let weights: Vec<f64> = fig
        .panels
        .iter()
        .map(|p| if p.map.is_some() { MAP_WEIGHT } else { 1.0 })
        .collect();
    let total: f64 = weights.iter().sum();
    let mut breaks = Vec::new();
    let mut acc = 0.0;
    for wt in weights.iter().take(weights.len().saturating_sub(1)) {
        acc += wt;
        breaks.push((f64::from(h) * acc / total).round() as i32);
    }
    let rows = body.split_by_breakpoints::<i32, i32, _, _>([], breaks);
    let last_time = fig.panels.iter().rposition(|p| p.map.is_none());
    let first_time = fig.panels.iter().position(|p| p.map.is_none());
    for (k, (p, row)) in fig.panels.iter().zip(&rows).enumerate() {
        let (plot, side) = row.split_horizontally(w.saturating_sub(legend_w));
        match &p.map {
            Some(m) => map_panel(&plot, &side, p, m)?,
            None => time_panel(
                root,
                &plot,
                &side,
                fig,
                p,
                Some(k) == last_time,
                Some(k) == first_time,
            )?,
        }
    }
    Ok(())
}

fn header<DB: DrawingBackend>(head: &Area<DB>, fig: &Figure) -> Result<(), PlotError> {
    head.draw(&Text::new(fig.title.clone(), (12, 6), text_style(17, INK)))
        .map_err(err)?;
    if !fig.subtitle.is_empty() {
        head.draw(&Text::new(fig.subtitle.clone(), (12, 29), text_style(12, GREY)))
            .map_err(err)?;
    }
    // The shades' key, right-aligned on the date line.
    let key = fig.shade_key();
    if key.is_empty() {
        return Ok(());
    }
    let style = text_style(12, GREY);
    let mut widths = Vec::new();
    for (label, _) in &key {
        widths.push(head.estimate_text_size(label, &style).map_err(err)?.0 as i32);
    }
    let total: i32 = widths.iter().map(|w| w + 26).sum();
    let (w, _) = head.dim_in_pixel();
    let mut x = w as i32 - total - 12;
    if !fig.shade_title.is_empty() {
        let tw = head.estimate_text_size(&fig.shade_title, &style).map_err(err)?.0 as i32;
        head.draw(&Text::new(
            fig.shade_title.clone(),
            (x - tw - 8, 29),
            style.clone(),
        ))
        .map_err(err)?;
    }
    for ((label, c), tw) in key.iter().zip(widths) {
        head.draw(&Rectangle::new([(x, 29), (x + 14, 41)], colour(*c).filled()))
            .map_err(err)?;
        head.draw(&Rectangle::new(
            [(x, 29), (x + 14, 41)],
            colour(GREY).stroke_width(1),
        ))
        .map_err(err)?;
        head.draw(&Text::new(label.clone(), (x + 18, 29), style.clone()))
            .map_err(err)?;
        x += tw + 26;
    }
    Ok(())
}

/// The legends' column: the longest label's width and a swatch, at most a third of the
/// figure.
fn legend_width<DB: DrawingBackend>(root: &Area<DB>, fig: &Figure) -> Result<u32, PlotError> {
    let style = text_style(11, INK);
    let mut widest = 60;
    for s in fig.panels.iter().flat_map(|p| &p.series) {
        widest = widest.max(root.estimate_text_size(&s.label, &style).map_err(err)?.0);
    }
    Ok((widest + 44).min(fig.width_px / 3))
}

fn time_panel<DB: DrawingBackend>(
    root: &Area<DB>,
    plot: &Area<DB>,
    side: &Area<DB>,
    fig: &Figure,
    p: &Panel,
    bottom: bool,
    top: bool,
) -> Result<(), PlotError> {
    let [x0, x1] = fig.x_range;
    let (y0, y1) = p.y_range.unwrap_or_else(|| padded(p.y_extent()));
    let mut chart = ChartBuilder::on(plot)
        .margin_top(2)
        .margin_right(10)
        .margin_left(4)
        .caption(&p.title, text_style(13, INK))
        .x_label_area_size(if bottom { 46 } else { 22 })
        .y_label_area_size(Y_LABELS_PX)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let shades = p.shades.iter().filter_map(|s| {
        let (a, b) = (s.x0.max(x0), s.x1.min(x1));
        (a < b).then(|| Rectangle::new([(a, y0), (b, y1)], colour(s.colour).filled()))
    });
    chart.draw_series(shades).map_err(err)?;
    let fmt_x = |v: &f64| tick_in(*v, x1 - x0);
    let fmt_y = |v: &f64| tick_in(*v, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(if bottom { fig.x_label.as_str() } else { "" })
        .y_desc(p.y_label.as_str())
        .x_labels(10)
        .y_labels(5)
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .label_style(text_style(11, INK))
        .axis_desc_style(text_style(12, INK))
        .bold_line_style(RGBColor(200, 200, 200).mix(0.6).stroke_width(1))
        .max_light_lines(1)
        .light_line_style(RGBColor(230, 230, 230).mix(0.5).stroke_width(1))
        .draw()
        .map_err(err)?;
    for s in &p.series {
        series(&mut chart, s)?;
    }
    markers(root, &mut chart, p, (x0, x1), (y0, y1), top)?;
    legend(side, &p.series)
}

/// Runs of consecutive points that `ok` accepts.
fn runs<T>(pts: &[T], ok: impl Fn(&T) -> bool) -> impl Iterator<Item = &[T]> {
    pts.split(move |p| !ok(p)).filter(|r| !r.is_empty())
}

fn series<DB: DrawingBackend>(chart: &mut Chart<'_, '_, DB>, s: &Series) -> Result<(), PlotError> {
    let c = colour(s.style.colour);
    match &s.data {
        Data::Band(pts) => {
            for run in runs(pts, |(x, a, b)| x.is_finite() && a.is_finite() && b.is_finite()) {
                let outline: Vec<(f64, f64)> = run
                    .iter()
                    .map(|&(x, _, hi)| (x, hi))
                    .chain(run.iter().rev().map(|&(x, lo, _)| (x, lo)))
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(outline, c.mix(0.22).filled())))
                    .map_err(err)?;
            }
        }
        Data::Line(pts) => {
            let style = c.stroke_width(s.style.width);
            for run in runs(pts, |(x, y)| x.is_finite() && y.is_finite()) {
                let pts = run.iter().copied();
                match s.style.dash {
                    Dash::Solid => chart.draw_series(LineSeries::new(pts, style)),
                    Dash::Dashed => chart.draw_series(DashedLineSeries::new(pts, 7, 4, style)),
                    Dash::Dotted => chart.draw_series(DashedLineSeries::new(pts, 2, 3, style)),
                }
                .map_err(err)?;
            }
        }
    }
    Ok(())
}

fn markers<DB: DrawingBackend>(
    root: &Area<DB>,
    chart: &mut Chart<'_, '_, DB>,
    p: &Panel,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    top: bool,
) -> Result<(), PlotError> {
    // Labels on the top panel, in up to three rows; one that fits in none is left out
    // (its line is still drawn).
    let mut row_end = [i32::MIN; 3];
    for m in p.markers.iter().filter(|m| m.x >= x0 && m.x <= x1) {
        let c = colour(m.colour);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(m.x, y0), (m.x, y1)],
                c.stroke_width(1),
            )))
            .map_err(err)?;
        if !top || m.label.is_empty() {
            continue;
        }
        let style = text_style(10, m.colour);
        let (tw, th) = root.estimate_text_size(&m.label, &style).map_err(err)?;
        let (px, py) = chart.backend_coord(&(m.x, y1));
        let right = chart.plotting_area().get_pixel_range().0.end;
        let x = (px + 3).min(right - tw as i32 - 2);
        if let Some(row) = row_end.iter().position(|end| x > *end + 4) {
            row_end[row] = x + tw as i32;
            let y = py + 2 + row as i32 * (th as i32 + 2);
            root.draw(&Text::new(m.label.clone(), (x, y), style))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// Swatch and label of each series, top down, in the panel's right column.
pub(super) fn legend<DB: DrawingBackend>(side: &Area<DB>, series: &[Series]) -> Result<(), PlotError> {
    let (_, h) = side.dim_in_pixel();
    let style = text_style(11, INK);
    let mut y = 24;
    for s in series.iter().filter(|s| !s.label.is_empty()) {
        if y + LEGEND_LINE_PX > h as i32 {
            side.draw(&Text::new("…", (4, y), style.clone())).map_err(err)?;
            break;
        }
        let c = colour(s.style.colour);
        let mid = y + 6;
        match (&s.data, s.style.dash) {
            (Data::Band(_), _) => {
                side.draw(&Rectangle::new([(4, y + 1), (28, y + 11)], c.mix(0.22).filled()))
            }
            (_, Dash::Solid) => side.draw(&PathElement::new(
                vec![(4, mid), (28, mid)],
                c.stroke_width(s.style.width),
            )),
            (_, Dash::Dashed) => side.draw(&DashedPathElement::new(
                vec![(4, mid), (28, mid)],
                7,
                4,
                c.stroke_width(s.style.width),
            )),
            (_, Dash::Dotted) => side.draw(&DashedPathElement::new(
                vec![(4, mid), (28, mid)],
                2,
                3,
                c.stroke_width(s.style.width),
            )),
        }
        .map_err(err)?;
        side.draw(&Text::new(s.label.clone(), (34, y), style.clone()))
            .map_err(err)?;
        y += LEGEND_LINE_PX;
    }
    Ok(())
}
