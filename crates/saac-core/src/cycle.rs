//! The one currency of the program: everything that happened in one control period.
//!
//! The control thread makes one `Cycle` per period; the logger writes it, the console
//! draws it, review reads it back and the metrics are computed on a slice of them.

mod parts;

use serde::{Deserialize, Serialize};

use crate::json_f64;
pub use parts::{ArmPart, BackendPart, CorePart, TaskPart, TimingPart};

/// Which force-control law drives the admittance model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Plain admittance control with a fixed reference `x_d` (eq. 3).
    Ac,
    /// Adaptive admittance control (eqs. 9–19).
    Aac,
    /// Smooth adaptive admittance control: AAC plus the pre-PD term (eq. 20).
    #[default]
    Saac,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 3] = [ControllerKind::Ac, ControllerKind::Aac, ControllerKind::Saac];

    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Ac => "ac",
            ControllerKind::Aac => "aac",
            ControllerKind::Saac => "saac",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name().eq_ignore_ascii_case(s))
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Contact phase from the phase detector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// No contact force.
    #[default]
    Free,
    /// In contact, force not yet inside the tracking band.
    Contact,
    /// `|e_f|` has stayed within the band for the dwell time.
    Tracking,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Free => "free",
            Phase::Contact => "contact",
            Phase::Tracking => "tracking",
        }
    }
}

/// What the command path is doing, independent of the contact phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Not started: `x_c` stays at the start position.
    Idle,
    /// The force loop drives `x_c`.
    #[default]
    Run,
    /// `x_c` is frozen where it is.
    Hold,
    /// `x_c` moves up to the safe height at a limited speed.
    Retract,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Idle => "idle",
            Mode::Run => "run",
            Mode::Hold => "hold",
            Mode::Retract => "retract",
        }
    }
}

/// Where a polishing task is (none when the run has no task).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TaskState {
    #[default]
    None,
    /// On an arm: moving in free space to the point above the path's start.
    Transit,
    /// Coming down to the surface; the path waits for TRACKING.
    Approach,
    /// The path moves while the force loop holds the contact.
    Running,
    /// Stopped at a point of the path (operator, or contact lost); resumes there.
    Paused,
    /// Pressed at the end of the path.
    Dwell,
    /// Lifting off at the end.
    Lift,
    /// On an arm: moving home at the safe height after the lift-off.
    Return,
    Done,
    Aborted,
}

impl TaskState {
    pub fn name(self) -> &'static str {
        match self {
            TaskState::None => "none",
            TaskState::Transit => "transit",
            TaskState::Approach => "approach",
            TaskState::Running => "running",
            TaskState::Paused => "paused",
            TaskState::Dwell => "dwell",
            TaskState::Lift => "lift",
            TaskState::Return => "return",
            TaskState::Done => "done",
            TaskState::Aborted => "aborted",
        }
    }
}

/// Fault flags, one bit each. A set bit is latched until the operator clears it; each has
/// a documented reaction (docs/faults.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Faults(pub u32);

