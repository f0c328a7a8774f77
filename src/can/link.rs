//! What the console knows of the cell from one period's frames: which TPDOs came for this
//! SYNC, the nodes' heartbeats, and the faults the frames showed. Pure bookkeeping, no I/O.

use std::time::Instant;

use super::protocol::{ft_status, joint_status, DecodeError, Message, NmtState, FT_FRAMES, JOINTS};
use super::transport::BusEvent;
use crate::backend::LoggedFrame;
use crate::can::frame::CanFrame;
use crate::cycle::Faults;

/// Nodes in the order of `CanMap::nodes`: the six joints, then the sensor.
pub const NODES: usize = JOINTS + 1;
pub const FT_INDEX: usize = JOINTS;

/// This period's answers, in counts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Answers {
    pub joints: [Option<(i32, u16)>; JOINTS],
    pub wrench: [Option<([i32; 2], u8)>; FT_FRAMES],
    /// The emulator said it has sent everything for this SYNC.
    pub done: bool,
}

impl Answers {
    /// Whether node `i` (joints 0–5, sensor 6) answered in full.
    pub fn has_node(&self, i: usize) -> bool {
        match i {
            FT_INDEX => self.wrench.iter().all(Option::is_some),
            j => self.joints.get(j).is_some_and(Option::is_some),
        }
    }

    pub fn complete(&self) -> bool {
        (0..NODES).all(|i| self.has_node(i))
    }
}

/// Heartbeats and the faults seen in frames, across periods.
#[derive(Debug, Clone)]
pub struct LinkState {
    nodes: [u8; NODES],
    /// Wall clock of each node's last heartbeat (start-up) and the period it came in.
    last_heartbeat: [Instant; NODES],
    last_heartbeat_period: [u64; NODES],
    /// The period being collected (the SYNC count).
    pub period: u64,
    state: [Option<NmtState>; NODES],
    /// Faults found since the last `take_faults`.
    pub faults: Faults,
    /// Frames with ids that are not ours (other devices, extended ids), ignored.
    pub foreign: u64,
    /// TPDOs that answered another SYNC than this period's (late), dropped.
    pub stale: u64,
}

impl LinkState {
    pub fn new(nodes: [u8; NODES], now: Instant) -> LinkState {
        LinkState {
            nodes,
            last_heartbeat: [now; NODES],
            last_heartbeat_period: [0; NODES],
            period: 0,
            state: [None; NODES],
            faults: Faults::NONE,
            foreign: 0,
            stale: 0,
        }
    }

    fn index(&self, node: u8) -> Option<usize> {
        self.nodes.iter().position(|n| *n == node)
    }

    pub fn state(&self, i: usize) -> Option<NmtState> {
        self.state.get(i).copied().flatten()
    }

    /// Every node has said it is operational.
    pub fn all_operational(&self) -> bool {
        self.state.iter().all(|s| *s == Some(NmtState::Operational))
    }

    /// A node whose last heartbeat is more than `timeout_periods` periods old, if any.
    /// Counted in periods, so that a loop at fast pace against the emulator (whose time
    /// runs by SYNC) sees the same timeouts as one at real time.
    pub fn heartbeat_lost(&self, timeout_periods: u64) -> Option<usize> {
        self.last_heartbeat_period
            .iter()
            .position(|p| self.period.saturating_sub(*p) > timeout_periods)
    }

    /// Count heartbeats from now on in periods (the loop starts).
    pub fn start_periods(&mut self) {
        self.last_heartbeat_period = [self.period; NODES];
    }

