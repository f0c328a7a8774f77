//! The force chart: f_e, f_d, f̂_e and the tracking band, in N.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::widgets::Widget;

use super::time_chart::{Series, TimeChart, TimeWindow};
use crate::cycle::Cycle;

pub struct ForceChart<'a> {
    pub cycles: &'a [Cycle],
    pub window: TimeWindow,
    /// Half-width of the band as a fraction of f_d (the profile's `phase.band_frac`).
    pub band_frac: f64,
    pub note: Option<&'a str>,
}

impl Widget for ForceChart<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let band = self.band_frac;
        let label = format!("±{} %", band * 100.0);
        // The band follows each period's f_d, which ramps.
        let upper = move |c: &Cycle| c.f_d_n * (1.0 + band);
        let lower = move |c: &Cycle| c.f_d_n * (1.0 - band);
        let series = [
            Series {
                label: &label,
                color: Color::DarkGray,
                value: &upper,
                in_legend: true,
                sets_range: true,
            },
            Series {
                label: &label,
                color: Color::DarkGray,
                value: &lower,
                in_legend: false,
                sets_range: true,
            },
            Series {
                label: "f_d",
                color: Color::Green,
                value: &|c| c.f_d_n,
                in_legend: true,
                sets_range: true,
            },
            Series {
                label: "f̂_e",
                color: Color::Magenta,
                value: &|c| c.f_hat_n,
                in_legend: true,
                // f̂_e = k̂_e (x̂_e − x) goes far negative off the surface (a retract):
                // it must not squash the force scale.
                sets_range: false,
            },
            Series {
                label: "f_e",
                color: Color::Cyan,
                value: &|c| c.f_e_n,
                in_legend: true,
                sets_range: true,
            },
        ];
        // The band is always in view; zero only when the data goes there (free space),
        // so that while tracking the scale shows the error, not the distance from zero.
        let band_edges = self.cycles.last().map_or([0.0, 0.0], |c| [upper(c), lower(c)]);
        TimeChart {
            title: "force",
            note: self.note,
            cycles: self.cycles,
            window: self.window,
            series: &series,
            scale: 1.0,
            unit: "N",
            include: &band_edges,
            min_span: 1.0,
        }
        .render(area, buf);
    }
}
