//! The phase badge: the shown phase in large letters on its colour, the time spent in
//! it and what the operator can do next.

use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Widget, Wrap};

use super::big_text;
use super::fmt;
use crate::cycle::{Faults, Mode};
use crate::ui::phase::ShownPhase;

pub struct Badge {
    pub phase: Option<ShownPhase>,
    pub time_in_s: Option<f64>,
    pub mode: Option<Mode>,
    pub faults: Faults,
}

/// Background and text colour of each phase.
pub fn colours(p: Option<ShownPhase>) -> (Color, Color) {
    match p {
        None => (Color::DarkGray, Color::White),
        Some(ShownPhase::Free) => (Color::Blue, Color::White),
        Some(ShownPhase::Contact) => (Color::Yellow, Color::Black),
        Some(ShownPhase::Tracking) => (Color::Green, Color::Black),
        Some(ShownPhase::Hold) => (Color::Magenta, Color::White),
        Some(ShownPhase::Retract) => (Color::Cyan, Color::Black),
        Some(ShownPhase::Fault) => (Color::Red, Color::White),
    }
}

impl Badge {
    /// What the operator can do next, in a few words.
    fn hint(&self) -> String {
        match (self.phase, self.mode) {
            (None, _) => "waiting for the loop".into(),
            (Some(ShownPhase::Fault), _) => {
                let names: Vec<_> = self.faults.names().collect();
                format!("{} · c clears", names.join(","))
            }
            (_, Some(Mode::Idle)) => "not started · s starts".into(),
            (Some(ShownPhase::Hold), _) => "held · s resumes".into(),
            (Some(ShownPhase::Retract), _) => "to the safe height".into(),
            _ => "force loop on".into(),
        }
    }
}

impl Widget for Badge {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let (bg, fg) = colours(self.phase);
        let style = Style::new().bg(bg).fg(fg).add_modifier(Modifier::BOLD);
        buf.set_style(area, style);
        let word = self.phase.map_or("…", ShownPhase::label);
        let detail = match self.time_in_s {
            Some(t) => format!("{} s · {}", fmt::num(t, 1), self.hint()),
            None => self.hint(),
        };
        // Big letters when there is room for them and a line under them, a row down
        // when there is a row to spare.
        let top = u16::from(area.height > big_text::HEIGHT + 1);
        let big = area.height > big_text::HEIGHT
            && big_text::render(
                word,
                Rect {
                    y: area.y + top,
                    height: big_text::HEIGHT,
                    ..area
                },
                buf,
                style,
            );
        let lines = if big {
            // The word again in plain text: a screen reader (or a test) reads this line.
            vec![Line::from(format!("{word} {detail}"))]
        } else {
            vec![Line::from(word), Line::from(detail)]
        };
        let y = if big {
            area.y + top + big_text::HEIGHT
        } else {
            area.y
        };
        let rest = Rect {
            y,
            height: area.height.saturating_sub(y - area.y),
            ..area
        };
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .alignment(Alignment::Center)
            .style(style)
            .render(rest, buf);
    }
}
