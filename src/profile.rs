//! Profiles: one TOML file holds everything a run needs (gains, limits, phase
//! thresholds, metrics window, the simulated cell). Unknown keys are errors.

pub mod arcs;
pub mod arm;
pub mod can;
pub mod error;
mod load;
pub mod netft;
mod tagged;
mod validate;
mod validate_can;
mod validate_cell;

pub use error::ProfileError;
pub use load::{load, parse};
pub use validate::{check_gains, gains_ok};

use serde::{Deserialize, Serialize};

use crate::cycle::ControllerKind;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Short name, used in log file names.
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub control: ControlParams,
    pub set_point: SetPoint,
    pub start: Start,
    #[serde(default)]
    pub limits: Limits,
    #[serde(default)]
    pub phase: PhaseParams,
    #[serde(default)]
    pub metrics: MetricsParams,
    /// A polishing task file for this profile, relative to the profile's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    /// Thresholds of the engine's safe reactions.
    #[serde(default)]
    pub safety: SafetyParams,
    /// Optional real-time settings of the control thread.
    #[serde(default)]
    pub realtime: crate::engine::rt::RtSettings,
    pub sim: SimParams,
    /// The parts of the cell the loop drives: its arm and its force sensor (default: the
    /// simulator for both).
    #[serde(default, skip_serializing_if = "arm::CellParams::is_default")]
    pub cell: arm::CellParams,
    /// The real arm's kinematics, joint limits and tool (CAN joints and ARCS).
    #[serde(default, skip_serializing_if = "arm::ArmParams::is_default")]
    pub arm: arm::ArmParams,
    /// The AUBO cabinet's ARCS interface; required when the cell's arm or sensor is "arcs".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arcs: Option<arcs::ArcsParams>,
    /// The Ethernet F/T sensor (RDT over UDP); required when the cell's sensor is "netft".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub netft: Option<netft::NetftParams>,
    /// The CAN link; required when the cell's arm or sensor is "can".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub can: Option<can::CanParams>,
    /// Bus faults of the cell emulator (`saac emulate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emulator: Option<can::EmulatorParams>,
}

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

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsParams {
    /// Steady-state window `[t0, t1]` for MSE and error statistics.
    #[serde(default = "MetricsParams::default_window")]
    pub window: [f64; 2],
    /// Default run length for headless runs.
    #[serde(default = "MetricsParams::default_duration")]
    pub duration_s: f64,
}

impl MetricsParams {
    fn default_window() -> [f64; 2] {
        [10.0, 20.0]
    }
    fn default_duration() -> f64 {
        20.0
    }
}

impl Default for MetricsParams {
    fn default() -> Self {
        MetricsParams {
            window: Self::default_window(),
            duration_s: Self::default_duration(),
        }
    }
}

/// The built-in simulated cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimParams {
    /// Seed of the noise generator: the same seed gives the same run, bit for bit.
    #[serde(default = "SimParams::default_seed")]
    pub seed: u64,
    /// Rest position of the surface `x_e`.
    pub x_e_m: f64,
    /// Integration sub-steps per control period for the servo and the plate.
    #[serde(default = "default_substeps")]
    pub substeps: u32,
    pub environment: Environment,
    pub stiffness: StiffnessSchedule,
    #[serde(default)]
    pub servo: Servo,
    #[serde(default)]
    pub sensor: Sensor,
    /// Faults the simulator injects, to test every safe reaction closed-loop.
    #[serde(default)]
    pub fault: Vec<SimFault>,
    /// The part's surface: height and stiffness over the lateral position.
    #[serde(default)]
    pub surface: crate::sim::surface::Surface,
}

/// An injected fault: `[[sim.fault]] kind = "spike", at = 3.0, duration = 0.05, value = 80.0`.
/// Active while `at <= t < at + duration` in control time; see `sim::fault`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimFault {
    pub kind: SimFaultKind,
    /// Start, in control time.
    pub at: f64,
    /// Length; at least one period.
    pub duration: f64,
    /// Spike: force added (N); delay: periods of feedback delay (whole, 1 to
    /// `MAX_DELAY_PERIODS`); others: not allowed.
    #[serde(default)]
    pub value: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimFaultKind {
    /// No feedback at all (the backend reports no fresh sample).
    Dropout,
    /// `value` newtons added to the force reading.
    Spike,
    /// The force reading is NaN.
    Nan,
    /// The readings freeze at their last value (a stuck sensor still "fresh").
    Stuck,
    /// Feedback arrives `value` periods late.
    Delay,
}

impl SimFaultKind {
    /// The name a profile spells it with.
    pub fn name(self) -> &'static str {
        match self {
            SimFaultKind::Dropout => "dropout",
            SimFaultKind::Spike => "spike",
            SimFaultKind::Nan => "nan",
            SimFaultKind::Stuck => "stuck",
            SimFaultKind::Delay => "delay",
        }
    }
}

impl SimParams {
    fn default_seed() -> u64 {
        1
    }
}

// Read through a flat table (see `tagged`) so that errors keep their key and line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    try_from = "tagged::EnvironmentTable"
)]
pub enum Environment {
    /// The paper's massless spring: `f = k_e (x_e − x)` while `x < x_e`.
    Ideal,
    /// A plate of mass `m_p` on springs, with a stiff unilateral tool contact.
    SpringPlate {
        plate_mass_kg: f64,
        plate_damping_n_s_per_m: f64,
        /// Default 0.
        friction_n: f64,
        contact_stiffness_n_per_m: f64,
        /// Default 0.
        contact_damping_n_s_per_m: f64,
    },
}

fn default_substeps() -> u32 {
    20
}

/// `k_e` over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", try_from = "tagged::StiffnessTable")]
pub enum StiffnessSchedule {
    Constant {
        k_n_per_m: f64,
    },
    /// `k0 + amplitude · sin(ω t)`.
    Sinusoid {
        k0_n_per_m: f64,
        amplitude_n_per_m: f64,
        omega_rad_per_s: f64,
    },
    /// Piecewise constant: `k0` until the first step, then each `[t_s, k]` from its time on.
    Steps {
        k0_n_per_m: f64,
        steps: Vec<[f64; 2]>,
    },
}

/// Position servo: second order plus a transport delay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", try_from = "tagged::ServoTable")]
pub enum Servo {
    /// `x` follows `x_c` exactly (after the delay).
    Ideal {
        /// Default 0.
        delay_periods: u32,
    },
    SecondOrder {
        bandwidth_hz: f64,
        damping_ratio: f64,
        /// Default 0.
        delay_periods: u32,
    },
}

impl Default for Servo {
    fn default() -> Self {
        Servo::Ideal { delay_periods: 0 }
    }
}

/// Force sensor: bias, uniform white noise of a given amplitude, optional low-pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    #[serde(default)]
    pub bias_n: f64,
    /// Peak amplitude of uniform noise on `[-a, a]`.
    #[serde(default)]
    pub noise_n: f64,
    #[serde(default)]
    pub cutoff_hz: Option<f64>,
}

/// Largest transport delay a profile may ask for (the delay line is fixed-size).
pub const MAX_DELAY_PERIODS: u32 = 64;

/// Most `[[sim.fault]]` entries a profile may list (the injector is fixed-size).
pub const MAX_SIM_FAULTS: usize = 16;

impl Profile {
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
