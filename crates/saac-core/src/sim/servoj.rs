//! The AUBO cabinet's `servoJoint` law, as AUBO and UR document `servoj`: between the
//! client's target and the joint drives, the cabinet's interpolator. UR: `gain` "works the
//! same way as the P-term of a PID controller"; `lookahead_time` "is used to project the
//! current position forward in time with the current velocity". Read literally (the
//! model chosen here, `pd`), the reference `r` the drives follow accelerates as
//!
//! ```text
//! r̈ = gain · (q_target − (r + lookahead · ṙ))
//! ```
//!
//! a second-order filter with ω² = gain and 2ζω = gain · lookahead: on a ramp it lags by
//! the lookahead (the "lag of its own order" inside a force loop), a short lookahead leaves
//! it underdamped ("vibrations"), a high gain with the drives' own delay unstable. Neither
//! vendor gives the law; `lag` is the other reading (a first-order smoother whose time
//! constant is lookahead + 1/gain, the velocity servo `ṙ = gain · (q_target − r −
//! lookahead · ṙ)` solved for ṙ), kept to show how much the results depend on the
//! choice, and `none` the old emulator (the target straight to the drives).
//!
//! One step is one servoJoint period, integrated at 1 kHz (the cabinet's joint rate).
//! Pure and allocation-free: the emulated cabinet runs one a joint, the 1-D simulator of
//! an ARCS profile one on the tool axis, so that the two match.

use serde::{Deserialize, Serialize};

/// Which reading of the vendors' words the emulated cabinet plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ServoLaw {
    /// `r̈ = gain · (q − r − lookahead · ṙ)`.
    #[default]
    Pd,
    /// A first-order smoother, τ = lookahead + 1/gain.
    Lag,
    /// The target straight to the drives (lookahead and gain ignored).
    None,
}

impl ServoLaw {
    pub fn name(self) -> &'static str {
        match self {
            ServoLaw::Pd => "pd",
            ServoLaw::Lag => "lag",
            ServoLaw::None => "none",
        }
    }
}

/// One servoJoint's smoothing: its law, `lookahead_time` (s) and `gain` (1/s²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoJParams {
    pub law: ServoLaw,
    pub lookahead_s: f64,
    pub gain: f64,
}

/// The cabinet's joint rate: its interpolator's steps in one 5 ms servoJoint period.
pub const STEP_S: f64 = 0.001;

/// One joint's (or the tool axis's) reference: where the drives are told to be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoJ {
    r: f64,
    v_per_s: f64,
}

impl ServoJ {
    /// At rest at `r`.
    pub fn at(r: f64) -> ServoJ {
        ServoJ { r, v_per_s: 0.0 }
    }

    pub fn reference(&self) -> f64 {
        self.r
    }

    /// One period of `period_s` with `target` held: the reference at its end.
    pub fn step(&mut self, target: f64, p: &ServoJParams, period_s: f64) -> f64 {
        let n = (period_s / STEP_S).round().max(1.0);
        let h = period_s / n;
        for _ in 0..n as u32 {
            match p.law {
                ServoLaw::Pd => {
                    let a = p.gain * (target - self.r - p.lookahead_s * self.v_per_s);
                    self.v_per_s += h * a;
                    self.r += h * self.v_per_s;
                }
                ServoLaw::Lag => {
                    let tau = p.lookahead_s + 1.0 / p.gain;
                    let step = (target - self.r) * (1.0 - (-h / tau).exp());
                    self.v_per_s = step / h;
                    self.r += step;
                }
                ServoLaw::None => {
                    self.v_per_s = (target - self.r) / h;
                    self.r = target;
                }
            }
        }
        self.r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pd(lookahead_s: f64, gain: f64) -> ServoJParams {
        ServoJParams {
            law: ServoLaw::Pd,
            lookahead_s,
            gain,
        }
    }

    /// On a ramp of speed v the PD law settles to a lag of lookahead · v (by hand: in
    /// steady state r̈ = 0, so q − r = lookahead · ṙ = lookahead · v) behind the ramp the
    /// targets sample; held a period each, they are that ramp half a period late, so the
    /// reference at a period's end is (lookahead − T/2) · v behind its target (less half a
    /// 1 kHz step, the semi-implicit Euler's own: 1 %).
    #[test]
    fn on_a_ramp_the_pd_law_lags_by_the_lookahead() {
        let p = pd(0.05, 150.0);
        let mut s = ServoJ::at(0.0);
        let v = 0.1;
        let mut q = 0.0;
        for _ in 0..2000 {
            q += v * 0.005;
            s.step(q, &p, 0.005);
        }
        let lag = q - s.reference();
        let want = (0.05 - 0.0025) * v;
        assert!((lag - want).abs() < 0.015 * want, "lag {lag}, want {want}");
    }

    /// A step: ω = √gain, ζ = lookahead · √gain / 2. At gain 100, lookahead 0.05: ζ =
    /// 0.25, so the overshoot is exp(−πζ/√(1−ζ²)) = 44.4 %.
    #[test]
    fn a_step_overshoots_as_the_second_order_filter_it_is() {
        let p = pd(0.05, 100.0);
        let mut s = ServoJ::at(0.0);
        let peak = (0..400).map(|_| s.step(1.0, &p, 0.005)).fold(0.0, f64::max);
        let zeta: f64 = 0.25;
        let want = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (peak - 1.0 - want).abs() < 0.01,
            "overshoot {} vs {want}",
            peak - 1.0
        );
    }

    /// The first-order reading: after τ = lookahead + 1/gain, 1 − 1/e of a step.
    #[test]
    fn the_lag_law_is_a_first_order_smoother() {
        let p = ServoJParams {
            law: ServoLaw::Lag,
            lookahead_s: 0.045,
            gain: 200.0,
        };
        let mut s = ServoJ::at(0.0);
        for _ in 0..10 {
            s.step(1.0, &p, 0.005);
        }
        let want = 1.0 - (-1.0f64).exp();
        assert!((s.reference() - want).abs() < 1e-9, "{}", s.reference());
    }

    #[test]
    fn none_passes_the_target_through() {
        let p = ServoJParams {
            law: ServoLaw::None,
            lookahead_s: 0.05,
            gain: 150.0,
        };
        let mut s = ServoJ::at(0.2);
        assert_eq!(s.step(0.7, &p, 0.005), 0.7);
    }
}
