//! The run cut into segments (at Start, switches and f_d commands: `metrics::segments`),
//! one row per segment with its own figures; Enter shows a segment, `c` marks it for a
//! compare (A, B in the first column).

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Widget};

use super::events_list::{frame, scroll};
use crate::review::segments::Segment;
use crate::ui::view::fmt;

pub struct SegmentsTable<'a> {
    /// `None` while the log loads.
    pub segments: Option<&'a [Segment]>,
    pub selected: usize,
    pub focused: bool,
    /// The compare letter of each segment, if marked.
    pub marks: &'a dyn Fn(usize) -> Option<char>,
    pub wide: bool,
}

fn sci(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |x| format!("{x:.2e}"))
}

/// The column heads, as wide or narrow as the rows.
fn header(wide: bool) -> String {
    if wide {
        format!(
            "  {:>2}  {:<6} {:>9} {:>9} {:>11} {:>9} {:>12}  {:<15} {:>10} {:>11}",
            "#",
            "ctrl",
            "from s",
            "to s",
            "contact s",
            "settle s",
            "overshoot N",
            "steady window s",
            "MSE N²",
            "max|e_f| N"
        )
    } else {
        format!(
            "  {:>2} {:<4} {:>7} {:>7} {:>7} {:>6} {:>7} {:>8} {:>6}",
            "#", "ctrl", "from s", "to s", "contact", "settle", "over N", "MSE N²", "max|e|"
        )
    }
}

/// Segment `i` (shown from 1) in full, with its steady window.
fn wide_row(mark: char, i: usize, g: &Segment) -> String {
    let steady = match g.steady_s {
        _ if g.on_path => "the path".into(),
        Some([a, b]) => format!("{a:.2}–{b:.2}"),
        None => "never settled".into(),
    };
    format!(
        "{mark} {:>2}  {:<6} {:>9} {:>9} {:>11} {:>9} {:>12}  {:<15} {:>10} {:>11}",
        i + 1,
        g.controller.name(),
        fmt::num(g.t0_s, 3),
        fmt::num(g.t1_s, 3),
        fmt::opt(g.t_contact_s, 3),
        fmt::opt(g.t_settle_s, 3),
        fmt::num(g.overshoot_n, 4),
        steady,
        sci(g.mse_n2),
        fmt::opt(g.max_abs_error_n, 4),
    )
}

/// Segment `i` (shown from 1) with fewer digits and no steady window.
fn narrow_row(mark: char, i: usize, g: &Segment) -> String {
    format!(
        "{mark} {:>2} {:<4} {:>7} {:>7} {:>7} {:>6} {:>7} {:>8} {:>6}",
        i + 1,
        g.controller.name(),
        fmt::num(g.t0_s, 2),
        fmt::num(g.t1_s, 2),
        fmt::opt(g.t_contact_s, 3),
        fmt::opt(g.t_settle_s, 2),
        fmt::num(g.overshoot_n, 3),
        sci(g.mse_n2),
        fmt::opt(g.max_abs_error_n, 3),
    )
}

impl Widget for SegmentsTable<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let Some(segments) = self.segments else {
            Paragraph::new("loading…")
                .block(frame(" segments ", self.focused))
                .render(area, buf);
            return;
        };
        let title = " segments: steady window = second half of the settled time ";
        let title = if self.wide {
            title
        } else {
            " segments (steady: 2nd half settled) "
        };
        let gray = Style::new().fg(Color::Gray);
        let rows = usize::from(area.height.saturating_sub(3));
        let mut lines = vec![Line::styled(header(self.wide), gray)];
        for (i, g) in segments
            .iter()
            .enumerate()
            .skip(scroll(self.selected, rows))
            .take(rows)
        {
            let mark = (self.marks)(i).unwrap_or(' ');
            let text = if self.wide {
                wide_row(mark, i, g)
            } else {
                narrow_row(mark, i, g)
            };
            let style = if self.focused && i == self.selected {
                Style::new().add_modifier(Modifier::REVERSED)
            } else {
                Style::new()
            };
            lines.push(Line::styled(text, style));
        }
        if segments.is_empty() {
            lines.push(Line::from("no periods"));
        }
        Paragraph::new(lines)
            .block(frame(title, self.focused))
            .render(area, buf);
    }
}
