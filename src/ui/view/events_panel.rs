//! The newest events (phase changes, switches, commands, refusals, warnings), newest at
//! the bottom. The same list the log has, derived the same way.

use std::collections::VecDeque;

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::fmt;
use crate::event::Level;
use crate::ui::app::EventLine;

pub struct EventsPanel<'a> {
    pub events: &'a VecDeque<EventLine>,
}

pub fn level_colour(l: Level) -> Color {
    match l {
        Level::Debug | Level::Info => Color::Reset,
        Level::Warning => Color::Yellow,
        Level::Error | Level::Fatal => Color::Red,
    }
}

impl Widget for EventsPanel<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let rows = usize::from(area.height.saturating_sub(2));
        let skip = self.events.len().saturating_sub(rows);
        let lines: Vec<Line> = self
            .events
            .iter()
            .skip(skip)
            .map(|e| {
                Line::from(vec![
                    Span::styled(
                        format!("{:>5} ", fmt::num(e.t_s, 1)),
                        Style::new().fg(Color::Gray),
                    ),
                    Span::styled(e.text.clone(), Style::new().fg(level_colour(e.level))),
                    Span::styled(
                        if e.count > 1 {
                            format!(" ×{}", e.count)
                        } else {
                            String::new()
                        },
                        Style::new().fg(Color::Gray),
                    ),
                ])
            })
            .collect();
        Paragraph::new(lines)
            .block(Block::bordered().title(" events "))
            .render(area, buf);
    }
}
