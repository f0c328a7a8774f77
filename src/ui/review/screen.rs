//! The whole review screen: the top view, a message line, the key line, and the help
//! over them when asked.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use super::keys::{self, KeyHelp};
use super::{Review, View};
use crate::event::Level;

impl Review {
    /// The keys of the screen up; the run view of a task run has the task key too.
    pub(crate) fn key_table(&self) -> Vec<KeyHelp> {
        match self.stack.last() {
            Some(View::Run(v)) => keys::run_table(self.run_task(&v.path).is_some()),
            _ => keys::table(self.screen()).to_vec(),
        }
    }
}

fn key(k: &str) -> Span<'static> {
    Span::styled(
        format!(" {k} "),
        Style::new()
            .bg(Color::Gray)
            .fg(Color::Black)
            .add_modifier(Modifier::BOLD),
    )
}

/// As many keys as the width holds, in the table's order; the help key always.
fn footer(table: &[KeyHelp], area: Rect, buf: &mut Buffer) {
    let width = usize::from(area.width);
    let cost = |k: &str, s: &str| k.chars().count() + s.chars().count() + 4;
    let reserve = cost("?", "help");
    let mut used = 0;
    let mut spans = Vec::new();
    for h in table.iter().filter(|h| h.keys != "?") {
        // The line has room for the first of a key's alternatives only.
        let k = h.keys.replace(" Space", "").replace(" Esc", "");
        if used + cost(&k, h.short) + reserve > width {
            break;
        }
        used += cost(&k, h.short);
        spans.push(key(&k));
        spans.push(Span::raw(format!(" {} ", h.short)));
    }
    spans.push(key("?"));
    spans.push(Span::raw(" help"));
    Paragraph::new(Line::from(spans)).render(area, buf);
}

impl Widget for &Review {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let [main, message, keys] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(1), Constraint::Length(1)]).areas(area);
        match self.stack.last() {
            None => self.render_list(main, buf),
            Some(View::Run(v)) => self.render_run(v, main, buf),
            Some(View::Compare(v)) => self.render_compare(v, main, buf),
        }
        if let Some((level, text)) = &self.message {
            let style = Style::new().fg(match level {
                Level::Debug | Level::Info => Color::Reset,
                Level::Warning => Color::Yellow,
                Level::Error | Level::Fatal => Color::Red,
            });
            Paragraph::new(Line::styled(format!(" {text}"), style)).render(message, buf);
        }
        let table = self.key_table();
        footer(&table, keys, buf);
        if self.help {
            super::help::Help { table: &table }.render(area, buf);
        }
    }
}
