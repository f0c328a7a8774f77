//! Live figures of the current segment (or the last, outside the loop): time to contact,
//! settling time, recent RMS of the force error, overshoot.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::fmt;
use crate::metrics::segments::Cause;
use crate::ui::segment::Figures;

pub struct MetricsPanel {
    /// `None` before the loop first ran.
    pub figures: Option<Figures>,
    pub f_d_n: Option<f64>,
}

fn row(name: &str, value: String) -> Line<'static> {
    Line::from(vec![
        Span::styled(format!("{name:<10}"), Style::new().fg(Color::Gray)),
        Span::raw(value),
    ])
}

impl Widget for MetricsPanel {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let Some(f) = self.figures else {
            let lines = vec![
                row("t_contact", "– s".into()),
                row("t_settle", "– s".into()),
                row("overshoot", "– N".into()),
            ];
            Paragraph::new(lines)
                .block(Block::bordered().title(" segment: from Start "))
                .render(area, buf);
            return;
        };
        let what = match f.cause {
            Cause::Start => "start".to_string(),
            Cause::Switch(k) => k.name().to_ascii_uppercase(),
            Cause::SetPoint(f) => format!("f_d {} N", fmt::num(f, 1)),
        };
        let title = format!(" segment: {what} at {} s ", fmt::num(f.start_t_s, 1));
        let over = match self.f_d_n {
            Some(fd) if fd > 0.0 => format!(
                "{} N ({} %)",
                fmt::num(f.overshoot_n, 2),
                fmt::num(100.0 * f.overshoot_n / fd, 0)
            ),
            _ => format!("{} N", fmt::num(f.overshoot_n, 2)),
        };
        let lines = vec![
            row("t_contact", format!("{} s", fmt::opt(f.t_contact_s, 2))),
            row("t_settle", format!("{} s", fmt::opt(f.t_settle_s, 2))),
            row(
                &format!("rms {:.0} s", f.rms_window_s),
                format!("{} N", fmt::opt(f.rms_n, 3)),
            ),
            row("overshoot", over),
        ];
        Paragraph::new(lines)
            .block(Block::bordered().title(title))
            .render(area, buf);
    }
}
