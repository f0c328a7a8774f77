//! What the console knows of the cell from one period's frames: which TPDOs came for this
//! SYNC, the nodes' heartbeats, and the faults the frames showed. Pure bookkeeping, no I/O.

use std::time::Instant;

use super::protocol::{ft_status, joint_status, DecodeError, Message, NmtState, FT_FRAMES, JOINTS};
use super::transport::BusEvent;
use crate::backend::LoggedFrame;
use crate::can_frame::CanFrame;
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
    /// AUBO joints that acknowledged their enable write this period.
    pub enable_acks: [bool; JOINTS],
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
        self.complete_for(NODES)
    }

    /// Whether the first `nodes` nodes answered in full (the joints only: `JOINTS`).
    pub fn complete_for(&self, nodes: usize) -> bool {
        (0..nodes).all(|i| self.has_node(i))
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
    /// The nodes watched: all, or the joints only when the force comes off the bus.
    used: usize,
    /// EMCY messages not yet logged (node, code, register), oldest first; more are counted.
    emcy: [(u8, u16, u8); EMCY_HELD],
    emcy_len: usize,
    pub emcy_dropped: u64,
}

/// EMCY messages held for the log between periods.
pub const EMCY_HELD: usize = 8;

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
            used: NODES,
            emcy: [(0, 0, 0); EMCY_HELD],
            emcy_len: 0,
            emcy_dropped: 0,
        }
    }

    /// The force comes from a sensor off the bus (RDT): the bus's F/T node, if one is
    /// there, is neither waited for nor watched, and its frames are ignored.
    pub fn without_sensor(mut self) -> LinkState {
        self.used = JOINTS;
        self
    }

    /// How many nodes are watched, from the first.
    pub fn used(&self) -> usize {
        self.used
    }

    fn index(&self, node: u8) -> Option<usize> {
        self.nodes.iter().position(|n| *n == node)
    }

    pub fn state(&self, i: usize) -> Option<NmtState> {
        self.state.get(i).copied().flatten()
    }

    /// Every node has said it is operational.
    pub fn all_operational(&self) -> bool {
        self.state[..self.used]
            .iter()
            .all(|s| *s == Some(NmtState::Operational))
    }

    /// A node whose last heartbeat is more than `timeout_periods` periods old, if any.
    /// Counted in periods, so that a loop at fast pace against the emulator (whose time
    /// runs by SYNC) sees the same timeouts as one at real time.
    pub fn heartbeat_lost(&self, timeout_periods: u64) -> Option<usize> {
        self.last_heartbeat_period[..self.used]
            .iter()
            .position(|p| self.period.saturating_sub(*p) > timeout_periods)
    }

    /// No node's state known (before an NMT reset: its boot-up tells).
    pub fn forget_states(&mut self) {
        self.state = [None; NODES];
    }

    /// The oldest EMCY not yet taken.
    pub fn take_emcy(&mut self) -> Option<(u8, u16, u8)> {
        if self.emcy_len == 0 {
            return None;
        }
        let first = self.emcy[0];
        self.emcy.copy_within(1..self.emcy_len, 0);
        self.emcy_len -= 1;
        Some(first)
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

    /// A counted answer: fresh if it carries this period's counter (else it counts as
    /// stale); a fresh one that reports a fault raises NODE_FAULT.
    fn fresh(&mut self, c: u8, counter: Option<u8>, faulted: bool) -> bool {
        if Some(c) != counter {
            self.stale += 1;
            return false;
        }
        if faulted {
            self.faults.insert(Faults::NODE_FAULT);
        }
        true
    }

    fn message(&mut self, m: Message, counter: Option<u8>, answers: &mut Answers, now: Instant) {
        match m {
            Message::JointActual {
                joint,
                counts,
                status,
                counter: c,
            } => {
                let faulted = status & joint_status::FAULT != 0 || status & joint_status::ENABLED == 0;
                if self.fresh(c, counter, faulted) {
                    if let Some(slot) = answers.joints.get_mut(joint) {
                        *slot = Some((counts, status));
                    }
                }
            }
            Message::DriveActual {
                joint,
                statusword,
                counts,
            } => {
                // No counter: what comes after this period's SYNC answers it.
                if counter.is_none() {
                    self.stale += 1;
                    return;
                }
                if let Some(slot) = answers.joints.get_mut(joint) {
                    *slot = Some((counts, statusword));
                }
            }
            Message::RegisterReply {
                joint,
                command,
                register,
                value,
                ..
            } => self.register_reply(joint, command, register, value, counter, answers),
            Message::Wrench { .. } if self.used <= FT_INDEX => {}
            Message::Wrench {
                part,
                counts,
                status,
                counter: c,
            } => {
                let faulted = status & ft_status::FAULT != 0 || status & ft_status::OK == 0;
                if self.fresh(c, counter, faulted) {
                    if let Some(slot) = answers.wrench.get_mut(part) {
                        *slot = Some((counts, status));
                    }
                }
            }
            Message::Heartbeat { node, state } => self.heartbeat(node, state, now),
            Message::Emcy { node, code, register } => self.emcy(node, code, register),
            Message::EndOfAnswers { counter: c } => {
                if Some(c) == counter {
                    answers.done = true;
                }
            }
            // Our own traffic, echoed by some transports: nothing to learn.
            Message::Sync { .. }
            | Message::JointTarget { .. }
            | Message::DriveTarget { .. }
            | Message::RegisterRead { .. }
            | Message::RegisterWrite { .. }
            | Message::Nmt { .. } => {}
        }
    }

    /// An AUBO joint's reply: its position (polled), its error register, an enable's ack.
    fn register_reply(
        &mut self,
        joint: usize,
        command: u8,
        register: u8,
        value: i32,
        counter: Option<u8>,
        answers: &mut Answers,
    ) {
        use super::protocol::{aubo_command, aubo_register};
        match (command, register) {
            (aubo_command::READ, aubo_register::ACTUAL_POSITION) => {
                // Polled: a reply after this period's requests answers them.
                if counter.is_none() {
                    self.stale += 1;
                } else if let Some(slot) = answers.joints.get_mut(joint) {
                    *slot = Some((value, 0));
                }
            }
            (aubo_command::READ, aubo_register::ERROR) if value != 0 => {
                self.faults.insert(Faults::NODE_FAULT);
            }
            (aubo_command::WRITE_ACK, aubo_register::ENABLE) => {
                if let Some(a) = answers.enable_acks.get_mut(joint) {
                    *a = true;
                }
            }
            _ => {}
        }
    }

    fn heartbeat(&mut self, node: u8, state: NmtState, now: Instant) {
        if let Some(i) = self.index(node).filter(|i| *i < self.used) {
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

    /// An EMCY of a watched node (or of one not in the cell): a fault unless code 0, held
    /// for the log while there is room.
    fn emcy(&mut self, node: u8, code: u16, register: u8) {
        let watched = self.index(node).is_none_or(|i| i < self.used);
        if !watched {
            return;
        }
        if code != 0 {
            self.faults.insert(Faults::NODE_FAULT);
        }
        if self.emcy_len < EMCY_HELD {
            self.emcy[self.emcy_len] = (node, code, register);
            self.emcy_len += 1;
        } else {
            self.emcy_dropped += 1;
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

    /// Forget what is held without counting it lost (the SDO set-up's hundreds of
    /// frames, which the log gives as their outcome).
    pub fn discard(&mut self) {
        self.len = 0;
        self.lost = 0;
    }

    pub fn drain(&mut self, out: &mut dyn FnMut(LoggedFrame)) {
        for f in &self.buf[..self.len] {
            out(*f);
        }
        self.len = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::can::protocol::CanMap;
    use crate::can::transport::error_class;
    use crate::profile::can::CanParams;

    fn feed(link: &mut LinkState, map: &CanMap, id: u16, data: &[u8], counter: Option<u8>, a: &mut Answers) {
        let f = CanFrame::new(id, data).unwrap();
        link.event(
            BusEvent::Frame(f),
            Some(map.decode(&f)),
            counter,
            a,
            Instant::now(),
        );
    }

    fn setup() -> (LinkState, CanMap, Answers) {
        let map = CanMap::new(&CanParams {
            protocol: crate::profile::can::JointProtocol::Saac,
            ..CanParams::default()
        });
        (
            LinkState::new(map.nodes(), Instant::now()),
            map,
            Answers::default(),
        )
    }

    #[test]
    fn emcy_and_status_bits_are_node_faults() {
        let (mut l, m, mut a) = setup();
        // EMCY 0x0000 is "error reset": no fault.
        feed(&mut l, &m, 0x083, &[0, 0, 0, 0, 0, 0, 0, 0], None, &mut a);
        assert!(l.faults.is_empty());
        // EMCY 0x8130 (CiA 301: heartbeat / life guard error) from joint 3.
        feed(
            &mut l,
            &m,
            0x083,
            &[0x30, 0x81, 0x11, 0, 0, 0, 0, 0],
            None,
            &mut a,
        );
        assert_eq!(std::mem::take(&mut l.faults), Faults::NODE_FAULT);
        // A joint TPDO with the fault bit, and one not enabled.
        feed(&mut l, &m, 0x181, &[0, 0, 0, 0, 0x09, 0, 5], Some(5), &mut a);
        assert_eq!(std::mem::take(&mut l.faults), Faults::NODE_FAULT);
        feed(&mut l, &m, 0x182, &[0, 0, 0, 0, 0x00, 0, 5], Some(5), &mut a);
        assert_eq!(std::mem::take(&mut l.faults), Faults::NODE_FAULT);
        // A sensor frame without "measuring".
        feed(&mut l, &m, 0x190, &[0, 0, 0, 0, 0, 0, 0x00, 5], Some(5), &mut a);
        assert_eq!(std::mem::take(&mut l.faults), Faults::NODE_FAULT);
    }

    #[test]
    fn only_this_syncs_answers_count() {
        let (mut l, m, mut a) = setup();
        feed(&mut l, &m, 0x181, &[1, 0, 0, 0, 1, 0, 4], Some(5), &mut a);
        feed(&mut l, &m, 0x190, &[0, 0, 0, 0, 0, 0, 1, 4], None, &mut a);
        assert_eq!((a.joints[0], a.wrench[0], l.stale), (None, None, 2));
        feed(&mut l, &m, 0x181, &[1, 0, 0, 0, 1, 0, 5], Some(5), &mut a);
        assert_eq!(a.joints[0], Some((1, 1)));
        assert!(!a.done);
        feed(&mut l, &m, 0x7E0, &[4], Some(5), &mut a);
        assert!(!a.done, "an old end-of-answers");
        feed(&mut l, &m, 0x7E0, &[5], Some(5), &mut a);
        assert!(a.done);
        assert!(l.faults.is_empty());
    }

    #[test]
    fn heartbeats_bad_frames_and_bus_errors() {
        let (mut l, m, mut a) = setup();
        for n in m.nodes() {
            feed(&mut l, &m, 0x700 + u16::from(n), &[0x05], None, &mut a);
        }
        assert!(l.all_operational() && l.faults.is_empty());
        // Joint 2 resets: its boot-up message means it left operational.
        feed(&mut l, &m, 0x702, &[0x00], None, &mut a);
        assert_eq!(std::mem::take(&mut l.faults), Faults::HEARTBEAT);
        // Timeouts in periods: 71 periods on, every node's heartbeat is stale.
        l.start_periods();
        l.period += 70;
        assert_eq!(l.heartbeat_lost(70), None);
        l.period += 1;
        assert_eq!(l.heartbeat_lost(70), Some(0));
        // A TPDO one byte short, an unknown id, error frames, text gone wrong.
        feed(&mut l, &m, 0x183, &[0; 6], Some(1), &mut a);
        assert_eq!(std::mem::take(&mut l.faults), Faults::BAD_FRAME);
        feed(&mut l, &m, 0x555, &[1, 2], Some(1), &mut a);
        assert_eq!((l.faults, l.foreign), (Faults::NONE, 1));
        let now = Instant::now();
        let arb = BusEvent::Error {
            class: error_class::LOST_ARBITRATION,
        };
        l.event(arb, None, None, &mut a, now);
        assert!(l.faults.is_empty(), "lost arbitration is normal");
        let off = BusEvent::Error {
            class: error_class::BUS_OFF,
        };
        l.event(off, None, None, &mut a, now);
        assert_eq!(std::mem::take(&mut l.faults), Faults::BUS);
        l.event(BusEvent::Malformed, None, None, &mut a, now);
        assert_eq!(std::mem::take(&mut l.faults), Faults::BAD_FRAME);
    }
}
