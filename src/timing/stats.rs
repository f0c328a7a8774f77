//! Period statistics of one loop over all its slices, with the engine's own histogram
//! and its rule for a miss (a period that starts more than one period late).

use serde::Serialize;

use crate::metrics::histogram::Histogram;

pub struct LoopTiming {
    hist: Histogram,
    period_us: f64,
    expected: u64,
    misses: u64,
    drift_us: f64,
}

/// What the report prints for a loop.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Summary {
    /// Periods measured (the log ring may lose some of the engine's).
    pub periods: u64,
    /// Periods asked for.
    pub expected_periods: u64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub misses: u64,
    /// The worst slice's slip: how much later its last period woke than its first, past
    /// the whole periods between them. Absolute deadlines keep it near one period error.
    pub drift_us: f64,
}

impl LoopTiming {
    pub fn new(period_s: f64) -> Self {
        LoopTiming {
            hist: Histogram::new(),
            period_us: period_s * 1e6,
            expected: 0,
            misses: 0,
            drift_us: 0.0,
        }
    }

    /// One slice's period errors (how late each period woke, µs), in order.
    pub fn add_slice(&mut self, errors_us: &[f64], expected: u64) {
        self.expected += expected;
        for &e in errors_us {
            self.hist.push(e);
            if e > self.period_us {
                self.misses += 1;
            }
        }
        if let (Some(first), Some(last)) = (errors_us.first(), errors_us.last()) {
            let slip = last - first;
            if slip.abs() > self.drift_us.abs() {
                self.drift_us = slip;
            }
        }
    }

    pub fn summary(&self) -> Summary {
        Summary {
            periods: self.hist.count(),
            expected_periods: self.expected,
            p50_us: self.hist.quantile_us(0.5),
            p99_us: self.hist.quantile_us(0.99),
            max_us: self.hist.max_us(),
            misses: self.misses,
            drift_us: self.drift_us,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn misses_and_drift_over_slices() {
        // Period 1 ms: 1500 µs late is a miss, 900 µs is not.
        let mut t = LoopTiming::new(0.001);
        t.add_slice(&[10.0, 20.0, 1500.0, 30.0], 4);
        t.add_slice(&[5.0, 900.0, 400.0], 3);
        let s = t.summary();
        assert_eq!(s.periods, 7);
        assert_eq!(s.expected_periods, 7);
        assert_eq!(s.misses, 1);
        assert_eq!(s.drift_us, 395.0);
        assert_eq!(s.max_us, 1500.0);
        assert!(s.p50_us <= s.p99_us && s.p99_us <= s.max_us);
    }
}
