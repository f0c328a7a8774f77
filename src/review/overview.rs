//! A decimated copy of a run for charts of long windows: per bucket of 16, 256, 4096 …
//! periods, one cycle holding every signal's minimum and one holding every maximum.
//! The chart thins to a minimum and a maximum per column anyway, so drawing these
//! instead of the raw periods gives the same picture, spikes included, at a cost bounded
//! by the chart's width rather than the run's length.

use crate::cycle::Cycle;
use crate::ui::history;

/// Periods per bucket grow by this factor from one level to the next.
const FACTOR: usize = 16;
/// Levels: 16, 256, 4096 and 65,536 periods a bucket (5.5 min at 200 Hz).
const LEVELS: usize = 4;
/// A window is drawn from the finest level with at most this many samples per column.
const SAMPLES_PER_COLUMN: usize = 64;

/// Accessors of every `f64` signal of a cycle except its time.
type Field = fn(&mut Cycle) -> &mut f64;
const FIELDS: [Field; 15] = [
    |c| &mut c.f_d_n,
    |c| &mut c.f_e_n,
    |c| &mut c.f_hat_n,
    |c| &mut c.e_f_n,
    |c| &mut c.de_f_n_per_s,
    |c| &mut c.x_m,
    |c| &mut c.x_c_m,
    |c| &mut c.x_d_m,
    |c| &mut c.e_m,
    |c| &mut c.de_m_per_s,
    |c| &mut c.k_hat_n_per_m,
    |c| &mut c.x_hat_m,
    |c| &mut c.eps_n,
    |c| &mut c.period_error_us,
    |c| &mut c.compute_us,
];

/// Min of the finite values (NaN when there are none).
fn fold_min(acc: f64, v: f64) -> f64 {
    if !v.is_finite() {
        acc
    } else if acc.is_nan() || v < acc {
        v
    } else {
        acc
    }
}

fn fold_max(acc: f64, v: f64) -> f64 {
    if !v.is_finite() {
        acc
    } else if acc.is_nan() || v > acc {
        v
    } else {
        acc
    }
}

/// `c` with every signal NaN: the neutral start of a fold (its time is kept).
fn blank(c: &Cycle) -> Cycle {
    let mut b = *c;
    for f in FIELDS {
        *f(&mut b) = f64::NAN;
    }
    b
}

#[derive(Debug, Clone)]
struct Level {
    periods: usize,
    /// Pairs (min, max) per finished bucket, min first.
    samples: Vec<Cycle>,
    /// The bucket being filled: (min, max, periods in it).
    open: Option<(Cycle, Cycle, usize)>,
}

impl Level {
    fn push(&mut self, c: &Cycle) {
        let (lo, hi, n) = self.open.get_or_insert_with(|| (blank(c), blank(c), 0));
        let mut src = *c;
        for f in FIELDS {
            let v = *f(&mut src);
            *f(lo) = fold_min(*f(lo), v);
            *f(hi) = fold_max(*f(hi), v);
        }
        // The min keeps the bucket's first time, the max takes its last time and newest
        // state: time order holds within and across buckets.
        hi.t_s = c.t_s;
        hi.n = c.n;
        hi.phase = c.phase;
        hi.mode = c.mode;
        hi.controller = c.controller;
        hi.faults = hi.faults.union(c.faults);
        hi.limited = hi.limited.union(c.limited);
        hi.dropped = c.dropped;
        hi.viewer_dropped = c.viewer_dropped;
        *n += 1;
        if *n == self.periods {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if let Some((lo, hi, _)) = self.open.take() {
            self.samples.extend([lo, hi]);
        }
    }
}

/// The levels of one run, filled as its periods arrive.
#[derive(Debug, Clone)]
pub struct Overview {
    levels: Vec<Level>,
}

impl Default for Overview {
    fn default() -> Self {
        Overview::new()
    }
}

impl Overview {
    pub fn new() -> Self {
        let levels = (1..=LEVELS)
            .map(|k| Level {
                periods: FACTOR.pow(k as u32),
                samples: Vec::new(),
                open: None,
            })
            .collect();
        Overview { levels }
    }