impl Faults {
    /// Measured force above the force limit.
    pub const FORCE_LIMIT: Faults = Faults(1 << 0);
    /// Force feedback NaN, infinite or outside the sensor's range.
    pub const BAD_FORCE: Faults = Faults(1 << 1);
    /// Position feedback NaN, infinite or implausible.
    pub const BAD_POSITION: Faults = Faults(1 << 2);
    /// No fresh feedback for too many periods.
    pub const STALE_FEEDBACK: Faults = Faults(1 << 3);
    /// The workspace box clamped `x_c` in `safety.limit_hits_to_hold` Run periods in a row
    /// (then: hold). A single clamp shows only in `Cycle.limited`.
    pub const WORKSPACE_LIMIT: Faults = Faults(1 << 4);
    /// The speed or acceleration limit clamped `x_c` in `safety.limit_hits_to_hold` Run
    /// periods in a row (then: hold). A single clamp shows only in `Cycle.limited`.
    pub const SPEED_LIMIT: Faults = Faults(1 << 5);
    /// An estimate update hit its clamp: the estimator is frozen and the law fell back to AC.
    pub const ESTIMATE_BOUND: Faults = Faults(1 << 6);
    /// A burst of missed deadlines.
    pub const DEADLINE_MISS: Faults = Faults(1 << 7);
    /// The backend reported a failure (bus, transport).
    pub const BACKEND: Faults = Faults(1 << 8);
    /// A CAN node (a joint or the F/T sensor) gave no answer to SYNC for
    /// `can.missing_periods` periods in a row (then: hold).
    pub const NODE_MISSING: Faults = Faults(1 << 9);
    /// A node's heartbeat stopped for `can.heartbeat_timeout_s`, or it left the operational
    /// state (then: hold).
    pub const HEARTBEAT: Faults = Faults(1 << 10);
    /// A frame of the protocol with the wrong length or an impossible value (then: hold).
    pub const BAD_FRAME: Faults = Faults(1 << 11);
    /// A node reported a fault: EMCY, a drive's fault bit, a sensor not measuring; or a
    /// CiA 402 drive did not enable in time, left operation or does not follow (then: hold).
    pub const NODE_FAULT: Faults = Faults(1 << 12);
    /// CAN error frames, bus-off, or the transport to the bus failed (then: hold).
    pub const BUS: Faults = Faults(1 << 13);
    /// The inverse kinematics refused the command: singular, unreachable, out of the joint
    /// range or a jump (then: hold; the joints keep their last targets).
    pub const KINEMATICS: Faults = Faults(1 << 14);
    /// The connection to a networked device closed, failed or spoke out of protocol
    /// (then: hold).
    pub const LINK_LOST: Faults = Faults(1 << 15);
    /// A networked device's state missed its period too many times in a row (then: hold).
    pub const LATE: Faults = Faults(1 << 16);
    /// A device refused a command with an error code: a limit, not in servo mode (then: hold).
    pub const DEVICE_ERROR: Faults = Faults(1 << 17);

    /// Every named flag with its log name, in bit order.
    pub const NAMED: [(Faults, &'static str); 18] = [
        (Faults::FORCE_LIMIT, "force_limit"),
        (Faults::BAD_FORCE, "bad_force"),
        (Faults::BAD_POSITION, "bad_position"),
        (Faults::STALE_FEEDBACK, "stale_feedback"),
        (Faults::WORKSPACE_LIMIT, "workspace_limit"),
        (Faults::SPEED_LIMIT, "speed_limit"),
        (Faults::ESTIMATE_BOUND, "estimate_bound"),
        (Faults::DEADLINE_MISS, "deadline_miss"),
        (Faults::BACKEND, "backend"),
        (Faults::NODE_MISSING, "node_missing"),
        (Faults::HEARTBEAT, "heartbeat"),
        (Faults::BAD_FRAME, "bad_frame"),
        (Faults::NODE_FAULT, "node_fault"),
        (Faults::BUS, "bus"),
        (Faults::KINEMATICS, "kinematics"),
        (Faults::LINK_LOST, "link_lost"),
        (Faults::LATE, "late"),
        (Faults::DEVICE_ERROR, "device_error"),
    ];

    pub const NONE: Faults = Faults(0);

    pub fn contains(self, other: Faults) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }

    pub fn intersects(self, other: Faults) -> bool {
        self.0 & other.0 != 0
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub fn insert(&mut self, other: Faults) {
        self.0 |= other.0;
    }

    pub fn union(self, other: Faults) -> Faults {
        Faults(self.0 | other.0)
    }

    /// Flags set in `self` but not in `before`.
    pub fn newly_set(self, before: Faults) -> Faults {
        Faults(self.0 & !before.0)
    }

    /// Names of the set flags, in bit order.
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        Faults::NAMED
            .into_iter()
            .filter(move |(f, _)| self.contains(*f))
            .map(|(_, n)| n)
    }
}

