//! The sweep's heat map: per controller, the chosen figure over the first axis
//! (columns) and the second (rows), the worst over the seeds and any further axes; as
//! text for the terminal, or as an SVG file.

use super::table::{worst, Figure};
use super::{Outcome, Plan};
use crate::cycle::ControllerKind;

/// One controller's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub controller: ControllerKind,
    pub columns: Vec<f64>,
    pub rows: Vec<f64>,
    /// `cells[row][column]`; `None`: some run of the cell gave no figure.
    pub cells: Vec<Vec<Option<f64>>>,
}

impl Grid {
    /// The lowest cell, as (row, column, value).
    pub fn best(&self) -> Option<(usize, usize, f64)> {
        let mut best: Option<(usize, usize, f64)> = None;
        for (r, row) in self.cells.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                if let Some(v) = v {
                    if best.is_none_or(|b| *v < b.2) {
                        best = Some((r, c, *v));
                    }
                }
            }
        }
        best
    }

    /// The range of the finite cells, for the colour scale.
    fn span(&self) -> Option<(f64, f64)> {
        let vals = self.cells.iter().flatten().flatten();
        let lo = vals.clone().copied().reduce(f64::min)?;
        let hi = vals.copied().reduce(f64::max)?;
        Some((lo, hi))
    }
}

/// The grids of a sweep, one a controller.
pub fn grids(plan: &Plan, rows: &[Outcome], figure: Figure) -> Vec<Grid> {
    let columns = plan.axes.first().map_or(vec![f64::NAN], |a| a.values.clone());
    let row_values = plan.axes.get(1).map_or(vec![f64::NAN], |a| a.values.clone());
    let at = |o: &Outcome, i: usize| o.values.get(i).copied();
    plan.controllers
        .iter()
        .map(|&controller| {
            let cells = row_values
                .iter()
                .map(|&rv| {
                    columns
                        .iter()
                        .map(|&cv| {
                            worst(
                                rows.iter()
                                    .filter(|o| o.controller == controller)
                                    .filter(|o| at(o, 0).is_none_or(|v| v == cv))
                                    .filter(|o| at(o, 1).is_none_or(|v| v == rv))
                                    .map(|o| figure.of(o)),
                            )
                        })
                        .collect()
                })
                .collect();
            Grid {
                controller,
                columns: columns.clone(),
                rows: row_values.clone(),
                cells,
            }
        })
        .collect()
}

/// Where `v` sits in `[lo, hi]`, 0 to 1, on a log scale when both ends are > 0 (MSEs
/// span decades).
fn level(v: f64, lo: f64, hi: f64) -> f64 {
    let (v, lo, hi) = if lo > 0.0 {
        (v.ln(), lo.ln(), hi.ln())
    } else {
        (v, lo, hi)
    };
    if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

const SHADES: [char; 4] = ['░', '▒', '▓', '█'];

/// A cell's value in 8 columns: plain from 0.01 to 9999, else in e-notation.
fn short(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (0.01..10_000.0).contains(&a) {
        let s = format!("{v:.4}");
        s.chars()
            .take(8)
            .collect::<String>()
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.2e}")
    }
}

fn axis_name(plan: &Plan, i: usize) -> &str {
    plan.axes.get(i).map_or("-", |a| a.name.as_str())
}

fn seeds_text(plan: &Plan) -> String {
    match plan.seeds.as_slice() {
        [one] => format!("seed {one}"),
        many => format!("worst of {} seeds", many.len()),
    }
}

/// The heat maps as text: a shade (░ best … █ worst) and the value in each cell, `✗`
/// where a run failed, `*` on the best.
pub fn text(plan: &Plan, grids: &[Grid], figure: Figure) -> String {
    let mut s = String::new();
    for g in grids {
        s.push_str(&format!(
            "{} · {} ({}) · rows {}, columns {}\n",
            g.controller.name().to_uppercase(),
            figure.name(),
            seeds_text(plan),
            axis_name(plan, 1),
            axis_name(plan, 0),
        ));
        let span = g.span();
        let best = g.best();
        s.push_str(&format!("{:>10} ", ""));
        for c in &g.columns {
            s.push_str(&format!("{:>11}", format!("{c:.4}")));
        }
        s.push('\n');
        for (r, rv) in g.rows.iter().enumerate() {
            s.push_str(&format!("{:>10} ", format!("{rv:.4}")));
            for (c, v) in g.cells[r].iter().enumerate() {
                let mark = if best.is_some_and(|b| (b.0, b.1) == (r, c)) {
                    '*'
                } else {
                    ' '
                };
                match (v, span) {
                    (Some(v), Some((lo, hi))) => {
                        let i = (level(*v, lo, hi) * 3.999) as usize;
                        s.push_str(&format!(" {}{}{:>8}", SHADES[i.min(3)], mark, short(*v)));
                    }
                    _ => s.push_str(&format!(" {}{}{:>8}", '✗', mark, "failed")),
                }
            }
            s.push('\n');
        }
        if let Some((r, c, v)) = best {
            let mut at = format!("{} = {}", axis_name(plan, 0), g.columns[c]);
            if plan.axes.len() > 1 {
                at.push_str(&format!(", {} = {}", axis_name(plan, 1), g.rows[r]));
            }
            s.push_str(&format!("best: {at}: {} {v:.4e}\n", figure.name()));
        } else {
            s.push_str("best: none (every cell failed)\n");
        }
        s.push('\n');
    }
    s
}