    /// A whole run at once.
    pub fn of(cycles: &[Cycle]) -> Self {
        let mut o = Overview::new();
        o.extend(cycles);
        o.finish();
        o
    }

    pub fn extend(&mut self, cycles: &[Cycle]) {
        for c in cycles {
            for l in &mut self.levels {
                l.push(c);
            }
        }
    }

    /// The run is complete: its last, partly filled buckets count too.
    pub fn finish(&mut self) {
        for l in &mut self.levels {
            l.flush();
        }
    }

    /// What to draw for `[t0_s, t1_s]` on a chart of `columns` columns: the raw periods
    /// when they are few enough, else the finest level that is. The slice is cut to the
    /// window; its samples are in time order.
    pub fn samples<'a>(&'a self, raw: &'a [Cycle], t0_s: f64, t1_s: f64, columns: usize) -> &'a [Cycle] {
        let budget = SAMPLES_PER_COLUMN * columns.max(1);
        let shown = history::window(raw, t0_s, t1_s);
        if shown.len() <= budget {
            return shown;
        }
        for l in &self.levels {
            let s = history::window(&l.samples, t0_s, t1_s);
            if s.len() <= budget {
                return s;
            }
        }
        self.levels
            .last()
            .map_or(shown, |l| history::window(&l.samples, t0_s, t1_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cyc(n: u64, f: f64) -> Cycle {
        Cycle {
            n,
            t_s: n as f64 * 0.005,
            f_e_n: f,
            x_m: -(n as f64),
            ..Cycle::default()
        }
    }

    #[test]
    fn buckets_hold_the_extremes_and_the_times() {
        // 40 periods: a spike of 50 at 17, a NaN at 18, a dip of −3 at 33.
        let cycles: Vec<Cycle> = (0..40)
            .map(|n| {
                let f = match n {
                    17 => 50.0,
                    18 => f64::NAN,
                    33 => -3.0,
                    _ => 1.0,
                };
                cyc(n, f)
            })
            .collect();
        let o = Overview::of(&cycles);
        let l = &o.levels[0];
        // Buckets 0–15, 16–31, and the partial 32–39 after finish().
        assert_eq!(l.samples.len(), 6);
        let f: Vec<f64> = l.samples.iter().map(|c| c.f_e_n).collect();
        assert_eq!(f, vec![1.0, 1.0, 1.0, 50.0, -3.0, 1.0]);
        let x: Vec<f64> = l.samples.iter().map(|c| c.x_m).collect();
        assert_eq!(x, vec![-15.0, 0.0, -31.0, -16.0, -39.0, -32.0]);
        let t: Vec<f64> = l.samples.iter().map(|c| c.t_s).collect();
        assert_eq!(
            t,
            vec![0.0, 15.0 * 0.005, 16.0 * 0.005, 31.0 * 0.005, 0.16, 39.0 * 0.005]
        );
    }

    #[test]
    fn a_bucket_without_a_finite_value_is_nan() {
        let cycles: Vec<Cycle> = (0..16).map(|n| cyc(n, f64::INFINITY)).collect();
        let o = Overview::of(&cycles);
        assert!(o.levels[0].samples.iter().all(|c| c.f_e_n.is_nan()));
    }

    #[test]
    fn samples_stay_within_the_budget() {
        let cycles: Vec<Cycle> = (0..100_000).map(|n| cyc(n, 1.0)).collect();
        let o = Overview::of(&cycles);
        // 10 columns: a budget of 640 samples. 500 s holds 100,000 periods: 16 per bucket
        // gives 6250 buckets (12,500 samples), 256 gives 391 (782), 4096 gives 25 (50).
        let s = o.samples(&cycles, 0.0, 500.0, 10);
        assert_eq!(s.len(), 50);
        // A short window is drawn from the raw periods.
        let s = o.samples(&cycles, 10.0, 11.0, 10);
        assert_eq!(s.len(), 201);
        assert_eq!(s[0].t_s, 10.0);
        // With a wider chart the finer level fits.
        assert_eq!(o.samples(&cycles, 0.0, 500.0, 100).len(), 2 * 391);
        assert!(o.samples(&[], 0.0, 1.0, 10).is_empty());
    }
}
