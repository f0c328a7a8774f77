//! The log browser: one row per log from its summary, sorted; the selected log's file
//! and status (with the reason for a log that cannot be opened) under the table.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Cell, Paragraph, Row, Table, TableState, Widget};

use super::list_columns::{self, Column, Form};
use super::Review;
use crate::review::catalog::{Entry, SortKey, Status};
use crate::timefmt;
use crate::ui::view::fmt;

const LIST_SPACING: u16 = 1;

/// The order in which the list's columns (as `list_columns` gives them) give way when the
/// table is too narrow, least useful first: the file (the line under the table names the
/// selected one), the largest error, the faults' names (their count stays), the long
/// headers, then the short start time; the start and the profile stay whole the longest.
const GIVE_WAY: [usize; 13] = [10, 9, 5, 2, 4, 6, 7, 3, 0, 2, 6, 7, 4];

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

    /// Every column of the list, each in its forms, fullest first.
    fn list_columns(&self, head: &dyn Fn(&str, SortKey) -> String) -> Vec<Column> {
        let es = &self.list.entries;
        let mut columns = run_columns(es, head);
        columns.extend(outcome_columns(es, head));
        columns
    }

    pub(crate) fn render_list(&self, area: Rect, buf: &mut Buffer) {
        let [title, table, detail] =
            Layout::vertical([Constraint::Length(1), Constraint::Min(3), Constraint::Length(2)]).areas(area);
        self.render_list_title(title, buf);
        self.render_list_table(table, buf);
        self.render_list_detail(detail, buf);
    }

    /// The arrow beside the sort key, pointing the way it sorts.
    fn sort_arrow(&self) -> &'static str {
        if self.list.descending {
            "▼"
        } else {
            "▲"
        }
    }

    fn render_list_title(&self, area: Rect, buf: &mut Buffer) {
        let l = &self.list;
        let arrow = self.sort_arrow();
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
        .render(area, buf);
    }

    fn render_list_table(&self, area: Rect, buf: &mut Buffer) {
        let l = &self.list;
        let arrow = self.sort_arrow();
        let head = |name: &str, key: SortKey| {
            if key == l.sort {
                format!("{name}{arrow}")
            } else {
                name.to_string()
            }
        };
        let columns = self.list_columns(&head);
        // Inside the borders, less the mark column and the highlight symbol.
        let room = area.width.saturating_sub(2 + 2 + 1 + LIST_SPACING);
        let choice = list_columns::fit(&columns, &GIVE_WAY, room, LIST_SPACING);
        let shown: Vec<(&Form, u16)> = columns
            .iter()
            .zip(&choice)
            .filter_map(|(c, ch)| ch.map(|(form, w)| (&c.forms[form], w)))
            .collect();
        let header =
            std::iter::once(Cell::from("")).chain(shown.iter().map(|(f, _)| Cell::from(f.head.clone())));
        let rows = self.list_rows(&shown);
        // The last column takes what is left over.
        let last = shown.len().saturating_sub(1);
        let widths: Vec<Constraint> = std::iter::once(Constraint::Length(2))
            .chain(shown.iter().enumerate().map(|(i, &(_, w))| {
                if i == last {
                    Constraint::Min(w)
                } else {
                    Constraint::Length(w)
                }
            }))
            .collect();
        let mut state = TableState::default().with_selected((!l.entries.is_empty()).then_some(l.selected));
        ratatui::widgets::StatefulWidget::render(
            Table::new(rows, widths)
                .header(Row::new(header).style(Style::new().fg(Color::Gray)))
                .column_spacing(LIST_SPACING)
                .row_highlight_style(Style::new().add_modifier(Modifier::REVERSED))
                .highlight_symbol("▸")
                .block(Block::bordered()),
            area,
            buf,
            &mut state,
        );
    }

    /// One row per log: its compare letter and status mark, then the shown columns' cells.
    fn list_rows(&self, shown: &[(&Form, u16)]) -> Vec<Row<'static>> {
        self.list
            .entries
            .iter()
            .enumerate()
            .map(|(row, e)| {
                let mark = self.mark_letter(e).map_or(" ".to_string(), |c| c.to_string());
                let mark = Cell::from(Line::from(vec![
                    Span::styled(mark, Style::new().fg(Color::Cyan)),
                    status_mark(&e.status),
                ]));
                let cells = shown.iter().map(|(f, _)| {
                    let (text, style) = &f.cells[row];
                    Cell::from(text.clone()).style(*style)
                });
                Row::new(std::iter::once(mark).chain(cells))
            })
            .collect()
    }

    /// The selected log's file and size, and its status.
    fn render_list_detail(&self, area: Rect, buf: &mut Buffer) {
        let l = &self.list;
        let lines = match l.entries.get(l.selected) {
            None => vec![Line::from(" no log selected")],
            Some(e) => {
                let colour = match e.status {
                    Status::Complete => Color::Reset,
                    Status::Incomplete => Color::Yellow,
                    Status::Unreadable(_) => Color::Red,
                };
                vec![
                    Line::from(format!(" {} · {}", file_name(e), fmt::bytes(e.file_bytes))),
                    Line::styled(format!(" {}", status_text(&e.status)), Style::new().fg(colour)),
                ]
            }
        };
        Paragraph::new(lines).render(area, buf);
    }
}

