//! A polishing path seen from above: the strokes, the force error where the tool has
//! pressed (symbol and colour by size, so it reads without colour too) and the tool.
//! Shared by the live console and the review.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::fmt;
use crate::task::error_map::ErrorMap;
use crate::task::path::Stroke;

/// A terminal cell is about twice as tall as it is wide; the map keeps the part's shape.
const CELL_ASPECT: f64 = 2.0;

pub struct PathMap<'a> {
    pub title: String,
    pub strokes: &'a [Stroke],
    pub map: &'a ErrorMap,
    /// The tool's lateral position, if it is to be shown.
    pub tool_m: Option<[f64; 2]>,
    /// |e_f| up to this is "in band", up to twice it "near", beyond "out", N.
    pub band_n: f64,
}

/// A force for the legend: two decimals at most, trailing zeros dropped (0.5, 1, 0.75).
fn short(v: f64) -> String {
    if !v.is_finite() {
        return fmt::num(v, 0);
    }
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// How large an error is against the band.
fn level(err_n: f64, band_n: f64) -> (&'static str, Color) {
    if err_n <= band_n {
        ("▒", Color::Green)
    } else if err_n <= 2.0 * band_n {
        ("▓", Color::Yellow)
    } else {
        ("█", Color::Red)
    }
}

/// World to screen: the map's rectangle fitted into `cols × rows`, centred.
struct Fit {
    lo_m: [f64; 2],
    col_m: f64,
    off: [f64; 2],
    cols: usize,
    rows: usize,
}

impl Fit {
    fn new(lo_m: [f64; 2], hi_m: [f64; 2], cols: usize, rows: usize) -> Fit {
        let w = hi_m[0] - lo_m[0];
        let h = hi_m[1] - lo_m[1];
        let col_m = (w / cols as f64).max(h / (rows as f64 * CELL_ASPECT)).max(1e-9);
        let off = [
            (cols as f64 - w / col_m) / 2.0,
            (rows as f64 - h / (col_m * CELL_ASPECT)) / 2.0,
        ];
        Fit {
            lo_m,
            col_m,
            off,
            cols,
            rows,
        }
    }

    /// Column and row (row 0 at the top, so +y is up).
    fn cell(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let c = (p[0] - self.lo_m[0]) / self.col_m + self.off[0];
        let r = (p[1] - self.lo_m[1]) / (self.col_m * CELL_ASPECT) + self.off[1];
        if !(c.is_finite() && r.is_finite()) {
            return None;
        }
        // The far edge belongs to the last cell.
        let (c, r) = (
            c.floor().min(self.cols as f64 - 1.0),
            r.floor().min(self.rows as f64 - 1.0),
        );
        (c >= 0.0 && r >= 0.0).then(|| (c as usize, self.rows - 1 - r as usize))
    }
}

/// What each screen cell shows: whether the path crosses it, and the largest error on it.
struct Grid {
    cols: usize,
    path: Vec<bool>,
    err_n: Vec<Option<f64>>,
}

impl Grid {
    fn new(cols: usize, rows: usize) -> Grid {
        Grid {
            cols,
            path: vec![false; cols * rows],
            err_n: vec![None; cols * rows],
        }
    }

    /// Keeps the largest error a cell has been given.
    fn raise(&mut self, i: usize, err_n: f64) {
        self.err_n[i] = Some(self.err_n[i].map_or(err_n, |o: f64| o.max(err_n)));
    }
}

impl PathMap<'_> {
    /// Strokes sampled at a quarter of a column, so none skips a cell.
    fn trace_strokes(&self, fit: &Fit, grid: &mut Grid) {
        for s in self.strokes {
            let n = ((s.length_m() / (fit.col_m / 4.0)).ceil() as usize).clamp(1, 100_000);
            for k in 0..=n {
                if let Some((c, r)) = fit.cell(s.at(s.length_m() * k as f64 / n as f64)) {
                    grid.path[r * grid.cols + c] = true;
                }
            }
        }
    }

    /// A map cell may span several screen cells: it colours those of them on a stroke,
    /// and always the one at its centre (a path without a plan has no strokes).
    fn mark_errors(&self, fit: &Fit, grid: &mut Grid) {
        let (nx, ny) = self.map.size();
        let (lo, hi) = (self.map.lo_m(), self.map.hi_m());
        // A hair inside the cell, so that its edges do not spill into the next screen cell.
        let inset = 1.0 - 1e-9;
        let half = [
            inset * (hi[0] - lo[0]) / (2 * nx) as f64,
            inset * (hi[1] - lo[1]) / (2 * ny) as f64,
        ];
        let cols = grid.cols;
        for (ix, iy, cell) in self.map.filled() {
            let Some(e) = cell.mean_abs_n() else { continue };
            let m = self.map.centre_m(ix, iy);
            if let Some((c, r)) = fit.cell(m) {
                grid.raise(r * cols + c, e);
                grid.path[r * cols + c] = true;
            }
            let corners = (
                fit.cell([m[0] - half[0], m[1] + half[1]]),
                fit.cell([m[0] + half[0], m[1] - half[1]]),
            );
            if let (Some((c0, r0)), Some((c1, r1))) = corners {
                for r in r0..=r1 {
                    for c in c0..=c1 {
                        let i = r * cols + c;
                        if grid.path[i] {
                            grid.raise(i, e);
                        }
                    }
                }
            }
        }
    }

    fn draw_grid(&self, grid: &Grid, rows: usize, inner: Rect, buf: &mut Buffer) {
        for r in 0..rows {
            for c in 0..grid.cols {
                let i = r * grid.cols + c;
                let (sym, style) = match grid.err_n[i] {
                    Some(e) => {
                        let (s, colour) = level(e, self.band_n);
                        (s, Style::new().fg(colour))
                    }
                    None if grid.path[i] => ("·", Style::new().fg(Color::DarkGray)),
                    None => continue,
                };
                buf[(inner.x + c as u16, inner.y + r as u16)]
                    .set_symbol(sym)
                    .set_style(style);
            }
        }
    }

    fn draw_tool(&self, fit: &Fit, inner: Rect, buf: &mut Buffer) {
        if let Some((c, r)) = self.tool_m.and_then(|p| fit.cell(p)) {
            buf[(inner.x + c as u16, inner.y + r as u16)]
                .set_symbol("◆")
                .set_style(Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD));
        }
    }

    /// On the inner area's last row.
    fn draw_legend(&self, inner: Rect, buf: &mut Buffer) {
        let b = self.band_n;
        let legend = Line::from(vec![
            Span::styled("▒", Style::new().fg(Color::Green)),
            Span::raw(format!("≤{} ", short(b))),
            Span::styled("▓", Style::new().fg(Color::Yellow)),
            Span::raw(format!("≤{} ", short(2.0 * b))),
            Span::styled("█", Style::new().fg(Color::Red)),
            Span::raw(format!(">{} N ", short(2.0 * b))),
            Span::styled("◆", Style::new().fg(Color::Cyan)),
            Span::raw("tool"),
        ]);
        let at = Rect::new(inner.x, inner.y + inner.height - 1, inner.width, 1);
        Paragraph::new(legend)
            .style(Style::new().fg(Color::Gray))
            .render(at, buf);
    }
}

