//! The states of a cell's links and drives, as the events and the status bar name them.

use std::fmt;

use crate::state402::State402;

/// The state of a device's link, for the status bar and the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinkStatus {
    /// Not connected yet, or connecting.
    #[default]
    Connecting,
    /// Connected and answering; the arm is not taking targets yet.
    Ready,
    /// The arm takes a target every period (ARCS servo mode, drives enabled).
    ServoOn,
    /// The link failed or closed.
    Lost,
}

impl LinkStatus {
    pub fn name(self) -> &'static str {
        match self {
            LinkStatus::Connecting => "connecting",
            LinkStatus::Ready => "ready",
            LinkStatus::ServoOn => "servo on",
            LinkStatus::Lost => "lost",
        }
    }

    /// One byte for lock-free status cells (`AtomicU8`).
    pub fn to_u8(self) -> u8 {
        match self {
            LinkStatus::Connecting => 0,
            LinkStatus::Ready => 1,
            LinkStatus::ServoOn => 2,
            LinkStatus::Lost => 3,
        }
    }

    pub fn from_u8(b: u8) -> LinkStatus {
        match b {
            1 => LinkStatus::Ready,
            2 => LinkStatus::ServoOn,
            3 => LinkStatus::Lost,
            _ => LinkStatus::Connecting,
        }
    }
}

impl fmt::Display for LinkStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A CANopen node's emergency message, for the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Emcy {
    pub node: u8,
    pub code: u16,
    pub register: u8,
}

/// A CiA 402 drive the master stopped trusting, for the log: one event names the joint,
/// its node, the statusword it last sent and what was wanted of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveFault {
    /// Joint 1–6, base to wrist.
    pub joint: u8,
    pub node: u8,
    pub statusword: u16,
    pub kind: DriveFaultKind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveFaultKind {
    /// It did not show `waited` within `after_s` of the command that asks for it.
    Timeout { waited: State402, after_s: f64 },
    /// It left OPERATION ENABLED while the run wants it there.
    LeftOperation,
    /// In operation, its position is `error_rad` from its target, beyond `bound_rad`.
    FollowingError { error_rad: f64, bound_rad: f64 },
}

impl fmt::Display for DriveFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let shows = State402::of_statusword(self.statusword).map_or("no state", State402::name);
        write!(
            f,
            "joint {} (node {}), statusword {:#06x} ({shows}): ",
            self.joint, self.node, self.statusword
        )?;
        match self.kind {
            DriveFaultKind::Timeout { waited, after_s } => {
                write!(f, "did not reach {} within {after_s} s", waited.name())
            }
            DriveFaultKind::LeftOperation => f.write_str("left operation enabled"),
            DriveFaultKind::FollowingError { error_rad, bound_rad } => write!(
                f,
                "{error_rad:.4} rad from its target, beyond can.drive.following_error_rad = {bound_rad} rad"
            ),
        }
    }
}
