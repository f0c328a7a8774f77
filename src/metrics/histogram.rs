//! Fixed-bin latency histogram: 1 µs bins up to 20 ms, exact maximum. Allocated once,
//! so a live view can keep one for an hour-long run without growing.

#[derive(Debug, Clone)]
pub struct Histogram {
    bins: Vec<u64>,
    count: u64,
    max_us: f64,
}

/// Bin width and range.
const BIN_US: f64 = 1.0;
const BINS: usize = 20_000;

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
        let i = ((v / BIN_US) as usize).min(BINS);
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
                return ((i as f64 + 1.0) * BIN_US).min(self.max_us);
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
