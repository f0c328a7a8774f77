//! Two lines at the bottom: what runs (profile, backend, law, f_d), how the loop keeps
//! time, where the log goes, and what is wrong; two more while the OS refuses real time.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use super::events_panel::level_colour;
use super::fmt;
use crate::device::LinkStatus;
use crate::event::Level;
use crate::rt;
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
        // A streaming F/T sensor: its rate, the age of the newest sample, lost samples.
        if let Some(c) = latest.filter(|c| c.sensor_rate_hz > 0.0) {
            let lost = if c.sensor_lost > 0 {
                Style::new().fg(Color::Yellow)
            } else {
                Style::new()
            };
            spans.extend([
                sep(),
                Span::raw(format!(
                    "F/T {:.1} kHz age {}",
                    c.sensor_rate_hz / 1e3,
                    fmt::micros(c.sensor_age_us)
                )),
                Span::styled(format!(" lost {}", c.sensor_lost), lost),
            ]);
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
            // Where a period's time goes (p99s): a slow backend shows in read or write.
            Span::raw(format!(
                " r/s/w {:.0}/{:.0}/{:.0} µs",
                t.read_p99_us, t.step_p99_us, t.write_p99_us
            )),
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
        } else {
            // Refused real-time settings have a line of their own (see `refused_lines`).
            let other: Vec<&str> = app
                .warnings
                .iter()
                .map(String::as_str)
                .filter(|w| !rt::is_refusal(w))
                .collect();
            if !other.is_empty() {
                spans.push(sep());
                spans.push(Span::styled(
                    format!("warning: {}", other.join("; ")),
                    Style::new().fg(level_colour(Level::Warning)),
                ));
            }
        }
        Line::from(spans)
    }

    /// Real-time settings the OS refused, with the fix, for as long as the run lasts:
    /// a loop without them still runs, with more jitter, and the operator should know.
    fn refused_lines(&self) -> Vec<Line<'static>> {
        let refused = refusals(self.app);
        if refused.is_empty() {
            return Vec::new();
        }
        let style = Style::new().fg(Color::Black).bg(Color::Yellow);
        rt::status_lines(&refused)
            .into_iter()
            .map(|l| Line::from(Span::styled(format!(" {l}"), style)))
            .collect()
    }

    /// Lines the bar takes: two, and two more while real-time settings are refused.
    pub fn height(app: &App) -> u16 {
        if refusals(app).is_empty() {
            2
        } else {
            4
        }
    }
}

fn refusals(app: &App) -> Vec<&str> {
    app.warnings
        .iter()
        .map(String::as_str)
        .filter(|w| rt::is_refusal(w))
        .collect()
}

impl Widget for StatusBar<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let mut lines = vec![self.first(), self.second()];
        lines.extend(self.refused_lines());
        Paragraph::new(lines)
            .style(Style::new().bg(Color::Black))
            .render(area, buf);
    }
}
