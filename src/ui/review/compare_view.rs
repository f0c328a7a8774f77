//! Two runs or segments: their force traces overlaid with t = 0 at each one's contact,
//! and their figures side by side.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Cell, Paragraph, Row, Table, Widget};

use super::{CompareView, Review};
use crate::cycle::Cycle;
use crate::review::compare::{self, Figures, Side};
use crate::review::run::RunData;
use crate::ui::view::fmt;
use crate::ui::view::time_chart::{Series, TimeChart, TimeWindow};

const COLOURS: [Color; 2] = [Color::Cyan, Color::Yellow];

fn sci(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |x| format!("{x:.3e}"))
}

/// The rows of the figures table: (figure, A, B).
fn rows(a: &Figures, b: &Figures) -> Vec<(&'static str, String, String)> {
    let both = |f: &dyn Fn(&Figures) -> String| (f(a), f(b));
    let list: [(&'static str, (String, String)); 10] = [
        ("part", both(&|f| f.part.clone())),
        ("profile", both(&|f| f.profile.clone())),
        ("controller", both(&|f| f.controllers.clone())),
        ("MSE over", both(&|f| f.window.clone())),
        ("contact s", both(&|f| fmt::opt(f.t_contact_s, 3))),
        ("settle s", both(&|f| fmt::opt(f.t_settle_s, 3))),
        ("overshoot N", both(&|f| fmt::num(f.overshoot_n, 4))),
        ("MSE N²", both(&|f| sci(f.mse_n2))),
        ("max|e_f| N", both(&|f| fmt::opt(f.max_abs_error_n, 4))),
        ("MSE true N²", both(&|f| sci(f.true_mse_n2))),
    ];
    list.into_iter().map(|(k, (x, y))| (k, x, y)).collect()
}

impl Review {
    pub(crate) fn render_compare(&self, v: &CompareView, area: Rect, buf: &mut Buffer) {
        let [header, chart, table] =
            Layout::vertical([Constraint::Length(1), Constraint::Min(6), Constraint::Length(13)]).areas(area);
        let [(ra, sa), (rb, sb)] = match self.compare_sides(v) {
            Ok(pair) => pair,
            Err(waiting) => {
                Paragraph::new(format!(" compare: {waiting}")).render(header, buf);
                return;
            }
        };
        render_compare_header(&sa, &sb, header, buf);
        let Some(whole) = self.compare_whole(v) else {
            return;
        };
        render_compare_chart(v.window.unwrap_or(whole), [(ra, &sa), (rb, &sb)], chart, buf);
        render_figures(&sa, &sb, table, buf);
    }

    /// Both marks' runs and sides, or what they are waiting for.
    fn compare_sides(&self, v: &CompareView) -> Result<[(&RunData, Side); 2], String> {
        let mut loaded: Vec<(&RunData, Side)> = Vec::new();
        let mut waiting = Vec::new();
        for m in &v.marks {
            match self.runs.get(&m.path) {
                Some(run) if run.is_loaded() => match compare::side(run, m) {
                    Some(s) => loaded.push((run, s)),
                    None => waiting.push(format!("{}: no such segment", run.file_name())),
                },
                Some(run) => {
                    let pct = run.percent_loaded();
                    waiting.push(format!("loading {} {pct} %", run.file_name()));
                }
                None => waiting.push("not loaded".into()),
            }
        }
        match <[_; 2]>::try_from(loaded) {
            Ok(pair) if waiting.is_empty() => Ok(pair),
            _ => Err(waiting.join(", ")),
        }
    }
}

/// Which sides are shown, and where each one's t = 0 is.
fn render_compare_header(sa: &Side, sb: &Side, header: Rect, buf: &mut Buffer) {
    let unaligned: Vec<&str> = [("A", sa), ("B", sb)]
        .iter()
        .filter(|(_, s)| !s.aligned_at_contact)
        .map(|(k, _)| *k)
        .collect();
    let how = if unaligned.is_empty() {
        "t = 0 at contact".to_string()
    } else {
        format!(
            "t = 0 at contact ({} without contact: at its start)",
            unaligned.join(", ")
        )
    };
    Paragraph::new(Line::from(vec![
        Span::styled(" compare ", Style::new().add_modifier(Modifier::BOLD)),
        Span::styled(format!("A {}", sa.figures.label), Style::new().fg(COLOURS[0])),
        Span::raw(" vs "),
        Span::styled(format!("B {}", sb.figures.label), Style::new().fg(COLOURS[1])),
        Span::raw(format!(" · {how}")),
    ]))
    .render(header, buf);
}

/// Both force traces and their targets, over `w` (s from contact).
fn render_compare_chart(w: TimeWindow, sides: [(&RunData, &Side); 2], chart: Rect, buf: &mut Buffer) {
    let columns = usize::from(chart.width) * 2;
    let merged: Vec<Cycle> = compare::merged(sides, w.t0_s, w.t1_s, columns);
    let of = |tag: u64| move |c: &Cycle| if c.n == tag { c.f_e_n } else { f64::NAN };
    let (fa, fb) = (of(0), of(1));
    let fd = |tag: u64| move |c: &Cycle| if c.n == tag { c.f_d_n } else { f64::NAN };
    let (fda, fdb) = (fd(0), fd(1));
    let series = [
        Series {
            label: "f_d",
            color: Color::Green,
            value: &fda,
            in_legend: true,
            sets_range: true,
        },
        Series {
            label: "f_d",
            color: Color::Green,
            value: &fdb,
            in_legend: false,
            sets_range: true,
        },
        Series {
            label: "A f_e",
            color: COLOURS[0],
            value: &fa,
            in_legend: true,
            sets_range: true,
        },
        Series {
            label: "B f_e",
            color: COLOURS[1],
            value: &fb,
            in_legend: true,
            sets_range: true,
        },
    ];
    TimeChart {
        title: "force",
        note: Some("s from contact"),
        cycles: &merged,
        window: w,
        series: &series,
        scale: 1.0,
        unit: "N",
        include: &[0.0],
        min_span: 1.0,
    }
    .render(chart, buf);
}

fn render_figures(sa: &Side, sb: &Side, table: Rect, buf: &mut Buffer) {
    let inner = table.width.saturating_sub(2);
    let col = inner.saturating_sub(14) / 2;
    let body: Vec<Row> = rows(&sa.figures, &sb.figures)
        .into_iter()
        .map(|(k, a, b)| {
            Row::new([
                Cell::from(k).style(Style::new().fg(Color::Gray)),
                Cell::from(a),
                Cell::from(b),
            ])
        })
        .collect();
    Table::new(
        body,
        [
            Constraint::Length(12),
            Constraint::Length(col),
            Constraint::Length(col),
        ],
    )
    .header(Row::new([
        Cell::from(""),
        Cell::from(format!("A {}", sa.figures.label)).style(Style::new().fg(COLOURS[0])),
        Cell::from(format!("B {}", sb.figures.label)).style(Style::new().fg(COLOURS[1])),
    ]))
    .block(Block::bordered().title(" figures: contact from the start, settling from contact "))
    .render(table, buf);
}
