//! A chart of signals over a time window, drawn with braille lines. It takes a slice of
//! cycles and a window, not the live history, so that review of a logged run draws the
//! same charts. Each series is thinned to a minimum and a maximum per braille column
//! before drawing: the picture is the same (spikes are kept) at a fraction of the cost.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Widget};

use crate::cycle::Cycle;

/// The time span a chart shows, s of control time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeWindow {
    pub t0_s: f64,
    pub t1_s: f64,
}

impl TimeWindow {
    /// A live window: `span_s` ending at the newest period, or `[0, span]` before the run
    /// has lasted that long, so that the trace grows from the left.
    pub fn ending_at(t_end_s: f64, span_s: f64) -> Self {
        let t1_s = if t_end_s.is_finite() {
            t_end_s.max(span_s)
        } else {
            span_s
        };
        TimeWindow {
            t0_s: t1_s - span_s,
            t1_s,
        }
    }

    pub fn span_s(&self) -> f64 {
        self.t1_s - self.t0_s
    }
}

/// One line of a chart.
#[derive(Clone, Copy)]
pub struct Series<'a> {
    pub label: &'a str,
    pub color: Color,
    pub value: &'a dyn Fn(&Cycle) -> f64,
    /// Only the first of several series with the same label goes into the legend.
    pub in_legend: bool,
    /// Whether the y range is made to hold this series; a series that does not (an
    /// estimate far off while it converges) is drawn only where it falls inside.
    pub sets_range: bool,
}

pub struct TimeChart<'a> {
    pub title: &'a str,
    /// Extra words after the legend (a pause, the zoom).
    pub note: Option<&'a str>,
    pub cycles: &'a [Cycle],
    pub window: TimeWindow,
    pub series: &'a [Series<'a>],
    /// Factor from the signal's SI unit to the axis unit (1e3 for mm).
    pub scale: f64,
    pub unit: &'static str,
    /// Values the y range always holds (in axis units), e.g. 0 N.
    pub include: &'a [f64],
    /// Smallest y span, in axis units, so that noise is not blown up to full height.
    pub min_span: f64,
}

/// The extremes of one bucket of a series, with the order they came in.
struct Bucket {
    index: usize,
    lo: (f64, f64),
    lo_at: usize,
    hi: (f64, f64),
    hi_at: usize,
}

impl Bucket {
    fn flush(&self, out: &mut Vec<(f64, f64)>) {
        match self.lo_at.cmp(&self.hi_at) {
            std::cmp::Ordering::Equal => out.push(self.lo),
            std::cmp::Ordering::Less => out.extend([self.lo, self.hi]),
            std::cmp::Ordering::Greater => out.extend([self.hi, self.lo]),
        }
    }
}

/// Min and max of `value` per bucket of the window, in time order within each bucket;
/// non-finite samples are left out.
pub fn thin(
    cycles: &[Cycle],
    w: TimeWindow,
    buckets: usize,
    value: &dyn Fn(&Cycle) -> f64,
    scale: f64,
) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let span = w.span_s();
    if span.is_nan() || span <= 0.0 || buckets == 0 {
        return out;
    }
    let mut cur: Option<Bucket> = None;
    for (i, c) in cycles.iter().enumerate() {
        let v = value(c) * scale;
        if !v.is_finite() || !c.t_s.is_finite() {
            continue;
        }
        // `as` saturates: a time before the window goes to bucket 0.
        let index = (((c.t_s - w.t0_s) / span * buckets as f64) as usize).min(buckets - 1);
        let p = (c.t_s, v);
        match &mut cur {
            Some(b) if b.index == index => {
                if v < b.lo.1 {
                    b.lo = p;
                    b.lo_at = i;
                }
                if v > b.hi.1 {
                    b.hi = p;
                    b.hi_at = i;
                }
            }
            _ => {
                if let Some(b) = &cur {
                    b.flush(&mut out);
                }
                cur = Some(Bucket {
                    index,
                    lo: p,
                    lo_at: i,
                    hi: p,
                    hi_at: i,
                });
            }
        }
    }
    if let Some(b) = &cur {
        b.flush(&mut out);
    }
    out
}

/// `[lo, hi]` holding every value and `include`, padded, at least `min_span` wide.
pub fn y_bounds(data: &[Vec<(f64, f64)>], include: &[f64], min_span: f64) -> [f64; 2] {
    let vals = data.iter().flatten().map(|p| p.1).chain(include.iter().copied());
    let (mut lo, mut hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        (lo, hi) = (0.0, 0.0);
    }
    let pad = 0.08 * (hi - lo);
    lo -= pad;
    hi += pad;
    let min_span = if min_span.is_finite() && min_span > 0.0 {
        min_span
    } else {
        1.0
    };
    if hi - lo < min_span {
        let mid = 0.5 * (lo + hi);
        lo = mid - 0.5 * min_span;
        hi = mid + 0.5 * min_span;
    }
    [lo, hi]
}

/// Decimals for axis labels of a span.
fn decimals(span: f64) -> usize {
    if span >= 20.0 {
        0
    } else if span >= 2.0 {
        1
    } else if span >= 0.2 {
        2
    } else {
        3
    }
}

fn label(v: f64, d: usize) -> Span<'static> {
    Span::raw(format!("{v:.d$}"))
}