/// Everything about one control period. Plain `Copy` data, no heap.
/// A new field also goes in `log/schema.rs` (`FIELDS`) and `log/encode.rs` (one line each):
/// their tests fail until it does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cycle {
    /// Period index from the run's start.
    pub n: u64,
    /// Control time of this period, from the run's start.
    #[serde(with = "json_f64")]
    pub t_s: f64,
    /// Desired force after the set-point ramp.
    #[serde(with = "json_f64")]
    pub f_d_n: f64,
    /// Measured contact force after tare; raw sensor value, so it may be non-finite.
    #[serde(with = "json_f64")]
    pub f_e_n: f64,
    /// Predicted force `k̂_e (x̂_e − x)`, eq. (9).
    #[serde(with = "json_f64")]
    pub f_hat_n: f64,
    /// Force error `f_d − f_e` used by the law (last good value when feedback is bad).
    #[serde(with = "json_f64")]
    pub e_f_n: f64,
    /// Filtered derivative of the force error.
    #[serde(with = "json_f64")]
    pub de_f_n_per_s: f64,
    /// Measured tool position; raw feedback, so it may be non-finite.
    #[serde(with = "json_f64")]
    pub x_m: f64,
    /// Position command sent to the servo for the next period (after limits).
    #[serde(with = "json_f64")]
    pub x_c_m: f64,
    /// Admittance reference.
    #[serde(with = "json_f64")]
    pub x_d_m: f64,
    /// Admittance state `e = x_d − x_c`.
    #[serde(with = "json_f64")]
    pub e_m: f64,
    /// Its rate.
    #[serde(with = "json_f64")]
    pub de_m_per_s: f64,
    /// Environment stiffness estimate.
    #[serde(with = "json_f64")]
    pub k_hat_n_per_m: f64,
    /// Environment rest-position estimate.
    #[serde(with = "json_f64")]
    pub x_hat_m: f64,
    /// Prediction error `ε = f̂_e − f_e`.
    #[serde(with = "json_f64")]
    pub eps_n: f64,
    pub phase: Phase,
    pub mode: Mode,
    pub controller: ControllerKind,
    /// Latched faults.
    pub faults: Faults,
    /// Limits that acted on the law's command in this period (not latched). In the period
    /// where a run of hits latches, the hold replaced that command, so `x_c` did not move.
    pub limited: Faults,
    /// Wake-up time minus the period's deadline (0 at fast pace).
    #[serde(with = "json_f64")]
    pub period_error_us: f64,
    /// Time spent computing this period (feedback read to command written).
    #[serde(with = "json_f64")]
    pub compute_us: f64,
    /// The stages of `compute_us`, so that a slow backend shows as such: the backend's
    /// read (and its watchdogs), the law's step (with the task), the backend's write
    /// (with its faults and frames). Absent from logs before they were added: read as 0.
    #[serde(default, with = "json_f64")]
    pub read_us: f64,
    #[serde(default, with = "json_f64")]
    pub step_us: f64,
    #[serde(default, with = "json_f64")]
    pub write_us: f64,
    /// A streaming force sensor's health (RDT): the age of the sample this period used
    /// (µs), its rate (Hz) and the samples lost so far; 0 for a sensor asked each period.
    #[serde(default, with = "json_f64")]
    pub sensor_age_us: f64,
    #[serde(default, with = "json_f64")]
    pub sensor_rate_hz: f64,
    #[serde(default)]
    pub sensor_lost: u64,
    /// Periods the log ring has dropped since the run's start (realtime only).
    /// Absent from logs of schema 1 before it was added: reads as 0.
    #[serde(default)]
    pub dropped: u64,
    /// Records the viewer rings (the console) have dropped since the start, summed.
    #[serde(default)]
    pub viewer_dropped: u64,
    /// Lateral set-point of the polishing path (0 without a task).
    #[serde(default, with = "json_f64")]
    pub lateral_x_m: f64,
    #[serde(default, with = "json_f64")]
    pub lateral_y_m: f64,
    #[serde(default)]
    pub task: TaskState,
    /// Pass of the task, from 1 (0 between passes, or without a task).
    #[serde(default)]
    pub pass: u32,
    /// Path length done and time left at the feed.
    #[serde(default, with = "json_f64")]
    pub task_done_m: f64,
    #[serde(default, with = "json_f64")]
    pub task_left_s: f64,
    /// The simulator's true contact force, before the sensor's bias and noise: what the
    /// part feels. NaN on a real cell, and in logs from before it was added.
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub true_f_n: f64,
    /// The gains in force this period (`control::schedule`: the base gains, the tracking
    /// gains, or a blend on the ramp between them). NaN in logs from before they were added.
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub k_p: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub k_d_s: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub b_n_s_per_m: f64,
    /// A transit's progress, 0 to 1 (NaN when none is under way, and in older logs).
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub transit: f64,
    /// A joint cell's measured joints, rad (NaN without joints, and in older logs).
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q1_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q2_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q3_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q4_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q5_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q6_rad: f64,
    /// The joint targets sent this period, rad.
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q1_cmd_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q2_cmd_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q3_cmd_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q4_cmd_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q5_cmd_rad: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub q6_cmd_rad: f64,
    /// The tool tip by the FK of the measured joints, in the work frame: lateral x, y and
    /// the height along the part's normal, m; and the tool axis's angle to the normal, rad.
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub tip_x_m: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub tip_y_m: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub tip_z_m: f64,
    #[serde(default = "crate::cycle::unknown", with = "json_f64")]
    pub tilt_rad: f64,
}

