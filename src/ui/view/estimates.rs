//! The estimator's state: k̂_e, x̂_e, the prediction error ε, and the window of Δx_e
//! within which the law still reaches contact and tracks (eq. 55, with k̂_e for k_e).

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
                let window = robustness::window_for(c.controller, self.gains, c.k_hat_n_per_m, c.f_d_n);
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
                ]
            }
        };
        Paragraph::new(lines).block(block).render(area, buf);
    }
}