    /// One event from the bus. TPDOs go into `answers` only if they carry `counter`
    /// (this period's SYNC); `None` means no SYNC is out, so every TPDO is stale.
    pub fn event(
        &mut self,
        e: BusEvent,
        decoded: Option<Result<Message, DecodeError>>,
        counter: Option<u8>,
        answers: &mut Answers,
        now: Instant,
    ) {
        match e {
            BusEvent::Frame(_) => {}
            BusEvent::Error { .. } => {
                if e.is_bus_fault() {
                    self.faults.insert(Faults::BUS);
                }
                return;
            }
            BusEvent::Foreign => {
                self.foreign += 1;
                return;
            }
            BusEvent::Malformed => {
                self.faults.insert(Faults::BAD_FRAME);
                return;
            }
        }
        match decoded {
            None => {}
            Some(Err(DecodeError::UnknownId(_))) => self.foreign += 1,
            Some(Err(_)) => self.faults.insert(Faults::BAD_FRAME),
            Some(Ok(m)) => self.message(m, counter, answers, now),
        }
    }

    fn message(&mut self, m: Message, counter: Option<u8>, answers: &mut Answers, now: Instant) {
        match m {
            Message::JointActual {
                joint,
                counts,
                status,
                counter: c,
            } => {
                if Some(c) != counter {
                    self.stale += 1;
                    return;
                }
                if status & joint_status::FAULT != 0 || status & joint_status::ENABLED == 0 {
                    self.faults.insert(Faults::NODE_FAULT);
                }
                if let Some(slot) = answers.joints.get_mut(joint) {
                    *slot = Some((counts, status));
                }
            }
            Message::Wrench {
                part,
                counts,
                status,
                counter: c,
            } => {
                if Some(c) != counter {
                    self.stale += 1;
                    return;
                }
                if status & ft_status::FAULT != 0 || status & ft_status::OK == 0 {
                    self.faults.insert(Faults::NODE_FAULT);
                }
                if let Some(slot) = answers.wrench.get_mut(part) {
                    *slot = Some((counts, status));
                }
            }
            Message::Heartbeat { node, state } => {
                if let Some(i) = self.index(node) {
                    let was = self.state[i];
                    self.last_heartbeat[i] = now;
                    self.last_heartbeat_period[i] = self.period;
                    self.state[i] = Some(state);
                    // Leaving operational (a stop, a reset: boot-up) is a lost node.
                    if was == Some(NmtState::Operational) && state != NmtState::Operational {
                        self.faults.insert(Faults::HEARTBEAT);
                    }
                }
            }
            Message::Emcy { code, .. } => {
                if code != 0 {
                    self.faults.insert(Faults::NODE_FAULT);
                }
            }
            Message::EndOfAnswers { counter: c } => {
                if Some(c) == counter {
                    answers.done = true;
                }
            }
            // Our own traffic, echoed by some transports: nothing to learn.
            Message::Sync { .. } | Message::JointTarget { .. } | Message::Nmt { .. } => {}
        }
    }
}

/// The last frames, both ways, for the log; fixed-size, oldest dropped when full.
#[derive(Debug, Clone)]
pub struct FrameLog {
    on: bool,
    buf: [LoggedFrame; FrameLog::CAP],
    len: usize,
    started: Instant,
    pub lost: u64,
}

impl FrameLog {
    /// Two periods' worth of frames and heartbeats.
    pub const CAP: usize = 64;

    pub fn new(on: bool, started: Instant) -> FrameLog {
        let none = LoggedFrame {
            rx: false,
            frame: CanFrame::default(),
            t_us: 0,
        };
        FrameLog {
            on,
            buf: [none; FrameLog::CAP],
            len: 0,
            started,
            lost: 0,
        }
    }

    pub fn record(&mut self, rx: bool, frame: &CanFrame, now: Instant) {
        if !self.on {
            return;
        }
        if self.len == Self::CAP {
            self.lost += 1;
            return;
        }
        let t_us = u64::try_from(now.saturating_duration_since(self.started).as_micros()).unwrap_or(u64::MAX);
        self.buf[self.len] = LoggedFrame {
            rx,
            frame: *frame,
            t_us,
        };
        self.len += 1;
    }

    pub fn drain(&mut self, out: &mut dyn FnMut(LoggedFrame)) {
        for f in &self.buf[..self.len] {
            out(*f);
        }
        self.len = 0;
    }
}
