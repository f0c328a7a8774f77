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
use crate::ui::phase::ShownPhase;

pub struct StatusBar<'a> {
    pub app: &'a App,
}

const SEP: &str = " │ ";

fn sep() -> Span<'static> {
    Span::styled(SEP, Style::new().fg(Color::DarkGray))
}

/// A cell of the first line: its forms, longest first (an empty one: the cell is
/// gone), the one shown, and whether it follows the one before without a separator.
struct Cell {
    forms: Vec<Vec<Span<'static>>>,
    shown: usize,
    joined: bool,
}

impl Cell {
    fn new(forms: Vec<Vec<Span<'static>>>) -> Cell {
        Cell {
            forms,
            shown: 0,
            joined: false,
        }
    }

    fn joined(mut self) -> Cell {
        self.joined = true;
        self
    }

    fn spans(&self) -> &[Span<'static>] {
        self.forms.get(self.shown).map_or(&[], Vec::as_slice)
    }
}

/// The first line's cells by name, in their order on the line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Profile,
    Backend,
    Sensor,
    Law,
    Phase,
    ForceSetPoint,
    Timing,
    Stages,
    UiLost,
}

/// The order in which cells give way when the line is too wide: each entry moves that
/// cell to its next shorter form. The least useful to an operator at the console go
/// first; the phase and f_d never give way.
const GIVE_WAY: [Slot; 11] = [
    Slot::Stages,
    Slot::Sensor,
    // The loop's late p99 before the cell's addresses: after a fault the operator needs
    // to read which link was lost.
    Slot::Timing,
    Slot::Backend,
    Slot::Profile,
    Slot::Sensor,
    Slot::UiLost,
    Slot::Backend,
    Slot::Timing,
    Slot::Profile,
    Slot::Law,
];

/// The cells joined into a line of at most `width_cols` columns, giving way in
/// `GIVE_WAY`'s order.
fn fit(mut cells: Vec<(Slot, Cell)>, width_cols: usize) -> Line<'static> {
    let line = |cells: &[(Slot, Cell)]| {
        let mut spans = vec![Span::raw(" ")];
        for (_, c) in cells.iter().filter(|(_, c)| !c.spans().is_empty()) {
            if !c.joined && spans.len() > 1 {
                spans.push(sep());
            }
            spans.extend(c.spans().iter().cloned());
        }
        Line::from(spans)
    };
    for slot in GIVE_WAY {
        if line(&cells).width() <= width_cols {
            break;
        }
        if let Some((_, c)) = cells.iter_mut().find(|(s, _)| *s == slot) {
            c.shown = (c.shown + 1).min(c.forms.len());
        }
    }
    line(&cells)
}

/// `s` cut to `max_cols` characters, an ellipsis for the rest.
fn shortened(s: &str, max_cols: usize) -> String {
    if s.chars().count() <= max_cols {
        return s.to_string();
    }
    let mut t: String = s.chars().take(max_cols.saturating_sub(1)).collect();
    t.push('…');
    t
}

