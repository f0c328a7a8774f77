//! The cell the control loop talks to: the built-in simulator, the CAN link, or a cell
//! of devices (`crate::cell`). Chosen at run time from the profile by `crate::cell::open`,
//! so one binary holds every backend.

use crate::device::LinkStatus;
use saac_core::control::Feedback;
use saac_core::cycle::Faults;
use saac_core::sim::Simulator;

pub use saac_core::can_frame::LoggedFrame;

/// Something a backend can do beyond the tool axis; a run that needs one the backend
/// lacks is refused before it starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Capability {
    /// Move the tool sideways on a task's path (`set_lateral`).
    Lateral,
}

impl Capability {
    pub fn name(self) -> &'static str {
        match self {
            Capability::Lateral => "lateral motion",
        }
    }
}

/// What a backend can do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities {
    pub lateral: bool,
}

impl Capabilities {
    pub fn has(self, c: Capability) -> bool {
        match c {
            Capability::Lateral => self.lateral,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BackendError {
    #[error("backend: {0}")]
    Failed(&'static str),
    #[error("backend: this cell has no {}", .0.name())]
    Unsupported(Capability),
}

pub trait Backend: Send {
    /// Short name for the status bar and the log.
    fn name(&self) -> &'static str;
    /// This period's feedback, or `None` if no fresh sample arrived (stale).
    fn read(&mut self) -> Result<Option<Feedback>, BackendError>;
    /// The position command for the coming period.
    fn write(&mut self, x_c_m: f64) -> Result<(), BackendError>;
    /// What it can do beyond the tool axis.
    fn capabilities(&self) -> Capabilities {
        Capabilities::default()
    }
    /// The lateral set-point of a polishing path (the force loop holds the tool axis).
    /// Only for a backend with `Capability::Lateral`; a run that needs it is refused on
    /// any other before it starts, so the default refusal is a fault, never a no-op.
    fn set_lateral(&mut self, _xy_m: [f64; 2]) -> Result<(), BackendError> {
        Err(BackendError::Unsupported(Capability::Lateral))
    }
    /// Whether the tool can go in a straight line from `from_m` to `to_m` (work frame:
    /// lateral x, y and the height), checked on the cell's kinematics before a jog moves;
    /// the reason if not. A cell without kinematics takes any line.
    fn reachable(&self, _from_m: [f64; 3], _to_m: [f64; 3]) -> Result<(), &'static str> {
        Ok(())
    }
    /// The state of the link to the cell (an atomic read at most: once a period); `None`
    /// for a cell in process, which has no link.
    fn link(&self) -> Option<LinkStatus> {
        None
    }
    /// The operator cleared the faults: a part that stopped on a fault of its own may take
    /// targets again (ARCS: servo mode on at the next command).
    fn rearm(&mut self) {}
    /// The run's mode changed (and whether faults are latched): a cell whose drives must
    /// be enabled (CiA 402) enables them on Run, quick-stops them on a fault hold.
    fn mode(&mut self, _mode: saac_core::cycle::Mode, _faulted: bool) {}
    /// Leave the cell safe at the end of a run (a real cell: stop the drives holding).
    /// Implementors also make `Drop` safe, for a control thread that panicked.
    fn shutdown(&mut self) {}
    /// Whether a late period endangers the cell. A real arm moves on between periods, so a
    /// burst of missed deadlines holds it; a simulator waits, so it only warns.
    fn deadline_critical(&self) -> bool {
        true
    }
    /// Faults the backend detected in the period just read (watchdogs, bus, kinematics);
    /// the engine latches them and holds. Empty for a backend without watchdogs.
    fn take_faults(&mut self) -> Faults {
        Faults::NONE
    }
    /// The force sensor's stream, for one that streams on its own (RDT over UDP).
    fn sensor(&self) -> Option<crate::device::SensorHealth> {
        None
    }
    /// The true contact force behind this period's reading, where the backend knows it
    /// (the simulator); a real cell does not.
    fn true_force_n(&self) -> Option<f64> {
        None
    }
    /// The next emergency message a node sent (CANopen EMCY), or the next CiA 402 drive
    /// the master stopped trusting, for the log; `None` when there are no more this period.
    fn take_emcy(&mut self) -> Option<saac_core::event::EventKind> {
        None
    }
    /// Hand over the frames of this period for the log (only when the profile asks for it).
    fn take_frames(&mut self, _out: &mut dyn FnMut(LoggedFrame)) {}
    /// Whether the arm follows its targets now (every drive enabled); a task's transit waits
    /// for it, so that it never runs ahead of an arm that is not yet moving.
    fn following(&self) -> bool {
        true
    }
    /// The arm's joints and the tool tip in the work frame, for a cell that has joints.
    fn arm_part(&self) -> saac_core::cycle::ArmPart {
        saac_core::cycle::ArmPart::NONE
    }
}

impl Backend for Simulator {
    fn name(&self) -> &'static str {
        "sim"
    }

    fn deadline_critical(&self) -> bool {
        false
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities { lateral: true }
    }

    fn set_lateral(&mut self, xy_m: [f64; 2]) -> Result<(), BackendError> {
        Simulator::set_lateral(self, xy_m);
        Ok(())
    }

    fn read(&mut self) -> Result<Option<Feedback>, BackendError> {
        // Injected faults (`[[sim.fault]]`) change only what is reported here.
        Ok(self.report())
    }

    fn true_force_n(&self) -> Option<f64> {
        Some(Simulator::true_force_n(self))
    }

    fn write(&mut self, x_c_m: f64) -> Result<(), BackendError> {
        self.advance(x_c_m);
        Ok(())
    }
}
