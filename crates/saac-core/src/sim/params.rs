//! The simulated cell's parameters, as a profile gives them. A leaf under `sim`: `profile`
//! composes these, the simulator reads them.

use serde::{Deserialize, Serialize};

use super::surface::Surface;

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
    pub surface: Surface,
    /// The cabinet's servoJoint law in front of the servo. A profile with an `[arcs]` table
    /// gets it from there when it is read (`Profile::sync_servoj`), so that the simulator
    /// of an ARCS profile has the cabinet's lag; written out with the profile (a log's
    /// copy replays the same simulator).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servoj: Option<super::servoj::ServoJParams>,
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
    try_from = "super::tagged::EnvironmentTable"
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
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    try_from = "super::tagged::StiffnessTable"
)]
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
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    try_from = "super::tagged::ServoTable"
)]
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
