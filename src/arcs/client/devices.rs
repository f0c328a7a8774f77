//! The control thread's side: `ArcsArm` and `ArcsForce`, two views of one connection.
//! Every call is pops, pushes, atomics and a doorbell write: no allocation, no lock, no
//! wait on the socket. The one wait is the lockstep with the emulator (below).
//!
//! Call order in a period: `joints()` and `wrench()` first (they read the state that
//! answers the previous period's command), then `command()`. The state is asked for with
//! each command, so a period without a command brings no new state.

use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::late::{Lateness, Verdict};
use super::shared::{bump, ArcsStats, Cmd, Part, Sample, Shared};
use super::Conn;
use crate::arm::kinematics::Joints;
use crate::cycle::Faults;
use crate::device::{ArmDevice, ForceDevice, LinkStatus};
use crate::io::latest::{Reader, Stamped};

/// The longest a read waits in lockstep with the emulator for its state.
const LOCKSTEP_WAIT: Duration = Duration::from_secs(2);
/// The longest `shutdown` waits for the I/O task to turn servo mode off and close.
const SHUTDOWN_WAIT: Duration = Duration::from_secs(1);

/// The newest sample, after waiting for the one answering `round` if `lockstep`.
///
/// Lockstep: the emulator's time advances one period per servoJoint, not with the wall
/// clock, so at fast pace the loop must not outrun it: a read waits (bounded, spinning
/// and yielding on the newest-value cell, never on the socket) until the state answering
/// the newest command is in. A real cabinet runs in real time: no wait there.
fn newest(r: &mut Reader<Sample>, round: u64, lockstep: bool, shared: &Shared) -> Stamped<Sample> {
    let s = r.newest();
    if !lockstep || s.value.round >= round {
        return s;
    }
    let t0 = Instant::now();
    loop {
        let s = r.newest();
        if s.value.round >= round || shared.status() == LinkStatus::Lost || t0.elapsed() > LOCKSTEP_WAIT {
            return s;
        }
        std::thread::yield_now();
    }
}

/// The arm: servoJoint targets, joint positions. Owns the command ring.
pub struct ArcsArm {
    pub(super) conn: Arc<Conn>,
    pub(super) cmds: rtrb::Producer<Cmd>,
    pub(super) joints: Reader<Sample>,
    pub(super) lockstep: bool,
    pub(super) late: Lateness,
    /// The newest round started (commands sent).
    pub(super) round: u64,
    /// The sequence of the last sample returned (0: the connect's, given by `connect`).
    pub(super) last_seq: u64,
    pub(super) servo_asked: bool,
    pub(super) stopped: bool,
}

impl ArcsArm {
    /// The connection's counters.
    pub fn stats(&self) -> ArcsStats {
        self.conn.shared.stats()
    }

    /// Whether the joint positions answering the newest command are in (for benches and
    /// tests: the time from `command` to this is the send-to-state latency).
    pub fn answered(&mut self) -> bool {
        self.joints.newest().value.round >= self.round
    }

    /// After a fault hold (servo mode off, targets dropped), ask for servo mode again at
    /// the next `command`: the operator cleared the faults.
    pub fn rearm(&mut self) {
        self.servo_asked = false;
        self.late.reset();
    }

    fn push(&mut self, cmd: Cmd) {
        if self.cmds.push(cmd).is_err() {
            bump(&self.conn.shared.counters.commands_dropped);
        }
    }
}

impl ArmDevice for ArcsArm {
    fn name(&self) -> &'static str {
        "arcs"
    }

    fn rearm(&mut self) {
        ArcsArm::rearm(self);
    }

    fn joints(&mut self) -> Option<Joints> {
        let shared = &self.conn.shared;
        let s = newest(&mut self.joints, self.round, self.lockstep, shared);
        match self.late.judge(self.round, s.value.round >= self.round) {
            Verdict::Late => bump(&shared.counters.late_periods),
            Verdict::TooLate => {
                bump(&shared.counters.late_periods);
                shared.raise(Part::Arm, Faults::LATE);
                shared.request_hold(self.round + 1);
                self.conn.bell.ring();
            }
            Verdict::Nothing | Verdict::InTime => {}
        }
        if s.seq == self.last_seq {
            return None;
        }
        self.last_seq = s.seq;
        Some(s.value.value)
    }

    /// Servo mode goes on with the first command (and the first after `rearm`); then
    /// every call is one servoJoint with the state requests of its round.
    fn command(&mut self, q_rad: &Joints) {
        if self.stopped {
            return;
        }
        if !self.servo_asked {
            self.servo_asked = true;
            self.push(Cmd::ServoOn);
        }
        self.round += 1;
        self.conn.shared.round.store(self.round, Ordering::Release);
        self.push(Cmd::ServoJoint {
            q_rad: *q_rad,
            round: self.round,
        });
        self.conn.bell.ring();
    }

    fn take_faults(&mut self) -> Faults {
        self.conn.shared.take_faults(Part::Arm)
    }

    fn link(&self) -> LinkStatus {
        self.conn.shared.status()
    }

    /// Servo mode off, then close; waits up to a second for the I/O task (not a
    /// per-period call).
    fn shutdown(&mut self) {
        if self.stopped {
            return;
        }
        self.stopped = true;
        let shared = &self.conn.shared;
        shared.close.store(true, Ordering::Release);
        self.conn.bell.ring();
        let t0 = Instant::now();
        while !shared.done.load(Ordering::Acquire) && t0.elapsed() < SHUTDOWN_WAIT {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

impl Drop for ArcsArm {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// The force sensor: the cabinet's `getTcpForce`, asked with each of the arm's commands.
/// Its `shutdown` does nothing: the arm owns the connection.
pub struct ArcsForce {
    pub(super) conn: Arc<Conn>,
    pub(super) force: Reader<Sample>,
    pub(super) lockstep: bool,
    pub(super) late: Lateness,
    pub(super) last_seq: u64,
}

impl ArcsForce {
    pub fn stats(&self) -> ArcsStats {
        self.conn.shared.stats()
    }

    /// Whether the wrench answering the arm's newest command is in.
    pub fn answered(&mut self) -> bool {
        self.force.newest().value.round >= self.conn.shared.round.load(Ordering::Acquire)
    }
}

impl ForceDevice for ArcsForce {
    fn name(&self) -> &'static str {
        "arcs"
    }

    fn wrench(&mut self) -> Option<[f64; 6]> {
        let shared = &self.conn.shared;
        let round = shared.round.load(Ordering::Acquire);
        let s = newest(&mut self.force, round, self.lockstep, shared);
        match self.late.judge(round, s.value.round >= round) {
            Verdict::Late => bump(&shared.counters.late_force_periods),
            Verdict::TooLate => {
                bump(&shared.counters.late_force_periods);
                shared.raise(Part::Force, Faults::LATE);
                shared.request_hold(round + 1);
                self.conn.bell.ring();
            }
            Verdict::Nothing | Verdict::InTime => {}
        }
        if s.seq == self.last_seq {
            return None;
        }
        self.last_seq = s.seq;
        Some(s.value.value)
    }

    fn take_faults(&mut self) -> Faults {
        self.conn.shared.take_faults(Part::Force)
    }

    fn link(&self) -> LinkStatus {
        self.conn.shared.status()
    }
}
