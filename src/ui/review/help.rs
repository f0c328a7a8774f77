//! The `?` overlay: the keys of the screen, from the same table as the key line.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget};

use super::keys::KeyHelp;
use crate::ui::view::popup;

pub struct Help<'a> {
    /// The screen's keys.
    pub table: &'a [KeyHelp],
}

impl Widget for Help<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let table = self.table;
        let lines: Vec<Line> = table
            .iter()
            .map(|k| {
                Line::from(vec![
                    Span::styled(
                        format!(" {:<10} ", k.keys),
                        Style::new().add_modifier(Modifier::BOLD),
                    ),
                    Span::raw(k.what),
                ])
            })
            .collect();
        let r = popup::centred(area, 76, lines.len() as u16 + 2);
        Clear.render(r, buf);
        Paragraph::new(lines)
            .block(Block::bordered().title(" review keys (? or Esc closes) "))
            .render(r, buf);
    }
}
