//! The cursor: a vertical line drawn over a rendered time chart. The chart's plot area
//! is found from its axes' corner (`└` inside the border), so the shared chart widget
//! needs no change, and the column follows ratatui's braille mapping of x.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::symbols;

use crate::ui::view::time_chart::TimeWindow;

/// Where the plot of a chart rendered in `area` is: (left column, width, top row, axis row).
fn plot_area(buf: &Buffer, area: Rect) -> Option<(u16, u16, u16, u16)> {
    // Inside the border; the corner is the only `└` there.
    let inner = Rect {
        x: area.x + 1,
        y: area.y + 1,
        width: area.width.saturating_sub(2),
        height: area.height.saturating_sub(2),
    };
    for y in inner.top()..inner.bottom() {
        for x in inner.left()..inner.right() {
            if buf[(x, y)].symbol() == symbols::line::BOTTOM_LEFT {
                let left = x + 1;
                let width = inner.right().checked_sub(left).filter(|w| *w > 0)?;
                return Some((left, width, inner.top(), y));
            }
        }
    }
    None
}

/// The column of time `t_s` in a plot `width` cells wide: ratatui maps x to braille dots
/// `(t − t0)·(2w − 1)/span`, two dots a cell.
pub fn column(window: TimeWindow, width: u16, t_s: f64) -> Option<u16> {
    let span = window.span_s();
    if !(span > 0.0 && t_s >= window.t0_s && t_s <= window.t1_s) {
        return None;
    }
    let dots = f64::from(width) * 2.0 - 1.0;
    let dot = ((t_s - window.t0_s) * dots / span) as u16;
    Some((dot / 2).min(width.saturating_sub(1)))
}

/// Draws the cursor at `t_s` over the chart in `area`: `│` where the plot is blank, a
/// highlighted cell where a trace passes.
pub fn draw(buf: &mut Buffer, area: Rect, window: TimeWindow, t_s: f64) {
    let Some((left, width, top, axis)) = plot_area(buf, area) else {
        return;
    };
    let Some(col) = column(window, width, t_s) else {
        return;
    };
    let x = left + col;
    for y in top..axis {
        let cell = &mut buf[(x, y)];
        let blank = cell.symbol() == " " || cell.symbol() == "\u{2800}";
        if blank {
            cell.set_symbol(symbols::line::VERTICAL).set_fg(Color::White);
        } else {
            cell.set_bg(Color::DarkGray);
        }
    }
    buf[(x, axis)]
        .set_symbol(symbols::line::HORIZONTAL_UP)
        .set_fg(Color::White);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_follow_the_braille_mapping() {
        let w = TimeWindow {
            t0_s: 0.0,
            t1_s: 10.0,
        };
        assert_eq!(column(w, 50, 0.0), Some(0));
        assert_eq!(column(w, 50, 10.0), Some(49));
        // 5 s: dot 49.5 → 49, cell 24.
        assert_eq!(column(w, 50, 5.0), Some(24));
        assert_eq!(column(w, 50, 10.5), None);
        assert_eq!(column(TimeWindow { t0_s: 1.0, t1_s: 1.0 }, 50, 1.0), None);
        assert_eq!(column(w, 50, f64::NAN), None);
    }
}