fn file_name(e: &Entry) -> String {
    e.path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

/// One plain cell per log.
fn each(es: &[Entry], f: &dyn Fn(&Entry) -> String) -> Vec<String> {
    es.iter().map(f).collect()
}

/// A column with a full and a short header over the same cells.
fn two(full: &str, short: &str, cells: Vec<String>, droppable: bool) -> Column {
    Column {
        forms: vec![Form::plain(full, cells.clone()), Form::plain(short, cells)],
        droppable,
    }
}

fn one(form: Form, droppable: bool) -> Column {
    Column {
        forms: vec![form],
        droppable,
    }
}

/// What a log ran: its start, profile, backend, length and controllers.
fn run_columns(es: &[Entry], head: &dyn Fn(&str, SortKey) -> String) -> Vec<Column> {
    vec![
        Column {
            forms: vec![
                Form::plain(head("start (UTC)", SortKey::Start), each(es, &|e| start(e, true))),
                Form::plain(head("start UTC", SortKey::Start), each(es, &|e| start(e, false))),
            ],
            droppable: false,
        },
        one(
            Form {
                head: head("profile", SortKey::Profile),
                // A log that says nothing of itself is known by its file name.
                cells: es
                    .iter()
                    .map(|e| match &e.profile {
                        Some(p) => (p.clone(), Style::new()),
                        None => (file_name(e), Style::new().fg(Color::DarkGray)),
                    })
                    .collect(),
            },
            false,
        ),
        two(
            "backend",
            "bk",
            each(es, &|e| e.backend.clone().unwrap_or_else(|| "—".into())),
            true,
        ),
        Column {
            forms: vec![
                Form::plain(
                    head("duration", SortKey::Duration),
                    each(es, &|e| duration(e.duration_s)),
                ),
                Form::plain(
                    head("dur", SortKey::Duration),
                    each(es, &|e| duration(e.duration_s)),
                ),
            ],
            droppable: false,
        },
        two(
            "controllers",
            "ctrl",
            each(es, &|e| e.controllers.join("→")),
            true,
        ),
    ]
}

/// How a log went: its faults, timings and errors, and its file.
fn outcome_columns(es: &[Entry], head: &dyn Fn(&str, SortKey) -> String) -> Vec<Column> {
    let red = Style::new().fg(Color::Red);
    let faults = |text: &dyn Fn(&Entry) -> String| {
        es.iter()
            .map(|e| {
                if e.faults.is_empty() {
                    ("—".to_string(), Style::new())
                } else {
                    (text(e), red)
                }
            })
            .collect()
    };
    vec![
        Column {
            forms: vec![
                Form {
                    head: head("faults", SortKey::Faults),
                    cells: faults(&|e| e.faults.join(",")),
                },
                Form {
                    head: head("flt", SortKey::Faults),
                    cells: faults(&|e| e.faults.len().to_string()),
                },
            ],
            droppable: false,
        },
        two(
            "contact s",
            "contact",
            each(es, &|e| fmt::opt(e.t_contact_s, 3)),
            true,
        ),
        two(
            "settle s",
            "settle",
            each(es, &|e| fmt::opt(e.t_settle_s, 3)),
            true,
        ),
        one(
            Form::plain(head("MSE N²", SortKey::Mse), each(es, &|e| sci(e.mse_n2))),
            false,
        ),
        one(
            Form::plain("max|e_f| N", each(es, &|e| fmt::opt(e.max_abs_error_n, 4))),
            true,
        ),
        one(Form::plain("file", each(es, &file_name)), true),
    ]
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
