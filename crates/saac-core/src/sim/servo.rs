//! Position servo: a transport delay of whole periods, then either an exact follower or
//! a second-order lag `ẍ = ω² (x_c − x) − 2ζω ẋ`.

use super::params::{Servo as ServoParams, MAX_DELAY_PERIODS};

const LINE: usize = MAX_DELAY_PERIODS as usize + 1;

#[derive(Debug, Clone)]
pub struct Servo {
    params: ServoParams,
    /// Fixed-size delay line: no allocation per period.
    line: [f64; LINE],
    head: usize,
    delay: usize,
    /// Command after the delay, acting during the current period.
    target_m: f64,
    pub x_m: f64,
    pub v_m_per_s: f64,
}

impl Servo {
    pub fn new(params: ServoParams, x0_m: f64) -> Self {
        let delay = match params {
            ServoParams::Ideal { delay_periods } | ServoParams::SecondOrder { delay_periods, .. } => {
                delay_periods
            }
        };
        Servo {
            params,
            line: [x0_m; LINE],
            head: 0,
            delay: (delay as usize).min(LINE - 1),
            target_m: x0_m,
            x_m: x0_m,
            v_m_per_s: 0.0,
        }
    }

    /// Take the command for the coming period; the servo acts on the one `delay` periods old.
    pub fn command(&mut self, x_c_m: f64) {
        self.line[self.head] = x_c_m;
        let idx = (self.head + LINE - self.delay) % LINE;
        self.target_m = self.line[idx];
        self.head = (self.head + 1) % LINE;
    }

    /// Advance by one sub-step `h_s`.
    pub fn substep(&mut self, h_s: f64) {
        match self.params {
            ServoParams::Ideal { .. } => {
                self.v_m_per_s = (self.target_m - self.x_m) / h_s;
                self.x_m = self.target_m;
            }
            ServoParams::SecondOrder {
                bandwidth_hz,
                damping_ratio,
                ..
            } => {
                let w = 2.0 * std::f64::consts::PI * bandwidth_hz;
                let a = w * w * (self.target_m - self.x_m) - 2.0 * damping_ratio * w * self.v_m_per_s;
                self.v_m_per_s += h_s * a;
                self.x_m += h_s * self.v_m_per_s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_follows_after_the_delay() {
        let mut s = Servo::new(ServoParams::Ideal { delay_periods: 2 }, 0.0);
        let mut seen = vec![];
        for c in [1.0, 2.0, 3.0, 4.0] {
            s.command(c);
            s.substep(0.001);
            seen.push(s.x_m);
        }
        assert_eq!(seen, vec![0.0, 0.0, 1.0, 2.0]);
    }

    #[test]
    fn second_order_step_response() {
        // ζ = 1, f = 10 Hz: critically damped, no overshoot; at t = 3/ω the step is
        // 1 − e^{-3}(1 + 3) = 0.8009 complete.
        let mut s = Servo::new(
            ServoParams::SecondOrder {
                bandwidth_hz: 10.0,
                damping_ratio: 1.0,
                delay_periods: 0,
            },
            0.0,
        );
        s.command(1.0);
        let w = 2.0 * std::f64::consts::PI * 10.0;
        let h = 1e-5;
        let n = (3.0 / w / h).round() as usize;
        let mut max = 0.0f64;
        for _ in 0..n {
            s.substep(h);
            max = max.max(s.x_m);
        }
        assert!((s.x_m - 0.8009).abs() < 2e-3, "{}", s.x_m);
        for _ in 0..100_000 {
            s.substep(h);
            max = max.max(s.x_m);
        }
        assert!(max <= 1.0 + 1e-6 && (s.x_m - 1.0).abs() < 1e-4);
    }
}
