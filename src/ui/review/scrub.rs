//! The run view's cursor and time window: a period index and the span the charts show.
//! Pure state over the run's periods, so every key's effect is checked without a screen.

use crate::cycle::Cycle;
use crate::ui::view::time_chart::TimeWindow;

/// The narrowest window, in periods.
const MIN_SPAN_PERIODS: f64 = 50.0;
/// An arrow moves the cursor by this fraction of the window.
const STEP_FRACTION: f64 = 0.01;
/// `+` and `-` step the window through round spans: 1, 2, 5 × 10ᵏ s.
fn next_span(span_s: f64, zoom_in: bool) -> f64 {
    let mut spans = (-2..=7).flat_map(|k| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(k)));
    if zoom_in {
        spans.rfind(|s| *s < span_s * (1.0 - 1e-9)).unwrap_or(span_s)
    } else {
        spans.find(|s| *s > span_s * (1.0 + 1e-9)).unwrap_or(span_s)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scrub {
    /// Index of the period under the cursor.
    pub cursor: usize,
    pub window: TimeWindow,
    /// The window is the whole run (and grows with it while it loads).
    pub whole: bool,
}

/// The period nearest to `t_s` (the first or last one beyond the ends).
fn nearest(cycles: &[Cycle], t_s: f64) -> usize {
    let i = cycles.partition_point(|c| c.t_s < t_s);
    match (i.checked_sub(1).and_then(|j| cycles.get(j)), cycles.get(i)) {
        (Some(before), Some(after)) if t_s - before.t_s <= after.t_s - t_s => i - 1,
        (_, Some(_)) => i,
        _ => cycles.len().saturating_sub(1),
    }
}

/// `v` within `[lo, hi]`; `lo` if the bounds are crossed or not numbers (`f64::clamp`
/// would panic, and a damaged log can have any times).
fn within(v: f64, lo: f64, hi: f64) -> f64 {
    if lo <= hi {
        v.max(lo).min(hi)
    } else {
        lo
    }
}

impl Scrub {
    pub fn new(extent: (f64, f64)) -> Scrub {
        Scrub {
            cursor: 0,
            window: TimeWindow {
                t0_s: extent.0,
                t1_s: extent.1,
            },
            whole: true,
        }
    }

    pub fn cursor_t_s(&self, cycles: &[Cycle]) -> Option<f64> {
        cycles.get(self.cursor).map(|c| c.t_s)
    }

    /// Keeps the state valid for the run as it is now: the cursor on a period, the
    /// window inside the run (the whole of it if asked), the cursor inside the window.
    pub fn settle(&mut self, cycles: &[Cycle], extent: (f64, f64), period_s: f64) {
        self.cursor = self.cursor.min(cycles.len().saturating_sub(1));
        let (e0, e1) = extent;
        let full = (e1 - e0).max(0.0);
        if self.whole {
            self.window = TimeWindow { t0_s: e0, t1_s: e1 };
            return;
        }
        let span = within(self.window.span_s(), self.min_span(period_s).min(full), full);
        let mut t0 = self.window.t0_s;
        if let Some(t) = self.cursor_t_s(cycles).filter(|t| t.is_finite()) {
            if t < t0 {
                t0 = t;
            } else if t > t0 + span {
                t0 = t - span;
            }
        }
        let t0 = within(t0, e0, e1 - span);
        self.window = TimeWindow {
            t0_s: t0,
            t1_s: t0 + span,
        };
        if span >= full {
            self.whole = true;
        }
    }

    fn min_span(&self, period_s: f64) -> f64 {
        MIN_SPAN_PERIODS * period_s
    }

    /// The cursor by `periods` (±).
    pub fn by_periods(&mut self, cycles: &[Cycle], periods: isize) {
        let last = cycles.len().saturating_sub(1) as isize;
        self.cursor = (self.cursor as isize + periods).clamp(0, last.max(0)) as usize;
    }

    /// The cursor by a time (±), at least one period.
    pub fn by_time(&mut self, cycles: &[Cycle], dt_s: f64) {
        let Some(t) = self.cursor_t_s(cycles) else {
            return;
        };
        let to = nearest(cycles, t + dt_s);
        let to = if dt_s > 0.0 {
            to.max(self.cursor + 1)
        } else if dt_s < 0.0 {
            to.min(self.cursor.saturating_sub(1))
        } else {
            to
        };
        self.cursor = to.min(cycles.len().saturating_sub(1));
    }

    /// Arrows: a hundredth of the window.
    pub fn step(&mut self, cycles: &[Cycle], dir: f64) {
        self.by_time(cycles, dir * STEP_FRACTION * self.window.span_s());
    }

    /// Page keys: the window and the cursor move by one window.
    pub fn page(&mut self, cycles: &[Cycle], dir: f64) {
        let d = dir * self.window.span_s();
        if self.whole {
            // The whole run is in view: a page is its end.
            self.cursor = if dir > 0.0 {
                cycles.len().saturating_sub(1)
            } else {
                0
            };
            return;
        }
        self.window.t0_s += d;
        self.window.t1_s += d;
        self.by_time(cycles, d);
    }

    pub fn home(&mut self) {
        self.cursor = 0;
    }

    pub fn end(&mut self, cycles: &[Cycle]) {
        self.cursor = cycles.len().saturating_sub(1);
    }

    /// The next round span in or out; the cursor keeps its place on the screen.
    pub fn zoom(&mut self, cycles: &[Cycle], extent: (f64, f64), period_s: f64, zoom_in: bool) {
        let full = (extent.1 - extent.0).max(0.0);
        let span = self.window.span_s();
        let new_span = within(next_span(span, zoom_in), self.min_span(period_s).min(full), full);
        let t = self.cursor_t_s(cycles).unwrap_or(self.window.t0_s);
        let frac = if span > 0.0 {
            ((t - self.window.t0_s) / span).clamp(0.0, 1.0)
        } else {
            0.5
        };
        self.whole = new_span >= full;
        self.window = TimeWindow {
            t0_s: t - frac * new_span,
            t1_s: t - frac * new_span + new_span,
        };
        self.settle(cycles, extent, period_s);
    }

    pub fn whole_run(&mut self) {
        self.whole = true;
    }

    /// The cursor to a period, the window centred on it if it was out of view.
    pub fn jump(&mut self, cycles: &[Cycle], index: usize) {
        self.cursor = index.min(cycles.len().saturating_sub(1));
        let Some(t) = self.cursor_t_s(cycles) else {
            return;
        };
        if !self.whole && !(self.window.t0_s..=self.window.t1_s).contains(&t) {
            let half = 0.5 * self.window.span_s();
            self.window = TimeWindow {
                t0_s: t - half,
                t1_s: t + half,
            };
        }
    }

    /// The window to `[t0, t1]`, the cursor to `index`.
    pub fn show(&mut self, cycles: &[Cycle], t0_s: f64, t1_s: f64, index: usize) {
        self.whole = false;
        self.window = TimeWindow { t0_s, t1_s };
        self.cursor = index.min(cycles.len().saturating_sub(1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.005;

    fn run(n: u64) -> Vec<Cycle> {
        (0..n)
            .map(|n| Cycle {
                n,
                t_s: n as f64 * T,
                ..Cycle::default()
            })
            .collect()
    }

    fn extent(c: &[Cycle]) -> (f64, f64) {
        (0.0, c.last().unwrap().t_s)
    }

    #[test]
    fn arrows_step_a_hundredth_of_the_window_and_at_least_a_period() {
        let c = run(2001); // 0 … 10 s
        let mut s = Scrub::new(extent(&c));
        s.step(&c, 1.0); // 1 % of 10 s = 0.1 s = 20 periods
        assert_eq!(s.cursor, 20);
        s.step(&c, -1.0);
        assert_eq!(s.cursor, 0);
        s.step(&c, -1.0);
        assert_eq!(s.cursor, 0, "stops at the start");
        s.by_periods(&c, 3);
        assert_eq!(s.cursor, 3);
        // Zoomed to the narrowest window (50 periods), 1 % is less than a period: one.
        for _ in 0..20 {
            s.zoom(&c, extent(&c), T, true);
        }
        assert!((s.window.span_s() - 50.0 * T).abs() < 1e-9);
        s.step(&c, 1.0);
        assert_eq!(s.cursor, 4);
        s.step(&c, -1.0);
        assert_eq!(s.cursor, 3);
        s.end(&c);
        s.settle(&c, extent(&c), T);
        assert_eq!(s.cursor, 2000);
        assert!(
            (s.window.t1_s - 10.0).abs() < 1e-9,
            "the window follows the cursor"
        );
    }

    #[test]
    fn zoom_keeps_the_cursor_in_place_and_stays_in_the_run() {
        let c = run(2001);
        let e = extent(&c);
        let mut s = Scrub::new(e);
        s.jump(&c, 500); // 2.5 s, a quarter of the way
        s.zoom(&c, e, T, true);
        assert!(!s.whole);
        assert!((s.window.span_s() - 5.0).abs() < 1e-9);
        // At a quarter of the window before, at a quarter after: 2.5 − 1.25.
        assert!((s.window.t0_s - 1.25).abs() < 1e-9, "{:?}", s.window);
        s.zoom(&c, e, T, false);
        assert!(s.whole);
        assert_eq!(
            s.window,
            TimeWindow {
                t0_s: 0.0,
                t1_s: 10.0
            }
        );
        // Near the start a zoom does not put the window before the run.
        s.home();
        s.zoom(&c, e, T, true);
        s.zoom(&c, e, T, true);
        assert_eq!(s.window.t0_s, 0.0);
        assert!((s.window.t1_s - 2.0).abs() < 1e-9, "10 → 5 → 2 s");
    }

    #[test]
    fn zoom_steps_are_round() {
        assert_eq!(next_span(3600.0, true), 2000.0);
        assert_eq!(next_span(2000.0, true), 1000.0);
        assert_eq!(next_span(10.0, true), 5.0);
        assert_eq!(next_span(5.0, false), 10.0);
        assert_eq!(next_span(7.3, false), 10.0);
        assert!((next_span(0.5, true) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn pages_move_by_a_window() {
        let c = run(2001);
        let e = extent(&c);
        let mut s = Scrub::new(e);
        s.zoom(&c, e, T, true);
        s.zoom(&c, e, T, true); // 2 s
        s.page(&c, 1.0);
        s.settle(&c, e, T);
        assert_eq!(s.cursor, 400);
        assert!((s.window.t0_s - 2.0).abs() < 1e-9);
        s.page(&c, -1.0);
        s.page(&c, -1.0);
        s.settle(&c, e, T);
        assert_eq!((s.cursor, s.window.t0_s), (0, 0.0));
    }

    #[test]
    fn jumps_bring_the_period_into_view() {
        let c = run(2001);
        let e = extent(&c);
        let mut s = Scrub::new(e);
        s.show(&c, 0.0, 1.0, 0);
        s.jump(&c, 1600); // 8 s
        assert_eq!(s.cursor, 1600);
        assert!(s.window.t0_s <= 8.0 && 8.0 <= s.window.t1_s);
        assert!((s.window.span_s() - 1.0).abs() < 1e-9);
        // An empty run: nothing moves, nothing panics.
        let mut s = Scrub::new((0.0, 0.0));
        s.step(&[], 1.0);
        s.page(&[], 1.0);
        s.zoom(&[], (0.0, 0.0), T, true);
        s.settle(&[], (0.0, 0.0), T);
        assert_eq!(s.cursor, 0);
    }
}
