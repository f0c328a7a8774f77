//! The estimator's state: k̂_e, x̂_e, the prediction error ε, and the window of
//! Δx_e = x_e − x̂_e of eq. 55 (with k̂_e for k_e and the k_p in force). That window is
//! for estimates that stay where they are: a sweep over Δx_e (docs/robustness.md) found
//! a frozen law's contact limit at its lower end, to the closed form, and the adaptive
//! laws tracking 10 times beyond it, so the panel says so.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::fmt;
use crate::control::robustness;
use crate::cycle::Cycle;
use crate::profile::Gains;

pub struct Estimates<'a> {
    pub latest: Option<&'a Cycle>,
    pub gains: &'a Gains,
    /// Room for the longer note under the window.
    pub wide: bool,
}

fn row(name: &'static str, value: String) -> Line<'static> {
    Line::from(vec![
        Span::styled(fmt::pad(name, 6), Style::new().fg(Color::Gray)),
        Span::raw(value),
    ])
}

impl Widget for Estimates<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let block = Block::bordered().title(" estimates ");
        let lines = match self.latest {
            None => vec![Line::from("no data yet")],
            Some(c) => {
                // The k_p of the period (the phase schedule's), where the log has it.
                let mut g = *self.gains;
                if c.k_p.is_finite() {
                    g.k_p = c.k_p;
                }
                let window = robustness::window_for(c.controller, &g, c.k_hat_n_per_m, c.f_d_n);
                let win = match window {
                    Some((lo, hi)) => {
                        format!("({}, {}) mm", fmt::signed(lo * 1e3, 1), fmt::signed(hi * 1e3, 1))
                    }
                    None => "— (AC adapts nothing)".into(),
                };
                vec![
                    row("k̂_e", format!("{} N/m", fmt::num(c.k_hat_n_per_m, 0))),
                    row("x̂_e", format!("{} mm", fmt::num(c.x_hat_m * 1e3, 2))),
                    row("ε", format!("{} N", fmt::signed(c.eps_n, 3))),
                    row("Δx_e", win),
                    row(
                        "",
                        if self.wide {
                            "eq. 55 for frozen k̂, x̂; Δx_e = x_e − x̂_e".into()
                        } else {
                            "for frozen k̂, x̂".into()
                        },
                    ),
                ]
            }
        };
        Paragraph::new(lines).block(block).render(area, buf);
    }
}
