//! The control law's parameters, as a profile gives them: gains, the set-point, the start
//! and retract heights, the command limits, the phase thresholds and the safe reactions'
//! thresholds. A leaf: `profile` composes these, the core reads them.

use serde::{Deserialize, Serialize};

use crate::cycle::ControllerKind;

/// When a fault becomes a reaction (see the table in docs/faults.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyParams {
    /// Periods without fresh feedback before the loop holds.
    #[serde(default = "SafetyParams::default_stale")]
    pub stale_periods: u32,
    /// Time the arm holds on bad feedback (NaN, inf, out of range) before it retracts.
    #[serde(default = "SafetyParams::default_bad_hold")]
    pub bad_data_hold_s: f64,
    /// Consecutive periods clamped by the box or the speed limits before the loop holds.
    #[serde(default = "SafetyParams::default_limit_hits")]
    pub limit_hits_to_hold: u32,
    /// Missed deadlines within the last 64 periods that make a burst (then: hold).
    #[serde(default = "SafetyParams::default_missed")]
    pub missed_deadline_burst: u32,
}

impl SafetyParams {
    fn default_stale() -> u32 {
        4
    }
    fn default_bad_hold() -> f64 {
        0.5
    }
    // 2 s at 200 Hz: a speed-limited approach from the safe height clamps for about a
    // second, and that is normal operation, not a fault.
    fn default_limit_hits() -> u32 {
        400
    }
    fn default_missed() -> u32 {
        3
    }
}

impl Default for SafetyParams {
    fn default() -> Self {
        SafetyParams {
            stale_periods: Self::default_stale(),
            bad_data_hold_s: Self::default_bad_hold(),
            limit_hits_to_hold: Self::default_limit_hits(),
            missed_deadline_burst: Self::default_missed(),
        }
    }
}

/// Gains and estimator settings of the control law (design note, eqs. 3, 17–20).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlParams {
    /// Control period `T`.
    pub period_s: f64,
    /// Controller at start.
    #[serde(default)]
    pub controller: ControllerKind,
    pub gains: Gains,
    /// Initial stiffness estimate `k̂_e(0)`.
    pub k_hat0_n_per_m: f64,
    /// Initial rest-position estimate `x̂_e(0)`.
    pub x_hat0_m: f64,
    /// Clamp on `k̂_e`; its lower end must be > 0.
    pub k_hat_range_n_per_m: [f64; 2],
    /// Clamp on `x̂_e`.
    pub x_hat_range_m: [f64; 2],
    /// AC's fixed reference `x_d`; defaults to `x̂_e(0) − f_d / k̂_e(0)`.
    #[serde(default)]
    pub ac_x_d_m: Option<f64>,
    /// Cut-off of the first-order low-pass on `ė_f`; omitted means the plain backward difference.
    #[serde(default)]
    pub de_f_cutoff_hz: Option<f64>,
    /// What SAAC's derivative term differentiates (then through the cut-off).
    #[serde(default)]
    pub de_f_input: DerivativeInput,
    /// Gains that take over once TRACKING has held (`control::schedule`); none: the
    /// gains stay as they are in every phase.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking: Option<TrackingGains>,
}

/// Tracking gains, ramped in from `control.gains` once TRACKING has held for `dwell_s`,
/// and dropped at once when contact is lost. A gain left out keeps its value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingGains {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_p: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_d_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_n_s_per_m: Option<f64>,
    /// How long TRACKING must have held before the ramp starts.
    pub dwell_s: f64,
    /// How long the ramp from the base gains to these takes (0: at once).
    pub ramp_s: f64,
}

impl TrackingGains {
    /// `base` with these gains where they are given.
    pub fn over(&self, base: &Gains) -> Gains {
        Gains {
            k_p: self.k_p.unwrap_or(base.k_p),
            k_d_s: self.k_d_s.unwrap_or(base.k_d_s),
            b_n_s_per_m: self.b_n_s_per_m.unwrap_or(base.b_n_s_per_m),
            ..*base
        }
    }
}

/// The input of SAAC's derivative term `k_d ė`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DerivativeInput {
    /// The measured force error `f_d − f_e` (the paper's, eq. 20).
    #[default]
    Measured,
    /// The estimator's prediction error `f_d − f̂_e`, with `f̂_e = k̂_e (x̂_e − x)` from the
    /// estimates before this period's update: the sensor's noise reaches it only through
    /// the slow estimates, not sample by sample.
    Estimate,
}

/// The gains an operator may change live.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Admittance mass `m`.
    pub m_kg: f64,
    /// Admittance damping `b`.
    pub b_n_s_per_m: f64,
    /// Admittance stiffness `k`.
    pub k_n_per_m: f64,
    /// SAAC proportional pre-gain `k_p` (dimensionless).
    pub k_p: f64,
    /// SAAC derivative pre-gain `k_d`.
    pub k_d_s: f64,
    /// Stiffness adaptation gain `α = 1/P11`.
    pub alpha: f64,
    /// Position adaptation gain `β = 1/P22`.
    pub beta: f64,
}

