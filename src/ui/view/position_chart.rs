//! The position chart: x, x_c, x_d and x̂_e, in mm.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::widgets::Widget;

use super::time_chart::{Series, TimeChart, TimeWindow};
use crate::cycle::Cycle;

pub struct PositionChart<'a> {
    pub cycles: &'a [Cycle],
    pub window: TimeWindow,
    pub note: Option<&'a str>,
}

impl Widget for PositionChart<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let series = [
            Series {
                label: "x̂_e",
                color: Color::Magenta,
                value: &|c| c.x_hat_m,
                in_legend: true,
                sets_range: true,
            },
            Series {
                label: "x_d",
                color: Color::Green,
                value: &|c| c.x_d_m,
                in_legend: true,
                sets_range: true,
            },
            Series {
                label: "x_c",
                color: Color::Yellow,
                value: &|c| c.x_c_m,
                in_legend: true,
                sets_range: true,
            },
            Series {
                label: "x",
                color: Color::Cyan,
                value: &|c| c.x_m,
                in_legend: true,
                sets_range: true,
            },
        ];
        TimeChart {
            title: "position",
            note: self.note,
            cycles: self.cycles,
            window: self.window,
            series: &series,
            scale: 1e3,
            unit: "mm",
            include: &[],
            // 1 mm: the tool's micrometre jitter is not blown up to full height.
            min_span: 1.0,
        }
        .render(area, buf);
    }
}
