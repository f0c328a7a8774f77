//! Profiles: one TOML file holds everything a run needs (gains, limits, phase
//! thresholds, metrics window, the simulated cell). Unknown keys are errors.

pub mod arcs;
pub mod arm;
pub mod can;
pub mod error;
mod extends;
pub mod frame_file;
pub mod frame_name;
mod load;
pub mod netft;
pub mod setup;
pub mod transit;
pub mod truth;
mod validate;
mod validate_can;
mod validate_cell;

pub use error::ProfileError;
pub use load::{load, parse};
pub use validate::check_gains;

// The parameter types live with what reads them; the profile composes them.
pub use crate::control::params::{
    gains_ok, ControlParams, CoreParams, DerivativeInput, Gains, Limits, PhaseParams, SafetyParams, SetPoint,
    Start, TrackingGains,
};
pub use crate::sim::params::{
    Environment, Sensor, Servo, SimFault, SimFaultKind, SimParams, StiffnessSchedule, MAX_DELAY_PERIODS,
    MAX_SIM_FAULTS,
};

use crate::sim::servoj::{ServoJParams, ServoLaw};
use serde::{Deserialize, Serialize};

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
    pub realtime: crate::rt::RtSettings,
    pub sim: SimParams,
    /// The parts of the cell the loop drives: its arm and its force sensor (default: the
    /// simulator for both).
    #[serde(default, skip_serializing_if = "arm::CellParams::is_default")]
    pub cell: arm::CellParams,
    /// The real arm's kinematics, joint limits and tool (CAN joints and ARCS).
    #[serde(default, skip_serializing_if = "arm::ArmParams::is_default")]
    pub arm: arm::ArmParams,
    /// The free-space moves of a task on an arm: their limits.
    #[serde(default)]
    pub transit: transit::TransitParams,
    /// Setting the cell up: the touch-off and the jog.
    #[serde(default)]
    pub setup: setup::SetupParams,
    /// An emulator's hidden part pose and payload (`saac emulate`'s flags; never in a file).
    #[serde(skip)]
    pub truth: truth::Truth,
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
    /// The largest force of the run's task, N, once a task is fitted (never in a file):
    /// the force ceiling follows it.
    #[serde(skip)]
    pub task_force_max_n: Option<f64>,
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

/// The arm's force rating, N: the AUBO-i5's rated payload, 5 kg, as a weight (× 9.80665
/// m/s²). AUBO's data sheet gives no push force; the payload is the force it is rated to
/// hold at the flange.
pub const ARM_FORCE_RATING_N: f64 = 5.0 * 9.806_65;

/// The shortest stable servoJoint lookahead times the square root of its gain, s (the
/// sweep's boundary, docs/cells.md).
pub const MIN_LOOKAHEAD_SQRT_GAIN_S: f64 = 0.82;

impl Profile {
    /// What the control core reads from this profile.
    pub fn core_params(&self) -> CoreParams {
        CoreParams {
            control: self.control,
            set_point: self.set_point,
            start: self.start,
            limits: self.limits,
            phase: self.phase,
            safety: self.safety,
            f_d_max_n: self.force_ceiling_n(),
        }
    }

    /// The force ceiling a set-point must stay below, N: `limits.force_max_n`, or for a
    /// profile without one twice the largest force its set-point or its task asks, never
    /// above the arm's rating (a typo such as `fd=1e9` must not push 1e9 N into a part).
    pub fn force_ceiling_n(&self) -> f64 {
        self.limits.force_max_n.unwrap_or_else(|| {
            let asked_n = self
                .task_force_max_n
                .map_or(self.set_point.f_d_n, |t| t.max(self.set_point.f_d_n));
            (2.0 * asked_n).min(ARM_FORCE_RATING_N)
        })
    }

    /// The simulator of a profile with a cabinet (`[arcs]`) smooths its command through
    /// the cabinet's servoJoint law, as the emulated cabinet does each joint's. Call it
    /// after changing `[arcs]`' lookahead or gain.
    pub fn sync_servoj(&mut self) {
        if let Some(a) = &self.arcs {
            self.sim.servoj = Some(ServoJParams {
                law: a.servo_law,
                lookahead_s: a.lookahead_time_s,
                gain: a.gain,
            });
        }
    }

    /// Settings that load but will not run well: logged as warnings when a run starts.
    pub fn warnings(&self) -> Vec<&'static str> {
        let mut w = Vec::new();
        if let Some(a) = &self.arcs {
            // Below ζ = T·sqrt(gain)/2 ≈ 0.41 the modelled servoJoint rings against the
            // force loop (the lookahead × gain sweep, docs/cells.md).
            if a.servo_law == ServoLaw::Pd && a.lookahead_time_s < MIN_LOOKAHEAD_SQRT_GAIN_S / a.gain.sqrt() {
                w.push(
                    "arcs.lookahead_time_s is below 0.82/sqrt(arcs.gain): servoJoint rings and the \
                     force loop may not settle (docs/cells.md)",
                );
            }
        }
        w
    }

    /// Where a retract goes.
    pub fn safe_x_m(&self) -> f64 {
        self.core_params().safe_x_m()
    }

    /// AC's reference: the profile's, or the one the initial estimates imply (eq. 19).
    pub fn ac_x_d_m(&self) -> f64 {
        self.core_params().ac_x_d_m()
    }
}
