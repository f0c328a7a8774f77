//! The quit dialog, shown only while the tool is in contact.

use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph, Widget};

use super::popup;

pub struct QuitConfirm;

impl Widget for QuitConfirm {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let lines = vec![
            Line::from("The tool is in contact."),
            Line::from("Retract to the safe height and quit?"),
            Line::styled(
                "y  retract and quit     n  stay",
                Style::new().add_modifier(Modifier::BOLD),
            ),
        ];
        let r = popup::centred(area, 44, 5);
        Clear.render(r, buf);
        Paragraph::new(lines)
            .alignment(Alignment::Center)
            .block(
                Block::bordered()
                    .title(" quit ")
                    .border_style(Style::new().fg(Color::Yellow)),
            )
            .render(r, buf);
    }
}
