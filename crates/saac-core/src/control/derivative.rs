//! `ė_f`: backward difference of the force error, optionally through a first-order
//! low-pass. The paper's figures use the plain difference; a real sensor needs the filter.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derivative {
    prev: Option<f64>,
    value: f64,
    /// Smoothing factor `T / (T + τ)`, 1 when unfiltered.
    a: f64,
}

impl Derivative {
    /// `cutoff_hz = None` gives the plain backward difference.
    pub fn new(cutoff_hz: Option<f64>, period_s: f64) -> Self {
        let a = match cutoff_hz {
            Some(hz) => {
                let tau_s = 1.0 / (2.0 * std::f64::consts::PI * hz);
                period_s / (period_s + tau_s)
            }
            None => 1.0,
        };
        Derivative {
            prev: None,
            value: 0.0,
            a,
        }
    }

    /// Feed the next sample; returns the (filtered) rate. The first sample gives 0.
    pub fn step(&mut self, v: f64, period_s: f64) -> f64 {
        let raw = match self.prev {
            Some(p) => (v - p) / period_s,
            None => 0.0,
        };
        self.prev = Some(v);
        self.value += self.a * (raw - self.value);
        if !self.value.is_finite() {
            // An overflow would stay NaN in the filter for good: start again from this sample.
            self.value = 0.0;
        }
        self.value
    }

    /// Forget the history, so that the next sample starts from a zero rate (bumpless resume).
    pub fn reset(&mut self) {
        self.prev = None;
        self.value = 0.0;
    }

    pub fn value(&self) -> f64 {
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_difference_by_hand() {
        let mut d = Derivative::new(None, 0.005);
        assert_eq!(d.step(10.0, 0.005), 0.0);
        assert!((d.step(9.0, 0.005) - (-200.0)).abs() < 1e-9);
        assert!((d.step(9.0, 0.005)).abs() < 1e-12);
    }

    #[test]
    fn low_pass_by_hand() {
        // fc = 10 Hz, T = 5 ms: τ = 1/(20π) = 0.0159155, a = 0.005/(0.005 + 0.0159155) = 0.239057.
        let mut d = Derivative::new(Some(10.0), 0.005);
        d.step(0.0, 0.005);
        let v = d.step(1.0, 0.005); // raw = 200
        assert!((v - 200.0 * 0.239_057).abs() < 1e-3, "{v}");
        // Constant input: raw 0, decays by (1 − a).
        let v2 = d.step(1.0, 0.005);
        assert!((v2 - v * (1.0 - 0.239_057)).abs() < 1e-3);
    }

    #[test]
    fn an_overflow_does_not_stick() {
        // (1e308 − (−1e308)) / T overflows; the next difference would give inf − inf = NaN.
        let mut d = Derivative::new(Some(10.0), 0.005);
        d.step(-1e308, 0.005);
        assert_eq!(d.step(1e308, 0.005), 0.0);
        d.step(1.0, 0.005);
        assert!(d.step(1.0, 0.005).is_finite());
        // Back to normal: a ramp of 1 per period is 200 /s, filtered from zero.
        let v = d.step(2.0, 0.005);
        assert!(v > 0.0 && v < 200.0, "{v}");
    }

    #[test]
    fn reset_starts_from_zero() {
        let mut d = Derivative::new(None, 0.005);
        d.step(0.0, 0.005);
        d.step(5.0, 0.005);
        d.reset();
        assert_eq!(d.step(100.0, 0.005), 0.0);
    }
}
