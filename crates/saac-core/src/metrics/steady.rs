//! The force error over a segment's steady window, the second half of `[settled, end]`,
//! kept streaming. The window's start moves on at half the pace of its end, so only the
//! periods from it on are kept: half the settled time, 8 bytes a period (an hour settled
//! at 200 Hz: 360,000 periods, 2.9 MB). It lives with the segmenter off the control
//! thread; an out-of-band sample empties it.

use std::collections::VecDeque;

/// Errors since the settling instant, as `(t − settled, |e_f|)` in f32: the time is exact
/// to well under half a period for a segment of hours, and `|e_f|` to 1e-7 of itself.
#[derive(Debug, Clone, Default)]
pub struct SteadyErrors {
    settled_s: f64,
    kept: VecDeque<(f32, f32)>,
}

/// The steady window and its figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steady {
    pub window_s: [f64; 2],
    pub periods: u64,
    pub mse_n2: Option<f64>,
    pub max_abs_error_n: Option<f64>,
}

impl SteadyErrors {
    /// A new stay inside the band, from `t_s`.
    pub fn restart(&mut self, t_s: f64) {
        self.settled_s = t_s;
        self.kept.clear();
    }

    pub fn clear(&mut self) {
        self.kept.clear();
    }

    /// A period of the stay; `slack_s` (half a period) keeps a period that sits on the
    /// window's start.
    pub fn push(&mut self, t_s: f64, err_n: f64, slack_s: f64) {
        if err_n.is_finite() {
            self.kept
                .push_back(((t_s - self.settled_s) as f32, err_n.abs() as f32));
        }
        // What lies before the window's start now will lie before it for good.
        let from = self.window_start_s(t_s) - slack_s;
        while self.kept.front().is_some_and(|(dt, _)| f64::from(*dt) < from) {
            self.kept.pop_front();
        }
    }

    /// Start of the window, relative to the settling instant, when the segment ends at `t_s`.
    fn window_start_s(&self, t_s: f64) -> f64 {
        0.5 * (t_s - self.settled_s)
    }

    /// The window `[½(settled + end), end]` and the error over it, the segment ending at `end_s`.
    pub fn figures(&self, end_s: f64, slack_s: f64) -> Steady {
        let from = self.window_start_s(end_s) - slack_s;
        let (mut n, mut sum_sq, mut max) = (0u64, 0.0f64, 0.0f64);
        for (dt, e) in &self.kept {
            if f64::from(*dt) >= from {
                let e = f64::from(*e);
                n += 1;
                sum_sq += e * e;
                max = max.max(e);
            }
        }
        Steady {
            window_s: [0.5 * (self.settled_s + end_s), end_s],
            periods: n,
            mse_n2: (n > 0).then(|| sum_sq / n as f64),
            max_abs_error_n: (n > 0).then_some(max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_second_half_of_the_stay() {
        let mut s = SteadyErrors::default();
        s.restart(2.0);
        // Settled at 2 s; errors at 2, 3, 4, 5, 6 s: 0.5, −1, 0.25, −0.5, 0.75.
        for (t, e) in [(2.0, 0.5), (3.0, -1.0), (4.0, 0.25), (5.0, -0.5), (6.0, 0.75)] {
            s.push(t, e, 0.0);
        }
        // Window [4, 6]: 0.25, 0.5, 0.75 → MSE (0.0625 + 0.25 + 0.5625)/3 = 0.291666…, max 0.75.
        let f = s.figures(6.0, 0.0);
        assert_eq!(f.window_s, [4.0, 6.0]);
        assert_eq!(f.periods, 3);
        assert!((f.mse_n2.unwrap() - 0.875 / 3.0).abs() < 1e-12);
        assert_eq!(f.max_abs_error_n, Some(0.75));
        // Only what can still fall in the window is kept: from 4 s on.
        assert_eq!(s.kept.len(), 3);
        // A new stay forgets the old one.
        s.restart(7.0);
        assert_eq!(s.figures(7.0, 0.0).periods, 0);
        assert_eq!(s.figures(7.0, 0.0).mse_n2, None);
    }
}
