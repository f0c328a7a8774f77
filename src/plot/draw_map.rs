//! A map panel: cells coloured by value (white at 0 through yellow and red to dark red
//! at the map's maximum) on axes of their own, at one scale in x and y, with the planned
//! path over them and a colour bar in the legend's column.

use plotters::prelude::*;

use super::chart::{Map, Panel, Rgb};
use super::paint::{colour, err, padded, text_style, tick_in, Area, Y_LABELS_PX};
use super::PlotError;

const STOPS: [(f64, Rgb); 4] = [
    (0.0, Rgb(255, 255, 255)),
    (0.35, Rgb(255, 224, 110)),
    (0.7, Rgb(230, 85, 35)),
    (1.0, Rgb(115, 0, 10)),
];

/// The colour of `v` on a scale from 0 to `max` (clamped; NaN as 0).
pub fn scale(v: f64, max: f64) -> Rgb {
    let f = if max > 0.0 && v.is_finite() {
        (v / max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    for w in STOPS.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if f <= b {
            let t = (f - a) / (b - a);
            let mix = |p: u8, q: u8| (f64::from(p) + t * (f64::from(q) - f64::from(p))).round() as u8;
            return Rgb(mix(ca.0, cb.0), mix(ca.1, cb.1), mix(ca.2, cb.2));
        }
    }
    STOPS[STOPS.len() - 1].1
}

pub(super) fn map_panel<DB: DrawingBackend>(
    plot: &Area<DB>,
    side: &Area<DB>,
    p: &Panel,
    m: &Map,
) -> Result<(), PlotError> {
    let (x0, x1) = padded(Some((m.x_range[0], m.x_range[1])));
    let (y0, y1) = padded(Some((m.y_range[0], m.y_range[1])));
    // One scale in x and y: the plot narrows to the map's aspect.
    let (w, h) = plot.dim_in_pixel();
    let inner_h = f64::from(h.saturating_sub(70).max(20));
    let want = inner_h * (x1 - x0) / (y1 - y0) + f64::from(Y_LABELS_PX) + 20.0;
    let width = (want.round() as u32).clamp(Y_LABELS_PX + 60, w.max(Y_LABELS_PX + 60));
    let (plot, _) = plot.split_horizontally(width.min(w));
    let mut chart = ChartBuilder::on(&plot)
        .margin_top(2)
        .margin_right(10)
        .margin_left(4)
        .caption(&p.title, text_style(13, Rgb(30, 30, 30)))
        .x_label_area_size(48)
        .y_label_area_size(Y_LABELS_PX)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let fmt_x = |v: &f64| tick_in(*v, x1 - x0);
    let fmt_y = |v: &f64| tick_in(*v, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(m.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_labels(6)
        .y_labels(5)
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .label_style(text_style(11, Rgb(30, 30, 30)))
        .axis_desc_style(text_style(12, Rgb(30, 30, 30)))
        .bold_line_style(RGBColor(225, 225, 225).stroke_width(1))
        .max_light_lines(1)
        .light_line_style(RGBColor(245, 245, 245).stroke_width(1))
        .draw()
        .map_err(err)?;
    let cells = m.cells.iter().filter(|c| c.value.is_finite()).map(|c| {
        Rectangle::new(
            [(c.x[0], c.y[0]), (c.x[1], c.y[1])],
            colour(scale(c.value, m.value_max)).filled(),
        )
    });
    chart.draw_series(cells).map_err(err)?;
    // The path's strokes, NaN between them.
    for run in m.path.split(|(x, y)| !(x.is_finite() && y.is_finite())) {
        if run.len() > 1 {
            chart
                .draw_series(LineSeries::new(
                    run.iter().copied(),
                    RGBColor(40, 40, 120).stroke_width(1),
                ))
                .map_err(err)?;
        }
    }
    colour_bar(side, m)
}

/// A vertical bar of the scale with its ends' values and the value's label.
fn colour_bar<DB: DrawingBackend>(side: &Area<DB>, m: &Map) -> Result<(), PlotError> {
    let (_, h) = side.dim_in_pixel();
    let (top, bottom) = (40, (h as i32 - 50).max(60));
    let steps = 40;
    for k in 0..steps {
        let a = top + (bottom - top) * k / steps;
        let b = top + (bottom - top) * (k + 1) / steps;
        let v = m.value_max * f64::from(steps - k) / f64::from(steps);
        side.draw(&Rectangle::new(
            [(8, a), (24, b)],
            colour(scale(v, m.value_max)).filled(),
        ))
        .map_err(err)?;
    }
    side.draw(&Rectangle::new(
        [(8, top), (24, bottom)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(err)?;
    let ink = Rgb(30, 30, 30);
    side.draw(&Text::new(
        m.value_label.clone(),
        (4, top - 18),
        text_style(11, ink),
    ))
    .map_err(err)?;
    side.draw(&Text::new(
        tick_in(m.value_max, m.value_max),
        (28, top - 5),
        text_style(11, ink),
    ))
    .map_err(err)?;
    side.draw(&Text::new("0", (28, bottom - 6), text_style(11, ink)))
        .map_err(err)?;
    Ok(())
}
