//! The run's events, all of them, scrolled to the selected one; Enter jumps the cursor
//! to it. The event at or just before the cursor is marked `▸`.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use crate::event::Level;
use crate::review::run::RunEvent;
use crate::ui::view::fmt;

pub struct EventsList<'a> {
    /// `None` while the log loads (events come at its end).
    pub events: Option<&'a [RunEvent]>,
    pub selected: usize,
    pub focused: bool,
    pub cursor: usize,
}

/// The style of a list's frame: yellow when it has the keys.
pub fn frame(title: &str, focused: bool) -> Block<'_> {
    let b = Block::bordered().title(title);
    if focused {
        b.border_style(Style::new().fg(Color::Yellow))
    } else {
        b
    }
}

/// First row shown so that `selected` is on screen.
pub fn scroll(selected: usize, rows: usize) -> usize {
    (selected + 1).saturating_sub(rows)
}

fn colour(level: u8) -> Color {
    match Level::from_foxglove(level) {
        Some(Level::Warning) => Color::Yellow,
        Some(Level::Error | Level::Fatal) => Color::Red,
        _ => Color::Reset,
    }
}

impl Widget for EventsList<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let Some(events) = self.events else {
            Paragraph::new("loading…")
                .block(frame(" events ", self.focused))
                .render(area, buf);
            return;
        };
        let title = format!(" events ({}) ", events.len());
        let rows = usize::from(area.height.saturating_sub(2));
        let here = events.iter().rposition(|e| e.index <= self.cursor);
        let lines: Vec<Line> = events
            .iter()
            .enumerate()
            .skip(scroll(self.selected, rows))
            .take(rows)
            .map(|(i, e)| {
                let mark = if Some(i) == here { "▸" } else { " " };
                let mut style = Style::new().fg(colour(e.level));
                if self.focused && i == self.selected {
                    style = style.add_modifier(Modifier::REVERSED);
                }
                Line::from(vec![
                    Span::raw(mark),
                    Span::styled(
                        format!("{:>8} ", fmt::num(e.t_s, 3)),
                        Style::new().fg(Color::Gray),
                    ),
                    Span::styled(e.message.clone(), style),
                ])
            })
            .collect();
        let body = if events.is_empty() {
            vec![Line::from("no events")]
        } else {
            lines
        };
        Paragraph::new(body)
            .block(frame(&title, self.focused))
            .render(area, buf);
    }
}
