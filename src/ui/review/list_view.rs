//! The log browser: one row per log from its summary, sorted; the selected log's file
//! and status (with the reason for a log that cannot be opened) under the table.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Cell, Paragraph, Row, Table, TableState, Widget};

use super::Review;
use crate::review::catalog::{Entry, SortKey, Status};
use crate::timefmt;
use crate::ui::view::fmt;

/// From this width on the table has every column.
const WIDE: u16 = 120;

/// `20.0 s`, `4:05`, `1:00:00`.
pub fn duration(d: Option<f64>) -> String {
    match d {
        None => "—".into(),
        Some(d) if !d.is_finite() || d < 0.0 => "—".into(),
        Some(d) if d < 60.0 => format!("{d:.1} s"),
        Some(d) => {
            let s = d.round() as u64;
            if s < 3600 {
                format!("{}:{:02}", s / 60, s % 60)
            } else {
                format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
            }
        }
    }
}

fn sci(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |x| format!("{x:.2e}"))
}

/// The start as `2026-12-12 17:05:01Z`, or `12-12 17:05` when narrow.
fn start(e: &Entry, wide: bool) -> String {
    match e.start_epoch_ns {
        None => "—".into(),
        Some(ns) => {
            let t = timefmt::readable_utc(ns);
            if wide {
                t
            } else {
                t.get(5..16).unwrap_or(&t).to_string()
            }
        }
    }
}

fn status_mark(s: &Status) -> Span<'static> {
    match s {
        Status::Complete => Span::raw(" "),
        Status::Incomplete => Span::styled("!", Style::new().fg(Color::Yellow)),
        Status::Unreadable(_) => Span::styled("✗", Style::new().fg(Color::Red)),
    }
}

/// What the detail line says of a log's state.
pub fn status_text(s: &Status) -> String {
    match s {
        Status::Complete => "complete".into(),
        Status::Incomplete => {
            "incomplete (no summary: a killed run?): opening it recovers what it holds".into()
        }
        Status::Unreadable(why) => format!("cannot be opened: {why}"),
    }
}

impl Review {
    /// The compare letter of a log, if one of its parts is marked.
    fn mark_letter(&self, e: &Entry) -> Option<char> {
        self.marks
            .iter()
            .position(|m| m.path == e.path)
            .map(|i| if i == 0 { 'A' } else { 'B' })
    }

    pub(crate) fn render_list(&self, area: Rect, buf: &mut Buffer) {
        let wide = area.width >= WIDE;
        let [title, table, detail] =
            Layout::vertical([Constraint::Length(1), Constraint::Min(3), Constraint::Length(2)]).areas(area);
        let l = &self.list;
        let arrow = if l.descending { "▼" } else { "▲" };
        Paragraph::new(Line::from(vec![
            Span::styled(" saac review ", Style::new().add_modifier(Modifier::BOLD)),
            Span::raw(format!(
                "│ {}/ │ {} logs │ sorted by {} {arrow}",
                self.dir.file_name().map_or_else(
                    || self.dir.display().to_string(),
                    |n| n.to_string_lossy().into_owned()
                ),
                l.entries.len(),
                l.sort.name()
            )),
        ]))
        .render(title, buf);

        let head = |name: &'static str, key: Option<SortKey>| {
            let text = match key {
                Some(k) if k == l.sort => format!("{name}{arrow}"),
                _ => name.to_string(),
            };
            Cell::from(text)
        };
        // Narrow: short names over narrow columns.
        let name = |w: &'static str, n: &'static str| if wide { w } else { n };
        let mut header = vec![
            Cell::from(""),
            head(name("start (UTC)", "start UTC"), Some(SortKey::Start)),
            head("profile", Some(SortKey::Profile)),
            head(name("backend", "bk"), None),
            head(name("duration", "dur"), Some(SortKey::Duration)),
            head(name("controllers", "ctrl"), None),
            head(name("faults", "flt"), Some(SortKey::Faults)),
            head(name("contact s", "contact"), None),
            head(name("settle s", "settle"), None),
            head("MSE N²", Some(SortKey::Mse)),
        ];
        if wide {
            header.push(head("max|e_f| N", None));
            header.push(head("file", None));
        }
        let rows: Vec<Row> = l
            .entries
            .iter()
            .map(|e| {
                let mark = self.mark_letter(e).map_or(" ".to_string(), |c| c.to_string());
                let faults = if e.faults.is_empty() {
                    Cell::from("—")
                } else if wide {
                    Cell::from(e.faults.join(",")).style(Style::new().fg(Color::Red))
                } else {
                    Cell::from(e.faults.len().to_string()).style(Style::new().fg(Color::Red))
                };
                let mut cells = vec![
                    Cell::from(Line::from(vec![
                        Span::styled(mark, Style::new().fg(Color::Cyan)),
                        status_mark(&e.status),
                    ])),
                    Cell::from(start(e, wide)),
                    // A log that says nothing of itself is known by its file name.
                    match &e.profile {
                        Some(p) => Cell::from(p.clone()),
                        None => Cell::from(
                            e.path
                                .file_name()
                                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                        )
                        .style(Style::new().fg(Color::DarkGray)),
                    },
                    Cell::from(e.backend.clone().unwrap_or_else(|| "—".into())),
                    Cell::from(duration(e.duration_s)),
                    Cell::from(e.controllers.join("→")),
                    faults,
                    Cell::from(fmt::opt(e.t_contact_s, 3)),
                    Cell::from(fmt::opt(e.t_settle_s, 3)),
                    Cell::from(sci(e.mse_n2)),
                ];
                if wide {
                    cells.push(Cell::from(fmt::opt(e.max_abs_error_n, 4)));
                    cells.push(Cell::from(
                        e.path
                            .file_name()
                            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                    ));
                }
                Row::new(cells)
            })
            .collect();
        let widths: Vec<Constraint> = if wide {
            [2, 20, 16, 7, 9, 14, 18, 9, 8, 9, 10]
                .into_iter()
                .map(Constraint::Length)
                .chain([Constraint::Min(10)])
                .collect()
        } else {
            [2, 11, 12, 3, 7, 9, 3, 7, 6, 8]
                .into_iter()
                .map(Constraint::Length)
                .collect()
        };
        let mut state = TableState::default().with_selected((!l.entries.is_empty()).then_some(l.selected));
        ratatui::widgets::StatefulWidget::render(
            Table::new(rows, widths)
                .header(Row::new(header).style(Style::new().fg(Color::Gray)))
                .column_spacing(1)
                .row_highlight_style(Style::new().add_modifier(Modifier::REVERSED))
                .highlight_symbol("▸")
                .block(Block::bordered()),
            table,
            buf,
            &mut state,
        );

        let lines = match l.entries.get(l.selected) {
            None => vec![Line::from(" no log selected")],
            Some(e) => {
                let name = e
                    .path
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                let colour = match e.status {
                    Status::Complete => Color::Reset,
                    Status::Incomplete => Color::Yellow,
                    Status::Unreadable(_) => Color::Red,
                };
                vec![
                    Line::from(format!(" {name} · {}", fmt::bytes(e.file_bytes))),
                    Line::styled(format!(" {}", status_text(&e.status)), Style::new().fg(colour)),
                ]
            }
        };
        Paragraph::new(lines).render(detail, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations() {
        assert_eq!(duration(Some(20.0)), "20.0 s");
        assert_eq!(duration(Some(245.0)), "4:05");
        assert_eq!(duration(Some(3600.0)), "1:00:00");
        assert_eq!(duration(Some(f64::NAN)), "—");
        assert_eq!(duration(None), "—");
    }
}
