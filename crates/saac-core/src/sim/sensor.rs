//! Force sensor: bias, uniform white noise of peak amplitude `noise_n`, optional
//! first-order low-pass sampled once a period.

use super::params::Sensor as SensorParams;
use super::rng::Rng;

#[derive(Debug, Clone)]
pub struct Sensor {
    params: SensorParams,
    /// Smoothing factor `T / (T + τ)`, 1 without a filter.
    a: f64,
    state_n: Option<f64>,
}

/// The first-order filter's smoothing factor `T / (T + τ)` at one sample a period, 1
/// without a filter.
pub fn smoothing(cutoff_hz: Option<f64>, period_s: f64) -> f64 {
    cutoff_hz.map_or(1.0, |hz| {
        period_s / (period_s + 1.0 / (2.0 * std::f64::consts::PI * hz))
    })
}

impl Sensor {
    pub fn new(params: SensorParams, period_s: f64) -> Self {
        let a = smoothing(params.cutoff_hz, period_s);
        Sensor {
            params,
            a,
            state_n: None,
        }
    }

    /// One reading of the true force `f_n`.
    pub fn read(&mut self, f_n: f64, rng: &mut Rng) -> f64 {
        let noisy = f_n + self.params.bias_n + self.params.noise_n * rng.symmetric();
        let out = match self.state_n {
            Some(s) => s + self.a * (noisy - s),
            None => noisy,
        };
        self.state_n = Some(out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bias_and_bounded_noise() {
        let mut rng = Rng::new(3);
        let mut s = Sensor::new(
            SensorParams {
                bias_n: 0.5,
                noise_n: 0.01,
                cutoff_hz: None,
            },
            0.005,
        );
        for _ in 0..10_000 {
            let r = s.read(10.0, &mut rng);
            assert!((r - 10.5).abs() <= 0.01);
        }
    }

    #[test]
    fn low_pass_step_by_hand() {
        // fc = 5 Hz, T = 5 ms: a = 0.005 / (0.005 + 1/(10π)) = 0.135755.
        let mut rng = Rng::new(3);
        let mut s = Sensor::new(
            SensorParams {
                bias_n: 0.0,
                noise_n: 0.0,
                cutoff_hz: Some(5.0),
            },
            0.005,
        );
        assert_eq!(s.read(0.0, &mut rng), 0.0);
        assert!((s.read(1.0, &mut rng) - 0.135_755).abs() < 1e-5);
    }
}
