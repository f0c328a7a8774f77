//! The two parts of a real cell, as the control thread sees them: an arm that takes joint
//! targets and reports joint positions, and a force sensor that reports a wrench. Each is
//! a device behind some link (CAN, the ARCS interface, an Ethernet sensor). Every call is
//! made once a period from the control thread, so none waits on a socket: an implementor
//! hands data to and from its I/O tasks through lock-free structures (`crate::io`).

use saac_core::can_frame::LoggedFrame;
use saac_core::cycle::{Faults, Mode};
use saac_core::kinematics::Joints;

// The link and drive states are the events' vocabulary: they live in the core with the
// events that name them.
pub use saac_core::device_status::{DriveFault, DriveFaultKind, Emcy, LinkStatus};

/// An arm that takes six joint targets a period.
pub trait ArmDevice: Send {
    /// Short kind name for the status bar and the log ("arcs").
    fn name(&self) -> &'static str;
    /// The joint positions that arrived since the last call (the newest of them), or
    /// `None` if none did this period (late). Never waits on a socket.
    fn joints(&mut self) -> Option<Joints>;
    /// This period's joint targets. Never waits on a socket.
    fn command(&mut self, q_rad: &Joints);
    /// Faults the device detected since the last call (a lost link, late periods, an error
    /// code); the engine latches them and holds.
    fn take_faults(&mut self) -> Faults;
    fn link(&self) -> LinkStatus;
    /// Stop taking targets (servo mode off) and leave the arm holding. Also done on drop.
    fn shutdown(&mut self);
    /// The operator cleared the faults: an arm that stopped taking targets on one of its
    /// own (servo mode off) may take them again from the next command.
    fn rearm(&mut self) {}
    /// The run's mode changed (and whether faults are latched): drives that must be
    /// enabled (CiA 402, AUBO's joints) enable on Run, quick-stop on a fault hold.
    fn mode(&mut self, _mode: Mode, _faulted: bool) {}
    /// Whether the joints follow their targets now. While they do not (drives not yet
    /// enabled) the cell commands them where they are, so that enabling can never jump.
    fn following(&self) -> bool {
        true
    }
    /// The wrench of a sensor on the arm's own link (the CAN bus's F/T node), read with
    /// this period's joints; `None` for an arm without one, or when none came.
    fn link_wrench(&mut self) -> Option<[f64; 6]> {
        None
    }
    /// The next emergency message a node sent, for the log.
    fn take_emcy(&mut self) -> Option<Emcy> {
        None
    }
    /// The next drive the master stopped trusting (CiA 402), for the log.
    fn take_drive_fault(&mut self) -> Option<DriveFault> {
        None
    }
    /// This period's frames, for the log (a CAN link that logs them).
    fn take_frames(&mut self, _out: &mut dyn FnMut(LoggedFrame)) {}
    /// Whether a late period endangers the arm: a real one moves on between periods; a
    /// simulated one waits, so a late period only warns.
    fn deadline_critical(&self) -> bool {
        true
    }
    /// The true contact force behind this period's reading, where the arm is simulated.
    fn true_force_n(&self) -> Option<f64> {
        None
    }
}

impl<A: ArmDevice + ?Sized> ArmDevice for Box<A> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn joints(&mut self) -> Option<Joints> {
        (**self).joints()
    }
    fn command(&mut self, q_rad: &Joints) {
        (**self).command(q_rad)
    }
    fn take_faults(&mut self) -> Faults {
        (**self).take_faults()
    }
    fn link(&self) -> LinkStatus {
        (**self).link()
    }
    fn shutdown(&mut self) {
        (**self).shutdown()
    }
    fn rearm(&mut self) {
        (**self).rearm()
    }
    fn mode(&mut self, mode: Mode, faulted: bool) {
        (**self).mode(mode, faulted)
    }
    fn following(&self) -> bool {
        (**self).following()
    }
    fn link_wrench(&mut self) -> Option<[f64; 6]> {
        (**self).link_wrench()
    }
    fn take_emcy(&mut self) -> Option<Emcy> {
        (**self).take_emcy()
    }
    fn take_drive_fault(&mut self) -> Option<DriveFault> {
        (**self).take_drive_fault()
    }
    fn take_frames(&mut self, out: &mut dyn FnMut(LoggedFrame)) {
        (**self).take_frames(out)
    }
    fn deadline_critical(&self) -> bool {
        (**self).deadline_critical()
    }
    fn true_force_n(&self) -> Option<f64> {
        (**self).true_force_n()
    }
}

/// A networked sensor's stream, as each period's record carries it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorHealth {
    /// Age of the newest sample at the period's read, µs.
    pub age_us: f64,
    /// Samples a second, over the last half second or so.
    pub rate_hz: f64,
    /// Samples lost (sequence gaps) since the start.
    pub lost: u64,
}

/// A force/torque sensor.
pub trait ForceDevice: Send {
    fn name(&self) -> &'static str;
    /// The newest wrench `[Fx, Fy, Fz, Tx, Ty, Tz]` (N, N·m) in the sensor (= flange)
    /// frame, as the sensor measures it (tool gravity and bias included), if one arrived
    /// since the last call. Never waits on a socket.
    fn wrench(&mut self) -> Option<[f64; 6]>;
    fn take_faults(&mut self) -> Faults;
    fn link(&self) -> LinkStatus;
    fn shutdown(&mut self) {}
    /// The stream's health, for a sensor that streams on its own (RDT); `None` for one
    /// asked once a period.
    fn health(&self) -> Option<SensorHealth> {
        None
    }
}
