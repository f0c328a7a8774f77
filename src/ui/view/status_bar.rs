//! Two lines at the bottom: what runs (profile, backend, law, f_d), how the loop keeps
//! time, where the log goes, and what is wrong.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use super::events_panel::level_colour;
use super::fmt;
use crate::cell::device::LinkStatus;
use crate::event::Level;
use crate::ui::app::App;

pub struct StatusBar<'a> {
    pub app: &'a App,
}

const SEP: &str = " │ ";

fn sep() -> Span<'static> {
    Span::styled(SEP, Style::new().fg(Color::DarkGray))
}

impl StatusBar<'_> {
    fn first(&self) -> Line<'static> {
        let app = self.app;
        let cfg = app.config();
        let latest = app.latest();
        let ctrl = latest.map_or(cfg.controller, |c| c.controller);
        let f_d_now = latest.map_or(f64::NAN, |c| c.f_d_n);
        let t = app.timing();
        let bold = Style::new().add_modifier(Modifier::BOLD);
        let late = if t.missed_deadlines > 0 {
            Style::new().fg(Color::Yellow)
        } else {
            Style::new()
        };
        let mut spans = vec![
            Span::styled(format!(" {}", cfg.profile_name), bold),
            sep(),
            Span::raw(cfg.backend.clone()),
        ];
        if let Some(l) = app.link {
            let style = match l {
                LinkStatus::Lost => Style::new()
                    .fg(Color::White)
                    .bg(Color::Red)
                    .add_modifier(Modifier::BOLD),
                LinkStatus::Connecting => Style::new().fg(Color::Yellow),
                LinkStatus::Ready | LinkStatus::ServoOn => Style::new().fg(Color::Green),
            };
            spans.push(Span::raw(" "));
            spans.push(Span::styled(l.name(), style));
        }
        spans.extend([
            sep(),
            Span::styled(ctrl.name().to_ascii_uppercase(), bold),
            sep(),
            Span::raw(format!(
                "f_d {}→{} N",
                fmt::num(f_d_now, 1),
                fmt::num(app.f_d_target_n, 1)
            )),
            sep(),
            // How late the loop woke (p99 over the run), missed periods, log-ring drops.
            Span::raw(format!("late p99 {}", fmt::micros(t.period_error_p99_us))),
            Span::styled(format!(" miss {}", t.missed_deadlines), late),
            Span::raw(format!(" drop {}", t.dropped)),
        ]);
        if app.lost > 0 {
            spans.push(Span::styled(
                format!(" ui-lost {}", app.lost),
                Style::new().fg(Color::Yellow),
            ));
        }
        Line::from(spans)
    }

    fn second(&self) -> Line<'static> {
        let app = self.app;
        let log = match (&app.config().log, app.log_size_bytes) {
            (None, _) => "no log".to_string(),
            (Some(p), size) => {
                let name = std::path::Path::new(p)
                    .file_name()
                    .map_or_else(|| p.clone(), |n| n.to_string_lossy().into_owned());
                match size {
                    Some(b) => format!("log {name} {}", fmt::bytes(b)),
                    None => format!("log {name}"),
                }
            }
        };
        let mut spans = vec![Span::raw(format!(" {log}")), sep()];
        let faults = app.latest().map(|c| c.faults).unwrap_or_default();
        if faults.is_empty() {
            spans.push(Span::raw("faults none"));
        } else {
            let names: Vec<_> = faults.names().collect();
            spans.push(Span::styled(
                format!("FAULT {}", names.join(",")),
                Style::new()
                    .bg(Color::Red)
                    .fg(Color::White)
                    .add_modifier(Modifier::BOLD),
            ));
        }
        // The newest word to the operator, else the run's warnings.
        if let Some((level, text)) = &app.note {
            spans.push(sep());
            spans.push(Span::styled(text.clone(), Style::new().fg(level_colour(*level))));
        } else if !app.warnings.is_empty() {
            spans.push(sep());
            spans.push(Span::styled(
                format!("warning: {}", app.warnings.join("; ")),
                Style::new().fg(level_colour(Level::Warning)),
            ));
        }
        Line::from(spans)
    }
}

impl Widget for StatusBar<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        Paragraph::new(vec![self.first(), self.second()])
            .style(Style::new().bg(Color::Black))
            .render(area, buf);
    }
}
