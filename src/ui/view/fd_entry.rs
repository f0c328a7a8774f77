//! The f_d entry: the force in force, the new one being typed, and the limit.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget};

use super::{fmt, popup};
use crate::ui::forms::ForceEntry;

pub struct FdEntry<'a> {
    pub entry: &'a ForceEntry,
    pub f_d_target_n: f64,
    pub force_max_n: Option<f64>,
}

impl Widget for FdEntry<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let limit = self.force_max_n.map_or_else(
            || "no force limit".into(),
            |m| format!("below {} N", fmt::num(m, 1)),
        );
        let lines = vec![
            Line::from(format!(
                "f_d now {} N; a new one must be > 0 and {limit}",
                fmt::num(self.f_d_target_n, 2)
            )),
            Line::from(vec![
                Span::raw("new f_d: "),
                Span::styled(
                    format!("{}_", self.entry.field.text),
                    Style::new().bg(Color::DarkGray).fg(Color::White),
                ),
                Span::raw(" N"),
            ]),
            match &self.entry.field.error {
                Some(e) => Line::styled(format!("refused: {e}"), Style::new().fg(Color::Red)),
                None => Line::from(""),
            },
            Line::styled("Enter apply (ramped) · Esc close", Style::new().fg(Color::Gray)),
        ];
        let r = popup::centred(area, 60, 6);
        Clear.render(r, buf);
        Paragraph::new(lines)
            .block(Block::bordered().title(" f_d "))
            .render(r, buf);
    }
}