impl Widget for PathMap<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let block = Block::bordered().title(self.title.clone());
        let inner = block.inner(area);
        block.render(area, buf);
        if inner.width < 4 || inner.height < 2 {
            return;
        }
        let legend_h = u16::from(inner.height >= 3);
        let (cols, rows) = (inner.width as usize, (inner.height - legend_h) as usize);
        let fit = Fit::new(self.map.lo_m(), self.map.hi_m(), cols, rows);
        let mut grid = Grid::new(cols, rows);
        self.trace_strokes(&fit, &mut grid);
        self.mark_errors(&fit, &mut grid);
        self.draw_grid(&grid, rows, inner, buf);
        self.draw_tool(&fit, inner, buf);
        if legend_h == 1 {
            self.draw_legend(inner, buf);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(buf: &Buffer) -> Vec<String> {
        (0..buf.area.height)
            .map(|y| (0..buf.area.width).map(|x| buf[(x, y)].symbol()).collect())
            .collect()
    }

    #[test]
    fn a_line_with_an_error_gradient_by_hand() {
        // An 80 mm line drawn 16 columns wide: 5 mm a column. Errors of 0.2, 0.8 and 2 N
        // against a 0.5 N band land in columns 0, 8 and 15 as in, near and out of band.
        let line = [Stroke {
            from_m: [0.0, 0.0],
            to_m: [0.08, 0.0],
            pass: Some(0),
        }];
        let mut map = ErrorMap::new([0.0, 0.0], [0.08, 0.0], 16, 1);
        map.push([0.001, 0.0], 0.2);
        map.push([0.042, 0.0], 0.8);
        map.push([0.079, 0.0], 2.0);
        let mut buf = Buffer::empty(Rect::new(0, 0, 18, 5));
        PathMap {
            title: " path ".into(),
            strokes: &line,
            map: &map,
            tool_m: Some([0.02, 0.0]),
            band_n: 0.5,
        }
        .render(buf.area, &mut buf);
        let t = text(&buf);
        // 3 rows inside, a legend on the last: the line is on the middle row of the two left.
        let row: String = t[1].chars().skip(1).take(16).collect();
        let row2: String = t[2].chars().skip(1).take(16).collect();
        let drawn = if row.contains('·') { row } else { row2 };
        assert_eq!(drawn, "▒···◆···▓······█", "{t:#?}");
        assert!(t[3].starts_with("│▒≤0.5 ▓≤1 █>1 N"), "{t:#?}");
    }

    #[test]
    fn a_coarse_map_on_a_wide_screen_has_no_gaps() {
        // 4 cells of 20 mm over an 80 mm line on 16 columns (5 mm each): every column of
        // the line is coloured, 4 by each cell.
        let line = [Stroke {
            from_m: [0.0, 0.0],
            to_m: [0.08, 0.0],
            pass: Some(0),
        }];
        let mut map = ErrorMap::new([0.0, 0.0], [0.08, 0.0], 4, 1);
        for (x, e) in [(0.01, 0.1), (0.03, 0.7), (0.05, 0.1), (0.07, 3.0)] {
            map.push([x, 0.0], e);
        }
        let mut buf = Buffer::empty(Rect::new(0, 0, 18, 5));
        PathMap {
            title: String::new(),
            strokes: &line,
            map: &map,
            tool_m: None,
            band_n: 0.5,
        }
        .render(buf.area, &mut buf);
        let t = text(&buf);
        let drawn: Vec<String> = t[1..3]
            .iter()
            .map(|r| r.chars().skip(1).take(16).collect())
            .collect();
        assert!(drawn.contains(&"▒▒▒▒▓▓▓▓▒▒▒▒████".to_string()), "{t:#?}");
    }

    #[test]
    fn nonsense_input_draws_without_panicking() {
        let map = ErrorMap::new([f64::NAN, 0.0], [f64::INFINITY, 0.0], 4, 4);
        let bad = [Stroke {
            from_m: [f64::NAN, 0.0],
            to_m: [1e300, -1e300],
            pass: None,
        }];
        for (w, h) in [(1, 1), (3, 3), (5, 2), (30, 10)] {
            let mut buf = Buffer::empty(Rect::new(0, 0, w, h));
            PathMap {
                title: String::new(),
                strokes: &bad,
                map: &map,
                tool_m: Some([f64::NAN, 0.0]),
                band_n: f64::NAN,
            }
            .render(buf.area, &mut buf);
        }
    }
}