/// A colour from green (best) through yellow to red (worst), as `#rrggbb`.
fn colour(t: f64) -> String {
    let (r, g) = if t < 0.5 {
        (2.0 * t, 1.0)
    } else {
        (1.0, 2.0 * (1.0 - t))
    };
    let byte = |x: f64| (55.0 + 200.0 * x).round() as u8;
    format!("#{:02x}{:02x}{:02x}", byte(r), byte(g), 60)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The heat maps as one SVG document, the grids one under another.
pub fn svg(plan: &Plan, grids: &[Grid], figure: Figure) -> String {
    const CW: usize = 64;
    const CH: usize = 28;
    const LEFT: usize = 90;
    const TOP: usize = 50;
    let cols = grids.first().map_or(1, |g| g.columns.len());
    let rows = grids.first().map_or(1, |g| g.rows.len());
    let block_h = TOP + rows * CH + 40;
    let width = LEFT + cols * CW + 20;
    let height = block_h * grids.len().max(1);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         font-family=\"sans-serif\" font-size=\"11\">\n"
    );
    for (k, g) in grids.iter().enumerate() {
        let y0 = k * block_h;
        s.push_str(&format!(
            "<text x=\"8\" y=\"{}\" font-size=\"13\" font-weight=\"bold\">{} · {} ({}) on {}</text>\n",
            y0 + 18,
            g.controller.name().to_uppercase(),
            esc(figure.name()),
            esc(&seeds_text(plan)),
            esc(&plan.profile.name),
        ));
        s.push_str(&format!(
            "<text x=\"{}\" y=\"{}\">{}</text>\n<text x=\"8\" y=\"{}\">{}</text>\n",
            LEFT,
            y0 + 36,
            esc(axis_name(plan, 0)),
            y0 + TOP - 4,
            esc(axis_name(plan, 1)),
        ));
        let span = g.span();
        let best = g.best();
        for (c, cv) in g.columns.iter().enumerate() {
            s.push_str(&format!(
                "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{cv:.4}</text>\n",
                LEFT + c * CW + CW / 2,
                y0 + TOP + rows * CH + 14,
            ));
        }
        for (r, rv) in g.rows.iter().enumerate() {
            let y = y0 + TOP + r * CH;
            s.push_str(&format!(
                "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{rv:.4}</text>\n",
                LEFT - 6,
                y + CH / 2 + 4
            ));
            for (c, v) in g.cells[r].iter().enumerate() {
                let x = LEFT + c * CW;
                let (fill, label) = match (v, span) {
                    (Some(v), Some((lo, hi))) => (colour(level(*v, lo, hi)), short(*v)),
                    _ => ("#9a9a9a".to_string(), "failed".to_string()),
                };
                let stroke = if best.is_some_and(|b| (b.0, b.1) == (r, c)) {
                    " stroke=\"#000\" stroke-width=\"2\""
                } else {
                    ""
                };
                s.push_str(&format!(
                    "<rect x=\"{x}\" y=\"{y}\" width=\"{CW}\" height=\"{CH}\" fill=\"{fill}\"{stroke}/>\n\
                     <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{label}</text>\n",
                    x + CW / 2,
                    y + CH / 2 + 4
                ));
            }
        }
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_and_colours() {
        assert_eq!(level(1e-4, 1e-4, 1e-2), 0.0);
        assert!((level(1e-3, 1e-4, 1e-2) - 0.5).abs() < 1e-12);
        assert_eq!(level(1e-2, 1e-4, 1e-2), 1.0);
        assert_eq!(colour(0.0), "#37ff3c");
        assert_eq!(colour(1.0), "#ff373c");
        let g = Grid {
            controller: ControllerKind::Saac,
            columns: vec![1.0, 2.0],
            rows: vec![0.0],
            cells: vec![vec![Some(3.0), None]],
        };
        assert_eq!(g.best(), Some((0, 0, 3.0)));
        assert_eq!(short(2.84), "2.8400");
        assert_eq!(short(0.465), "0.4650");
        assert_eq!(short(1234.5678), "1234.567");
        assert_eq!(short(3.97e-5), "3.97e-5");
    }
}