/// Zero, empty and default, but NaN where the log says "not known" (the true force, the
/// gains, the transit, the joints and the tip): a period with no arm, no task, no sim.
impl Default for Cycle {
    fn default() -> Self {
        Cycle {
            n: Default::default(),
            t_s: Default::default(),
            f_d_n: Default::default(),
            f_e_n: Default::default(),
            f_hat_n: Default::default(),
            e_f_n: Default::default(),
            de_f_n_per_s: Default::default(),
            x_m: Default::default(),
            x_c_m: Default::default(),
            x_d_m: Default::default(),
            e_m: Default::default(),
            de_m_per_s: Default::default(),
            k_hat_n_per_m: Default::default(),
            x_hat_m: Default::default(),
            eps_n: Default::default(),
            phase: Default::default(),
            mode: Default::default(),
            controller: Default::default(),
            faults: Default::default(),
            limited: Default::default(),
            period_error_us: Default::default(),
            compute_us: Default::default(),
            read_us: Default::default(),
            step_us: Default::default(),
            write_us: Default::default(),
            sensor_age_us: Default::default(),
            sensor_rate_hz: Default::default(),
            sensor_lost: Default::default(),
            dropped: Default::default(),
            viewer_dropped: Default::default(),
            lateral_x_m: Default::default(),
            lateral_y_m: Default::default(),
            task: Default::default(),
            pass: Default::default(),
            task_done_m: Default::default(),
            task_left_s: Default::default(),
            true_f_n: f64::NAN,
            k_p: f64::NAN,
            k_d_s: f64::NAN,
            b_n_s_per_m: f64::NAN,
            transit: f64::NAN,
            q1_rad: f64::NAN,
            q2_rad: f64::NAN,
            q3_rad: f64::NAN,
            q4_rad: f64::NAN,
            q5_rad: f64::NAN,
            q6_rad: f64::NAN,
            q1_cmd_rad: f64::NAN,
            q2_cmd_rad: f64::NAN,
            q3_cmd_rad: f64::NAN,
            q4_cmd_rad: f64::NAN,
            q5_cmd_rad: f64::NAN,
            q6_cmd_rad: f64::NAN,
            tip_x_m: f64::NAN,
            tip_y_m: f64::NAN,
            tip_z_m: f64::NAN,
            tilt_rad: f64::NAN,
        }
    }
}

impl Cycle {
    /// Where the tool is over the part, work-frame x, y (m): by the forward kinematics of
    /// the measured joints on an arm, by the lateral set-point where there are no joints
    /// (the simulator, older logs). The map and the error map place a period by it.
    pub fn tool_xy_m(&self) -> [f64; 2] {
        if self.tip_x_m.is_finite() && self.tip_y_m.is_finite() {
            [self.tip_x_m, self.tip_y_m]
        } else {
            [self.lateral_x_m, self.lateral_y_m]
        }
    }
}

/// A value the log did not carry.
pub fn unknown() -> f64 {
    f64::NAN
}

/// The cycles of `cycles` (sorted by time) with `t0_s <= t_s <= t1_s`. Here, with the
/// type, because the live console and the review of a log both cut their charts with it.
pub fn window(cycles: &[Cycle], t0_s: f64, t1_s: f64) -> &[Cycle] {
    let a = cycles.partition_point(|c| c.t_s < t0_s);
    let b = cycles.partition_point(|c| c.t_s <= t1_s);
    &cycles[a..b.max(a)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_by_time() {
        let at = |n| Cycle {
            n,
            t_s: n as f64 * 0.005,
            ..Cycle::default()
        };
        let v: Vec<Cycle> = (0..100).map(at).collect();
        // 5 ms periods: 0.1 s to 0.2 s holds periods 20 to 40.
        let w = window(&v, 0.1, 0.2 + 1e-9);
        assert_eq!(w.first().map(|c| c.n), Some(20));
        assert_eq!(w.last().map(|c| c.n), Some(40));
        assert!(window(&v, 5.0, 6.0).is_empty());
        assert!(window(&v, 0.3, 0.1).is_empty());
        assert!(window(&[], 0.0, 1.0).is_empty());
    }
}
