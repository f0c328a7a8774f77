//! Large letters for the phase badge: a 3×5 pixel font drawn with half blocks, so a
//! letter is 3 columns by 3 rows and can be read from across the cell.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;

/// Rows of a glyph, top first; bit 2 is the left pixel. Only the letters of the phase
/// names are drawn; any other character is a blank.
fn glyph(c: char) -> [u8; 5] {
    match c {
        'A' => [0b010, 0b101, 0b111, 0b101, 0b101],
        'C' => [0b011, 0b100, 0b100, 0b100, 0b011],
        'D' => [0b110, 0b101, 0b101, 0b101, 0b110],
        'E' => [0b111, 0b100, 0b110, 0b100, 0b111],
        'F' => [0b111, 0b100, 0b110, 0b100, 0b100],
        'G' => [0b011, 0b100, 0b101, 0b101, 0b011],
        'H' => [0b101, 0b101, 0b111, 0b101, 0b101],
        'I' => [0b111, 0b010, 0b010, 0b010, 0b111],
        'K' => [0b101, 0b101, 0b110, 0b101, 0b101],
        'L' => [0b100, 0b100, 0b100, 0b100, 0b111],
        'N' => [0b110, 0b101, 0b101, 0b101, 0b101],
        'O' => [0b010, 0b101, 0b101, 0b101, 0b010],
        'R' => [0b110, 0b101, 0b110, 0b101, 0b101],
        'T' => [0b111, 0b010, 0b010, 0b010, 0b010],
        'U' => [0b101, 0b101, 0b101, 0b101, 0b111],
        _ => [0; 5],
    }
}

/// Rows a line of big text takes.
pub const HEIGHT: u16 = 3;

/// Columns `text` takes: 3 per letter and 1 between letters.
pub fn width(text: &str) -> u16 {
    let n = text.chars().count() as u16;
    (4 * n).saturating_sub(1)
}

/// Draw `text` centred in the first three rows of `area`; false (and nothing drawn) if it
/// does not fit.
pub fn render(text: &str, area: Rect, buf: &mut Buffer, style: Style) -> bool {
    let w = width(text);
    if area.height < HEIGHT || area.width < w {
        return false;
    }
    let x0 = area.x + (area.width - w) / 2;
    for (i, c) in text.chars().enumerate() {
        let g = glyph(c);
        for col in 0..3u16 {
            let bit = 2 - col;
            for row in 0..HEIGHT {
                // Pixel rows 2·row and 2·row + 1; the sixth pixel row is blank.
                let px = |r: usize| g.get(r).is_some_and(|b| b >> bit & 1 == 1);
                let sym = match (px(2 * usize::from(row)), px(2 * usize::from(row) + 1)) {
                    (true, true) => "█",
                    (true, false) => "▀",
                    (false, true) => "▄",
                    (false, false) => " ",
                };
                let x = x0 + 4 * i as u16 + col;
                buf[(x, area.y + row)].set_symbol(sym).set_style(style);
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_an_h() {
        let area = Rect::new(0, 0, 3, 3);
        let mut buf = Buffer::empty(area);
        assert!(render("H", area, &mut buf, Style::new()));
        // H: 101 / 101 / 111 / 101 / 101 → rows (0,1) (2,3) (4,-).
        assert_eq!(buf, Buffer::with_lines(["█ █", "█▀█", "▀ ▀"]));
        assert!(!render("HH", area, &mut buf, Style::new()));
        assert_eq!(width("TRACKING"), 31);
    }
}