impl Gains {
    /// A valid set the unit tests share: S1's admittance (Table I: m 5, b 600, k 1000), k_p 3,
    /// k_d 0.1 and α = β = 1. Not `cfg(test)`: the console's unit tests use it too, and a
    /// dependency is built without `cfg(test)`.
    pub const EXAMPLE: Gains = Gains {
        m_kg: 5.0,
        b_n_s_per_m: 600.0,
        k_n_per_m: 1000.0,
        k_p: 3.0,
        k_d_s: 0.1,
        alpha: 1.0,
        beta: 1.0,
    };
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetPoint {
    /// Desired contact force `f_d` at start.
    pub f_d_n: f64,
    /// Rate limit for set-point changes; omitted means a step.
    #[serde(default)]
    pub f_d_rate_n_per_s: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    /// Tool height at start (base z, up positive).
    pub x_m: f64,
    /// Height a retract goes to; defaults to the start height.
    #[serde(default)]
    pub safe_x_m: Option<f64>,
    /// Speed of a retract.
    #[serde(default = "default_retract_speed")]
    pub retract_speed_m_per_s: f64,
}

fn default_retract_speed() -> f64 {
    0.02
}

/// Safety limits on the command path. Each is off when omitted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Workspace box on `x_c`: `[low, high]`.
    #[serde(default)]
    pub box_m: Option<[f64; 2]>,
    /// Maximum `|ẋ_c|`.
    #[serde(default)]
    pub v_max_m_per_s: Option<f64>,
    /// Maximum `|ẍ_c|`.
    #[serde(default)]
    pub a_max_m_per_s2: Option<f64>,
    /// Contact force that latches a fault and retracts.
    #[serde(default)]
    pub force_max_n: Option<f64>,
    /// Sensor range: a reading beyond `±range` is bad feedback.
    #[serde(default)]
    pub sensor_range_n: Option<f64>,
    /// Plausible range of position feedback: outside it is bad feedback.
    #[serde(default)]
    pub position_range_m: Option<[f64; 2]>,
}

/// Phase detector thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseParams {
    /// Force above which the tool is in contact.
    #[serde(default = "PhaseParams::default_contact")]
    pub contact_n: f64,
    /// Force below which contact is lost (hysteresis, ≤ `contact_n`).
    #[serde(default = "PhaseParams::default_release")]
    pub release_n: f64,
    /// Half-width of the tracking band as a fraction of `f_d`.
    #[serde(default = "PhaseParams::default_band")]
    pub band_frac: f64,
    /// Time `|e_f|` must stay inside the band before TRACKING.
    #[serde(default = "PhaseParams::default_dwell")]
    pub dwell_s: f64,
    /// Time below `release_n` before contact counts as lost.
    #[serde(default = "PhaseParams::default_release_dwell")]
    pub release_dwell_s: f64,
}

impl PhaseParams {
    fn default_contact() -> f64 {
        0.5
    }
    fn default_release() -> f64 {
        0.2
    }
    fn default_band() -> f64 {
        0.05
    }
    fn default_dwell() -> f64 {
        0.5
    }
    fn default_release_dwell() -> f64 {
        0.02
    }
}

impl Default for PhaseParams {
    fn default() -> Self {
        PhaseParams {
            contact_n: Self::default_contact(),
            release_n: Self::default_release(),
            band_frac: Self::default_band(),
            dwell_s: Self::default_dwell(),
            release_dwell_s: Self::default_release_dwell(),
        }
    }
}

/// The same rule as the profile's check of `[control.gains]`, without allocating, for the
/// control thread: the reason, if refused.
pub fn gains_ok(g: &Gains) -> Result<(), &'static str> {
    let fin = |v: f64| v.is_finite();
    if !(fin(g.m_kg) && g.m_kg > 0.0) {
        return Err("gain m must be > 0");
    }
    for v in [g.b_n_s_per_m, g.k_n_per_m, g.k_p, g.k_d_s] {
        if !(fin(v) && v >= 0.0) {
            return Err("gains b, k, k_p, k_d must be >= 0");
        }
    }
    if !(fin(g.alpha) && g.alpha > 0.0 && fin(g.beta) && g.beta > 0.0) {
        return Err("gains alpha, beta must be > 0");
    }
    Ok(())
}

/// Everything the core reads from a profile, by value (all `Copy`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreParams {
    pub control: ControlParams,
    pub set_point: SetPoint,
    pub start: Start,
    pub limits: Limits,
    pub phase: PhaseParams,
    pub safety: SafetyParams,
    /// The force ceiling: a set-point at or above it is refused, N (the profile's
    /// `limits.force_max_n`, else one the profile derives from what it asks).
    pub f_d_max_n: f64,
}

impl CoreParams {
    /// Where a retract goes.
    pub fn safe_x_m(&self) -> f64 {
        self.start.safe_x_m.unwrap_or(self.start.x_m)
    }

    /// AC's reference: the profile's, or the one the initial estimates imply (eq. 19).
    pub fn ac_x_d_m(&self) -> f64 {
        self.control
            .ac_x_d_m
            .unwrap_or(self.control.x_hat0_m - self.set_point.f_d_n / self.control.k_hat0_n_per_m)
    }
}