impl StatusBar<'_> {
    fn first(&self, width_cols: usize) -> Line<'static> {
        let app = self.app;
        let cfg = app.config();
        let latest = app.latest();
        let ctrl = latest.map_or(cfg.controller, |c| c.controller);
        let f_d_now = latest.map_or(f64::NAN, |c| c.f_d_n);
        let bold = Style::new().add_modifier(Modifier::BOLD);
        let name = &cfg.profile_name;
        let phase = app.shown_phase();
        let (bg, fg) = super::badge::colours(phase);
        let cells = vec![
            (
                Slot::Profile,
                Cell::new(vec![
                    vec![Span::styled(name.clone(), bold)],
                    vec![Span::styled(shortened(name, 16), bold)],
                ]),
            ),
            (Slot::Backend, self.backend()),
            (Slot::Sensor, self.sensor()),
            (
                Slot::Law,
                Cell::new(vec![vec![Span::styled(ctrl.name().to_ascii_uppercase(), bold)]]),
            ),
            (
                Slot::Phase,
                Cell::new(vec![vec![Span::styled(
                    phase.map_or("…", ShownPhase::label),
                    Style::new().bg(bg).fg(fg).add_modifier(Modifier::BOLD),
                )]]),
            ),
            (
                Slot::ForceSetPoint,
                Cell::new(vec![vec![Span::raw(format!(
                    "f_d {}→{} N",
                    fmt::num(f_d_now, 1),
                    fmt::num(app.f_d_target_n, 1)
                ))]]),
            ),
            (Slot::Timing, self.timing()),
            (Slot::Stages, self.stages().joined()),
            (Slot::UiLost, self.ui_lost().joined()),
        ];
        fit(cells, width_cols)
    }

    /// The backend, and the link's state when it has one (which stays the longest).
    fn backend(&self) -> Cell {
        let app = self.app;
        let label = app.config().backend.clone();
        let kind = label.split_whitespace().next().unwrap_or("").to_string();
        let link: Vec<Span<'static>> = app.link.map_or_else(Vec::new, |l| {
            let style = match l {
                LinkStatus::Lost => Style::new()
                    .fg(Color::White)
                    .bg(Color::Red)
                    .add_modifier(Modifier::BOLD),
                LinkStatus::Connecting => Style::new().fg(Color::Yellow),
                LinkStatus::Ready | LinkStatus::ServoOn => Style::new().fg(Color::Green),
            };
            vec![Span::styled(l.name(), style)]
        });
        let with = |s: String| {
            let mut v = vec![Span::raw(s)];
            if !link.is_empty() {
                v.push(Span::raw(" "));
                v.extend(link.iter().cloned());
            }
            v
        };
        Cell::new(vec![with(label), with(kind), link.clone()])
    }

    /// A streaming F/T sensor: its rate, the age of the newest sample, lost samples.
    fn sensor(&self) -> Cell {
        let Some(c) = self.app.latest().filter(|c| c.sensor_rate_hz > 0.0) else {
            return Cell::new(Vec::new());
        };
        let lost = if c.sensor_lost > 0 {
            Style::new().fg(Color::Yellow)
        } else {
            Style::new()
        };
        let rate = format!("F/T {:.1} kHz", c.sensor_rate_hz / 1e3);
        let lost = Span::styled(format!(" lost {}", c.sensor_lost), lost);
        Cell::new(vec![
            vec![
                Span::raw(format!("{rate} age {}", fmt::micros(c.sensor_age_us))),
                lost.clone(),
            ],
            vec![Span::raw(rate), lost],
        ])
    }

    /// How late the loop woke (p99 over the run), missed periods, log-ring drops.
    fn timing(&self) -> Cell {
        let t = self.app.timing();
        let late = if t.missed_deadlines > 0 {
            Style::new().fg(Color::Yellow)
        } else {
            Style::new()
        };
        let counts = [
            Span::styled(format!("miss {}", t.missed_deadlines), late),
            Span::raw(format!(" drop {}", t.dropped)),
        ];
        let mut full = vec![Span::raw(format!(
            "late p99 {} ",
            fmt::micros(t.period_error_p99_us)
        ))];
        full.extend(counts.iter().cloned());
        Cell::new(vec![full, counts.to_vec()])
    }

    /// Where a period's time goes (p99s): a slow backend shows in read or write.
    fn stages(&self) -> Cell {
        let t = self.app.timing();
        Cell::new(vec![vec![Span::raw(format!(
            " r/s/w {:.0}/{:.0}/{:.0} µs",
            t.read_p99_us, t.step_p99_us, t.write_p99_us
        ))]])
    }

    fn ui_lost(&self) -> Cell {
        let lost = self.app.lost;
        if lost == 0 {
            return Cell::new(Vec::new());
        }
        Cell::new(vec![vec![Span::styled(
            format!(" ui-lost {lost}"),
            Style::new().fg(Color::Yellow),
        )]])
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
        let mut lines = vec![self.first(usize::from(area.width)), self.second()];
        lines.extend(self.refused_lines());
        Paragraph::new(lines)
            .style(Style::new().bg(Color::Black))
            .render(area, buf);
    }
}