impl Widget for TimeChart<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let mut title = vec![Span::raw(format!(" {} ({}) ", self.title, self.unit))];
        for s in self.series.iter().filter(|s| s.in_legend) {
            title.push(Span::styled("━ ", Style::new().fg(s.color)));
            title.push(Span::raw(format!("{}  ", s.label)));
        }
        if let Some(n) = self.note {
            title.push(Span::styled(format!("{n} "), Style::new().fg(Color::Yellow)));
        }
        let block = Block::bordered().title(Line::from(title));
        // Below this the chart's own layout has no room for a plot (and no use).
        if area.width < 16 || area.height < 6 {
            block.render(area, buf);
            return;
        }
        let w = self.window;
        let buckets = usize::from(area.width) * 2;
        let data: Vec<Vec<(f64, f64)>> = {
            let cycles = crate::cycle::window(self.cycles, w.t0_s, w.t1_s);
            self.series
                .iter()
                .map(|s| thin(cycles, w, buckets, s.value, self.scale))
                .collect()
        };
        let ranged: Vec<Vec<(f64, f64)>> = self
            .series
            .iter()
            .zip(&data)
            .filter(|(s, _)| s.sets_range)
            .map(|(_, d)| d.clone())
            .collect();
        let [lo, hi] = y_bounds(&ranged, self.include, self.min_span);
        // One polyline per stretch inside the range, so no line is drawn across a stretch
        // that is off the scale.
        let mut lines: Vec<(Color, Vec<(f64, f64)>)> = Vec::new();
        for (s, d) in self.series.iter().zip(data) {
            if s.sets_range {
                lines.push((s.color, d));
            } else {
                for run in d.split(|p| !(lo..=hi).contains(&p.1)).filter(|r| !r.is_empty()) {
                    lines.push((s.color, run.to_vec()));
                }
            }
        }
        let datasets = lines
            .iter()
            .map(|(colour, d)| {
                Dataset::default()
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(*colour))
                    .data(d)
            })
            .collect();
        let dx = decimals(w.span_s());
        let dy = decimals(hi - lo);
        let x_axis = Axis::default()
            .title("s")
            .bounds([w.t0_s, w.t1_s])
            .labels([
                label(w.t0_s, dx),
                label(0.5 * (w.t0_s + w.t1_s), dx),
                label(w.t1_s, dx),
            ])
            .style(Style::new().fg(Color::Gray));
        let y_axis = Axis::default()
            .title(self.unit)
            .bounds([lo, hi])
            .labels([label(lo, dy), label(0.5 * (lo + hi), dy), label(hi, dy)])
            .style(Style::new().fg(Color::Gray));
        Chart::new(datasets)
            .block(block)
            .x_axis(x_axis)
            .y_axis(y_axis)
            .legend_position(None)
            .render(area, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cyc(n: u64, f: f64) -> Cycle {
        Cycle {
            n,
            t_s: n as f64 * 0.01,
            f_e_n: f,
            ..Cycle::default()
        }
    }

    #[test]
    fn thinning_keeps_the_extremes_in_order() {
        // 100 periods over 1 s into 10 buckets; a spike of 50 at period 42, a dip of −7 at 47.
        let cycles: Vec<Cycle> = (0..100)
            .map(|n| {
                cyc(
                    n,
                    if n == 42 {
                        50.0
                    } else if n == 47 {
                        -7.0
                    } else {
                        1.0
                    },
                )
            })
            .collect();
        let w = TimeWindow { t0_s: 0.0, t1_s: 1.0 };
        let pts = thin(&cycles, w, 10, &|c: &Cycle| c.f_e_n, 1.0);
        assert!(pts.len() <= 20);
        let at = |v: f64| pts.iter().position(|p| p.1 == v);
        let (spike, dip) = (at(50.0).unwrap(), at(-7.0).unwrap());
        assert!(spike < dip, "{pts:?}");
        assert!((pts[spike].0 - 0.42).abs() < 1e-12 && (pts[dip].0 - 0.47).abs() < 1e-12);
        // Time never goes back.
        assert!(pts.windows(2).all(|p| p[1].0 >= p[0].0));
    }

    #[test]
    fn thinning_skips_bad_samples() {
        let cycles = vec![cyc(0, 1.0), cyc(1, f64::NAN), cyc(2, f64::INFINITY), cyc(3, 2.0)];
        let w = TimeWindow { t0_s: 0.0, t1_s: 1.0 };
        let pts = thin(&cycles, w, 100, &|c: &Cycle| c.f_e_n, 1.0);
        assert_eq!(pts, vec![(0.0, 1.0), (0.03, 2.0)]);
        assert!(thin(
            &cycles,
            TimeWindow { t0_s: 1.0, t1_s: 1.0 },
            10,
            &|c: &Cycle| c.f_e_n,
            1.0
        )
        .is_empty());
    }

    #[test]
    fn bounds_hold_everything_and_a_minimum_span() {
        let d = vec![vec![(0.0, 9.9), (1.0, 10.1)]];
        let [lo, hi] = y_bounds(&d, &[0.0], 1.0);
        assert!(lo < 0.0 && hi > 10.1);
        let [lo, hi] = y_bounds(&d, &[], 1.0);
        assert!((hi - lo - 1.0).abs() < 1e-12 && (lo + hi - 20.0).abs() < 1e-12);
        assert_eq!(y_bounds(&[], &[], 2.0), [-1.0, 1.0]);
    }

    #[test]
    fn live_window() {
        assert_eq!(
            TimeWindow::ending_at(3.0, 10.0),
            TimeWindow {
                t0_s: 0.0,
                t1_s: 10.0
            }
        );
        assert_eq!(
            TimeWindow::ending_at(25.0, 10.0),
            TimeWindow {
                t0_s: 15.0,
                t1_s: 25.0
            }
        );
        assert_eq!(
            TimeWindow::ending_at(f64::NAN, 10.0),
            TimeWindow {
                t0_s: 0.0,
                t1_s: 10.0
            }
        );
    }
}
