//! Rate-limited set-point: `f_d` moves toward its target at most `rate · T` a period.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    pub value: f64,
    pub target: f64,
    /// `None` steps at once.
    pub rate_per_s: Option<f64>,
}

impl Ramp {
    pub fn new(value: f64, rate_per_s: Option<f64>) -> Self {
        Ramp {
            value,
            target: value,
            rate_per_s,
        }
    }

    pub fn step(&mut self, period_s: f64) -> f64 {
        self.value = match self.rate_per_s {
            None => self.target,
            Some(r) => {
                let d = r * period_s;
                self.value + (self.target - self.value).clamp(-d, d)
            }
        };
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_at_the_rate_and_stops_on_target() {
        let mut r = Ramp::new(10.0, Some(100.0)); // 0.5 N a period at 5 ms
        r.target = 11.2;
        assert!((r.step(0.005) - 10.5).abs() < 1e-12);
        assert!((r.step(0.005) - 11.0).abs() < 1e-12);
        assert!((r.step(0.005) - 11.2).abs() < 1e-12);
        assert!((r.step(0.005) - 11.2).abs() < 1e-12);
        let mut s = Ramp::new(10.0, None);
        s.target = 20.0;
        assert_eq!(s.step(0.005), 20.0);
    }
}
