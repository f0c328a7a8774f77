//! Fixed-bin latency histogram: 1 µs bins up to 10 ms, 100 µs bins up to 1 s, exact
//! maximum. Allocated once, so a live view can keep one for an hour-long run.

#[derive(Debug, Clone)]
pub struct Histogram {
    bins: Vec<u64>,
    count: u64,
    max_us: f64,
}

/// Fine bins: 1 µs up to 10 ms; coarse bins: 100 µs from 10 ms to 1 s.
const FINE_US: f64 = 1.0;
const FINE: usize = 10_000;
const COARSE_US: f64 = 100.0;
const COARSE: usize = 9_900;
const BINS: usize = FINE + COARSE;
const FINE_END_US: f64 = FINE as f64 * FINE_US;

fn bin_of(v_us: f64) -> usize {
    if v_us < FINE_END_US {
        (v_us / FINE_US) as usize
    } else {
        (FINE + ((v_us - FINE_END_US) / COARSE_US) as usize).min(BINS)
    }
}

/// Upper edge of bin `i`.
fn edge_of(i: usize) -> f64 {
    if i < FINE {
        (i as f64 + 1.0) * FINE_US
    } else {
        FINE_END_US + ((i - FINE) as f64 + 1.0) * COARSE_US
    }
}

impl Default for Histogram {
    fn default() -> Self {
        Self::new()
    }
}

impl Histogram {
    pub fn new() -> Self {
        // One extra bin holds everything past the range.
        Histogram {
            bins: vec![0; BINS + 1],
            count: 0,
            max_us: 0.0,
        }
    }

    pub fn push(&mut self, v_us: f64) {
        // NaN and negatives count as 0: a timing field is never negative.
        let v = if v_us.is_finite() && v_us > 0.0 {
            v_us
        } else if v_us == f64::INFINITY {
            f64::MAX
        } else {
            0.0
        };
        let i = bin_of(v);
        self.bins[i] += 1;
        self.count += 1;
        self.max_us = self.max_us.max(v);
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    pub fn max_us(&self) -> f64 {
        self.max_us
    }

    /// Upper edge of the bin holding quantile `q` (0–1); at most the maximum.
    pub fn quantile_us(&self, q: f64) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let rank = ((q * self.count as f64).ceil() as u64).clamp(1, self.count);
        let mut seen = 0;
        for (i, n) in self.bins.iter().enumerate() {
            seen += n;
            if seen >= rank {
                return edge_of(i).min(self.max_us);
            }
        }
        self.max_us
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_by_hand() {
        let mut h = Histogram::new();
        // 1..=100 µs, one each (+0.5 so each sits inside its bin): p50 → bin 50, p99 → bin 99.
        for v in 1..=100 {
            h.push(v as f64 + 0.5);
        }
        assert_eq!(h.count(), 100);
        assert_eq!(h.quantile_us(0.5), 51.0);
        assert_eq!(h.quantile_us(0.99), 100.0);
        assert_eq!(h.quantile_us(1.0), 100.5);
        assert_eq!(h.max_us(), 100.5);
    }

    #[test]
    fn coarse_bins_past_ten_milliseconds() {
        let mut h = Histogram::new();
        for _ in 0..98 {
            h.push(50.5);
        }
        h.push(25_050.0); // bin [25.0, 25.1) ms
        h.push(70_000.0);
        assert_eq!(h.quantile_us(0.99), 25_100.0);
        assert_eq!(h.quantile_us(1.0), 70_000.0);
    }

    #[test]
    fn out_of_range_and_bad_values() {
        let mut h = Histogram::new();
        h.push(1e9);
        h.push(f64::NAN);
        h.push(-3.0);
        assert_eq!(h.count(), 3);
        assert_eq!(h.max_us(), 1e9);
        assert_eq!(h.quantile_us(0.5), 1.0);
        assert_eq!(Histogram::new().quantile_us(0.99), 0.0);
    }
}
