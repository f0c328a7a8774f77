//! The gain editor: the gains in force, the one being changed, and why a value was refused.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget};

use super::popup;
use crate::engine::command::Gain;
use crate::profile::Gains;
use crate::ui::forms::{gain_unit, gain_value, GainForm};

pub struct GainEditor<'a> {
    pub form: &'a GainForm,
    pub gains: &'a Gains,
}

impl Widget for GainEditor<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let mut lines = Vec::new();
        for (i, (g, name)) in Gain::ALL.iter().enumerate() {
            let selected = i == self.form.selected;
            let value = format!(
                "{:<8} {:>10} {:<6}",
                name,
                gain_value(*g, self.gains),
                gain_unit(*g)
            );
            if selected {
                lines.push(Line::from(vec![
                    Span::styled(format!("▸ {value}"), Style::new().add_modifier(Modifier::BOLD)),
                    Span::raw(" new: "),
                    Span::styled(
                        format!("{}_", self.form.field.text),
                        Style::new().bg(Color::DarkGray).fg(Color::White),
                    ),
                ]));
            } else {
                lines.push(Line::from(format!("  {value}")));
            }
        }
        lines.push(Line::from(""));
        match (&self.form.field.error, self.form.sent) {
            (Some(e), _) => lines.push(Line::styled(format!("refused: {e}"), Style::new().fg(Color::Red))),
            (None, Some((g, v))) => lines.push(Line::styled(
                format!("sent {} = {v}; the loop applies it next period", g.name()),
                Style::new().fg(Color::Green),
            )),
            (None, None) => lines.push(Line::from("")),
        }
        lines.push(Line::styled(
            "↑↓ choose · type a value · Enter apply · Esc close",
            Style::new().fg(Color::Gray),
        ));
        let r = popup::centred(area, 62, lines.len() as u16 + 2);
        Clear.render(r, buf);
        Paragraph::new(lines)
            .block(Block::bordered().title(" gains "))
            .render(r, buf);
    }
}
