//! The cell the emulator plays: six joints and the F/T sensor on the bus, driven by the
//! built-in simulator. Frames in, frames out (with a delay for late-frame faults); no I/O.
//!
//! At each SYNC the joints take the targets they hold (`arm::plant`: the joints through
//! the servo model, the tool where their forward kinematics puts it, the part's surface at
//! its pose), then every node answers with what it measures now.
//! The first SYNC after start only samples, so SYNC n reports the state after n − 1
//! commands: the same sequence as the loop sees from the simulator in process.

use serde::Serialize;

use super::bus_faults::{BusFaults, Effect};
use crate::arm::frame::WorkFrame;
use crate::arm::kinematics::{Arm, Joints};
use crate::arm::plant::ArmPlant;
use crate::can::link::{FT_INDEX, NODES};
use crate::can::protocol::{
    aubo_command, aubo_register, ft_status, joint_status, CanMap, Message, NmtCommand, NmtState, FT_FRAMES,
    JOINTS,
};
use crate::can_frame::CanFrame;
use crate::canopen::drive::{Drive, SDO_REQUEST_BASE, SDO_RESPONSE_BASE};
use crate::canopen::od::Dictionary;
use crate::canopen::sdo_server::SdoServer;
use crate::canopen::{sensor_od, Frame};
use crate::netft::feed::WrenchFeed;
use crate::profile::can::JointProtocol;
use crate::profile::Profile;
use crate::sim::rng::Rng;

/// A frame to send, `delay_s` after now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outgoing {
    pub frame: CanFrame,
    pub delay_s: f64,
}

/// What the emulator's nodes last sent, in physical units (as the frames carry them).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Snapshot {
    /// SYNCs answered.
    pub syncs: u64,
    /// The SYNC counter last echoed.
    pub counter: u8,
    pub joints_rad: [f64; JOINTS],
    /// `[Fx, Fy, Fz, Tx, Ty, Tz]` in the sensor frame.
    pub wrench: [f64; 6],
    /// The tool tip's height above the part (by the FK) and the true contact force.
    pub x_m: f64,
    pub f_n: f64,
}

pub struct Cell {
    map: CanMap,
    plant: ArmPlant,
    state: [NmtState; NODES],
    q_target: Joints,
    syncs: u64,
    faults: BusFaults,
    rng: Rng,
    heartbeat_period_s: f64,
    next_heartbeat_s: f64,
    /// Heartbeats go out every this many SYNCs while SYNCs come (the cell's time is the
    /// SYNC count), and by the wall clock otherwise.
    heartbeat_every_syncs: u64,
    last_sync_s: Option<f64>,
    pub snapshot: Snapshot,
    /// An RDT sensor off the bus (a can+netft cell) reads the same wrench, each SYNC.
    rdt: Option<WrenchFeed>,
    /// CiA 402 joint drives (`can.protocol = "cia402"`); empty for the project's mapping.
    drives: Vec<Drive>,
    /// The drives' boot-up messages, sent with the first heartbeat (a socketcand client
    /// still reading the handshake wants it alone).
    boot: Vec<Frame>,
    period_s: f64,
    last_counts: [i32; JOINTS],
    /// The SYNC count, 1–240, for SYNCs without the counter.
    own_counter: u8,
    /// The F/T node's dictionary and SDO server (identity, TPDO mapping, live values).
    ft_od: Dictionary,
    ft_sdo: SdoServer,
    /// AUBO's joint register protocol: polled joints, each enabled by its register, and
    /// what the period's first position poll measured.
    aubo: Option<AuboCell>,
}

struct AuboCell {
    enabled: [bool; JOINTS],
    lines: u32,
    measured: Option<Measured>,
    /// The physics stepped on this period's writes already.
    stepped: bool,
}

/// What one SYNC's physics gave: where the joints are and the sensor's counts.
struct Measured {
    q_actual: Joints,
    counts: [i32; 6],
    saturated: bool,
}

fn can_frame(f: &Frame) -> Option<CanFrame> {
    CanFrame::new(f.id, f.data()).ok()
}

impl Cell {
    /// The cell of profile `p` (its `[can]`, `[sim]` and `[emulator]` tables), at the
    /// start pose, pre-operational.
    pub fn new(p: &Profile) -> Result<Cell, String> {
        let c = p.can.clone().ok_or("the profile has no [can] table")?;
        let e = p.emulator.clone().unwrap_or_default();
        let map = CanMap::new(&c);
        let arm = Arm::aubo_i5(p.arm.tool.tcp_m, p.arm.joint_limit_rad, 0.0);
        let work = WorkFrame::of(&p.arm);
        let q_target = arm
            .ik(&work.pose(p.start.x_m), &p.arm.q_seed_rad)
            .map_err(|err| format!("the emulated arm cannot reach the start pose: {err}"))?;
        let default_node = c.joint_nodes[0];
        let mut boot = Vec::new();
        let mut drives = Vec::new();
        if c.protocol == JointProtocol::Cia402 {
            let heartbeat_ms = (e.heartbeat_period_s * 1e3)
                .round()
                .clamp(1.0, f64::from(u16::MAX)) as u16;
            // Four periods at the joints' top speed: the largest target step a drive takes.
            let step_limit = (4.0 * p.arm.max_joint_speed_rad_per_s * p.control.period_s
                / c.position_rad_per_count)
                .clamp(1.0, f64::from(u32::MAX)) as u32;
            for (j, node) in c.joint_nodes.iter().enumerate() {
                let mut d = Drive::new(*node, heartbeat_ms, step_limit, &mut boot);
                d.set_one_step(e.strict_drives);
                d.set_position(map.position_counts(j, q_target[j]).unwrap_or(0));
                drives.push(d);
            }
        }
        let last_counts = std::array::from_fn(|j| map.position_counts(j, q_target[j]).unwrap_or(0));
        Ok(Cell {
            drives,
            boot,
            period_s: p.control.period_s,
            last_counts,
            own_counter: 0,
            ft_od: sensor_od::dictionary(
                c.ft_node,
                (e.heartbeat_period_s * 1e3)
                    .round()
                    .clamp(1.0, f64::from(u16::MAX)) as u16,
                c.ft_tpdo_bases,
            ),
            ft_sdo: SdoServer::default(),
            aubo: (c.protocol == JointProtocol::AuboJoints).then_some(AuboCell {
                enabled: [false; JOINTS],
                lines: c.aubo.encoder_lines,
                measured: None,
                stepped: false,
            }),
            map,
            plant: ArmPlant::emulated(p, &q_target),
            state: [NmtState::PreOperational; NODES],
            q_target,
            syncs: 0,
            faults: BusFaults::new(&e.fault, p.control.period_s, default_node),
            rng: Rng::new(e.seed),
            heartbeat_period_s: e.heartbeat_period_s,
            // Not at once: a client still reading the handshake's `< ok >` wants it alone.
            next_heartbeat_s: e.heartbeat_period_s,
            heartbeat_every_syncs: (e.heartbeat_period_s / p.control.period_s).round().max(1.0) as u64,
            last_sync_s: None,
            snapshot: Snapshot {
                joints_rad: q_target,
                ..Snapshot::default()
            },
            rdt: None,
        })
    }

    /// Feed an RDT sensor with this cell's wrench: now the arm at rest at the start pose,
    /// then each period's.
    pub fn with_rdt(mut self, feed: WrenchFeed) -> Cell {
        feed.publish_period(&self.plant.period_wrench(), self.period_s, 0.0);
        self.rdt = Some(feed);
        self
    }

    /// The F/T node's dictionary, to edit as a tool would.
    pub fn sensor_dictionary_mut(&mut self) -> &mut Dictionary {
        &mut self.ft_od
    }

    /// Joint `j`'s CiA 402 drive (`can.protocol = "cia402"`), to edit as a tool would
    /// (tests of the console's refusals).
    pub fn drive_mut(&mut self, j: usize) -> Option<&mut Drive> {
        self.drives.get_mut(j)
    }

    /// The period whose faults apply now.
    fn period(&self) -> u64 {
        self.syncs.saturating_sub(1)
    }

    fn effect(&self, i: usize) -> Effect {
        self.faults.effect(self.period(), self.map.nodes()[i])
    }

    fn push(&self, m: &Message, out: &mut Vec<Outgoing>) {
        if let Ok(frame) = self.map.encode(m) {
            out.push(Outgoing { frame, delay_s: 0.0 });
        }
    }

    fn push_frame(&self, f: &Frame, out: &mut Vec<Outgoing>) {
        if let Some(frame) = can_frame(f) {
            out.push(Outgoing { frame, delay_s: 0.0 });
        }
    }

    fn heartbeat(&self, i: usize, out: &mut Vec<Outgoing>) {
        if let Some(d) = self.drives.get(i) {
            if !self.effect(i).silent {
                let mut f = Vec::new();
                d.heartbeat(&mut f);
                f.iter().for_each(|f| self.push_frame(f, out));
            }
            return;
        }
        if !self.effect(i).silent {
            let node = self.map.nodes()[i];
            self.push(
                &Message::Heartbeat {
                    node,
                    state: self.state[i],
                },
                out,
            );
        }
    }

    /// Heartbeats by the wall clock (`now_s`) while no SYNCs come: at start-up, or when
    /// the console has stopped.
    pub fn tick(&mut self, now_s: f64, out: &mut Vec<Outgoing>) {
        if self.aubo.is_some() {
            // AUBO's joints send nothing unasked.
            return;
        }
        for d in &mut self.drives {
            d.tick(now_s);
        }
        let syncing = self
            .last_sync_s
            .is_some_and(|t| now_s - t < self.heartbeat_period_s);
        if syncing || now_s < self.next_heartbeat_s {
            return;
        }
        self.next_heartbeat_s = now_s + self.heartbeat_period_s;
        for f in std::mem::take(&mut self.boot) {
            self.push_frame(&f, out);
        }
        for i in 0..NODES {
            self.heartbeat(i, out);
        }
    }

    /// The bus was idle up to `now_s`: the drives' watchdogs (their consumed heartbeat,
    /// their SYNC).
    pub fn idle(&mut self, now_s: f64, out: &mut Vec<Outgoing>) {
        let mut frames = Vec::new();
        for d in &mut self.drives {
            d.watch(now_s, &mut frames);
        }
        frames.iter().for_each(|f| self.push_frame(f, out));
    }

    /// One frame from the bus at `now_s` on the emulator's wall clock.
    pub fn on_frame(&mut self, f: &CanFrame, now_s: f64, out: &mut Vec<Outgoing>) {
        if self.aubo.is_some() {
            self.on_aubo_frame(f, out);
            return;
        }
        let ft = self.map.ft_node();
        if f.id() == SDO_REQUEST_BASE + u16::from(ft) {
            // No SDO in STOPPED (CiA 301).
            if self.state[FT_INDEX] != NmtState::Stopped && !self.effect(FT_INDEX).silent {
                if let Some(r) = self.ft_sdo.handle(&mut self.ft_od, f.data()) {
                    self.push_frame(&Frame::new(SDO_RESPONSE_BASE + u16::from(ft), &r), out);
                }
            }
            return;
        }
        if !self.drives.is_empty() && self.on_drive_frame(f, now_s, out) {
            return;
        }
        match self.map.decode(f) {
            Ok(Message::Nmt { command, node }) => self.nmt(command, node, out),
            Ok(Message::JointTarget { joint, counts }) => {
                let operational = self.state.get(joint) == Some(&NmtState::Operational);
                if let (true, Some(q)) = (operational, self.map.position_rad(joint, counts)) {
                    if let Some(t) = self.q_target.get_mut(joint) {
                        *t = q;
                    }
                }
            }
            Ok(Message::Sync { counter }) => {
                self.last_sync_s = Some(now_s);
                self.sync(counter, out);
                if self.syncs % self.heartbeat_every_syncs == 0 {
                    for i in 0..NODES {
                        self.heartbeat(i, out);
                    }
                }
                // Everything this SYNC gets on time is out: say so (lockstep runs wait for it).
                self.push(&Message::EndOfAnswers { counter }, out);
            }
            // Other nodes' traffic and anything undecodable: a node ignores it.
            _ => {}
        }
    }

    /// One period of AUBO's joints: the targets held act, and all measure.
    fn aubo_step(&mut self) {
        let counter = crate::can::protocol::next_sync_counter(self.own_counter);
        self.own_counter = counter;
        let m = self.physics(counter, 0.0);
        if let Some(a) = self.aubo.as_mut() {
            a.measured = m;
        }
    }

    /// A request to an AUBO joint (register protocol; nothing else is on its bus).
    fn on_aubo_frame(&mut self, f: &CanFrame, out: &mut Vec<Outgoing>) {
        match self.map.decode(f) {
            Ok(Message::RegisterRead {
                joint,
                register,
                bytes,
            }) => self.aubo_read(joint, register, bytes, out),
            Ok(Message::RegisterWrite {
                joint,
                register,
                ack,
                value,
                ..
            }) => self.aubo_write(joint, register, ack, value, out),
            _ => {}
        }
    }

    /// A register read: the position ends the period's polls after the last joint.
    fn aubo_read(&mut self, joint: usize, register: u8, bytes: u8, out: &mut Vec<Outgoing>) {
        let value = match register {
            aubo_register::ACTUAL_POSITION => match self.aubo_position(joint) {
                Some(c) => c,
                // The simulator's dropout silences the joints.
                None => return,
            },
            aubo_register::ENCODER_LINES => self.aubo.as_ref().map_or(0, |a| a.lines as i32),
            // No error; other registers read as zero.
            _ => 0,
        };
        if let Ok(frame) = self
            .map
            .encode(&register_reply(joint, aubo_command::READ, register, value, bytes))
        {
            self.answer_frame(joint, frame, out);
        }
        if register == aubo_register::ACTUAL_POSITION && joint == JOINTS - 1 {
            self.push(
                &Message::EndOfAnswers {
                    counter: self.own_counter,
                },
                out,
            );
        }
    }

    /// Joint `joint`'s measured position in counts; `None` in the simulator's dropout.
    fn aubo_position(&mut self, joint: usize) -> Option<i32> {
        // The period's first poll, without a period's writes since the last
        // step (the start, or a period whose targets did not all come):
        // the targets held act now, and all measure.
        if joint == 0 && !self.aubo.as_ref().is_some_and(|a| a.stepped) {
            self.aubo_step();
        }
        if joint == 0 {
            if let Some(a) = self.aubo.as_mut() {
                a.stepped = false;
            }
        }
        let q = self
            .aubo
            .as_ref()
            .and_then(|a| a.measured.as_ref())
            .map(|m| m.q_actual[joint]);
        q.and_then(|q| self.map.position_counts(joint, q))
    }

    /// A register write: a target (while enabled) or the enable, acknowledged if asked.
    fn aubo_write(&mut self, joint: usize, register: u8, ack: bool, value: i32, out: &mut Vec<Outgoing>) {
        let enabled = self.aubo.as_ref().is_some_and(|a| a.enabled[joint]);
        match register {
            aubo_register::TARGET_POSITION => {
                if let (true, Some(q), Some(t)) = (
                    enabled,
                    self.map.position_rad(joint, value),
                    self.q_target.get_mut(joint),
                ) {
                    *t = q;
                }
                // A register write acts at once: the last joint's target ends the
                // period's writes, and the arm moves on them from here (an RDT
                // sensor then streams the new force while the period runs out).
                if joint == JOINTS - 1 {
                    self.aubo_step();
                    if let Some(a) = self.aubo.as_mut() {
                        a.stepped = true;
                    }
                }
            }
            aubo_register::ENABLE => {
                if let Some(a) = self.aubo.as_mut() {
                    a.enabled[joint] = value != 0;
                }
            }
            _ => {}
        }
        if ack {
            if let Ok(frame) =
                self.map
                    .encode(&register_reply(joint, aubo_command::WRITE_ACK, register, 0, 0))
            {
                self.answer_frame(joint, frame, out);
            }
        }
    }

    /// A frame for the CiA 402 drives; false if it is the F/T node's to take as well (NMT)
    /// or not the drives' at all.
    fn on_drive_frame(&mut self, f: &CanFrame, now_s: f64, out: &mut Vec<Outgoing>) -> bool {
        let (id, data) = (f.id(), f.data());
        for d in &mut self.drives {
            d.tick(now_s);
        }
        if self.drives.iter().any(|d| d.is_sync(id)) {
            self.last_sync_s = Some(now_s);
            // A SYNC without the counter: the F/T frames and the end-of-answers carry the
            // cell's own count, as the console's master counts.
            let counter = data
                .first()
                .copied()
                .unwrap_or_else(|| crate::can::protocol::next_sync_counter(self.own_counter));
            self.own_counter = counter;
            self.sync402(data, counter, out);
            if self.syncs % self.heartbeat_every_syncs == 0 {
                for i in 0..NODES {
                    self.heartbeat(i, out);
                }
            }
            self.push(&Message::EndOfAnswers { counter }, out);
            return true;
        }
        let mut frames = Vec::new();
        for d in &mut self.drives {
            d.on_frame(id, data, &mut frames);
        }
        for (j, d) in self.drives.iter().enumerate() {
            self.state[j] = d.nmt();
        }
        frames.iter().for_each(|f| self.push_frame(f, out));
        // NMT reaches the F/T node too; everything else stops here.
        id != 0
    }

    fn nmt(&mut self, command: NmtCommand, node: u8, out: &mut Vec<Outgoing>) {
        // The drives took it themselves (on_drive_frame).
        let first = self.drives.len();
        for i in first..NODES {
            if node != 0 && self.map.nodes()[i] != node {
                continue;
            }
            self.state[i] = match command {
                NmtCommand::Start => NmtState::Operational,
                NmtCommand::Stop => NmtState::Stopped,
                NmtCommand::PreOperational => NmtState::PreOperational,
                NmtCommand::ResetNode | NmtCommand::ResetCommunication => NmtState::BootUp,
            };
            // A state change shows in the next heartbeat at once.
            self.heartbeat(i, out);
            if self.state[i] == NmtState::BootUp {
                self.state[i] = NmtState::PreOperational;
            }
        }
    }

    /// The targets held act (from the second SYNC on), and what the nodes measure now;
    /// `None` while the simulator's dropout silences every node. The period's physics
    /// began `started_ago_s` ago in wall time (a SYNC ends the period gone by; AUBO's
    /// target write starts one), for the RDT sensor that samples it at its own instants.
    fn physics(&mut self, counter: u8, started_ago_s: f64) -> Option<Measured> {
        self.syncs += 1;
        if self.syncs > 1 {
            self.plant.advance(&self.q_target);
        }
        // The simulator's own faults ([[sim.fault]]) act here; a dropout silences all.
        let (q_actual, w) = self.plant.report()?;
        if let Some(feed) = &self.rdt {
            feed.publish_period(&self.plant.period_wrench(), self.period_s, started_ago_s);
        }
        let (counts, saturated) = self.map.wrench_counts(w.to_array());
        self.snapshot.syncs = self.syncs;
        self.snapshot.counter = counter;
        self.snapshot.x_m = self.plant.tip().x_m;
        self.snapshot.f_n = self.plant.true_force_n();
        self.snapshot.wrench = self.map.wrench_from_counts(counts);
        for (j, q) in q_actual.iter().enumerate() {
            let c = self.map.position_counts(j, *q).unwrap_or(i32::MIN);
            self.snapshot.joints_rad[j] = self.map.position_rad(j, c).unwrap_or(f64::NAN);
        }
        Some(Measured {
            q_actual,
            counts,
            saturated,
        })
    }

    fn sync(&mut self, counter: u8, out: &mut Vec<Outgoing>) {
        let Some(Measured {
            q_actual,
            counts,
            saturated,
        }) = self.physics(counter, self.period_s)
        else {
            return;
        };
        for (j, q) in q_actual.iter().enumerate() {
            let c = self.map.position_counts(j, *q).unwrap_or(i32::MIN);
            let m = Message::JointActual {
                joint: j,
                counts: c,
                status: joint_status::ENABLED,
                counter,
            };
            self.answer(j, &m, out);
        }
        self.wrench_frames(&counts, saturated, counter, out);
    }

    /// A SYNC at the CiA 402 drives: each takes its RPDO and says where to go, the
    /// physics runs, and each reports the position its servo reached.
    fn sync402(&mut self, data: &[u8], counter: u8, out: &mut Vec<Outgoing>) {
        let mut frames = Vec::new();
        // This SYNC's period (`physics` counts it below), as the answers' faults see it.
        let nodes = self.map.nodes();
        let off: [bool; JOINTS] = std::array::from_fn(|j| self.faults.effect(self.syncs, nodes[j]).drive_off);
        for (j, d) in self.drives.iter_mut().enumerate() {
            // A drive_off fault acts at the SYNC, before the drive takes its RPDO.
            d.set_power(!off.get(j).copied().unwrap_or(false));
            let target = d.sync(data, &mut frames).target;
            if let Some(q) = target.and_then(|t| self.map.position_rad(j, t)) {
                self.q_target[j] = q;
            }
        }
        frames.iter().for_each(|f| self.push_frame(f, out));
        let Some(m) = self.physics(counter, self.period_s) else {
            return;
        };
        for j in 0..self.drives.len().min(JOINTS) {
            let c = self.map.position_counts(j, m.q_actual[j]).unwrap_or(i32::MIN);
            let v = f64::from(c.wrapping_sub(self.last_counts[j])) / self.period_s;
            self.last_counts[j] = c;
            let mut tpdo = Vec::new();
            self.drives[j].report(
                c,
                v.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32,
                &mut tpdo,
            );
            for f in &tpdo {
                if let Some(frame) = can_frame(f) {
                    self.answer_frame(j, frame, out);
                }
            }
        }
        self.wrench_frames(&m.counts, m.saturated, counter, out);
    }

    fn wrench_frames(&mut self, counts: &[i32; 6], saturated: bool, counter: u8, out: &mut Vec<Outgoing>) {
        let status = ft_status::OK | if saturated { ft_status::SATURATED } else { 0 };
        // What the frames carry, readable by SDO too.
        for (i, c) in counts.iter().enumerate() {
            self.ft_od.set(sensor_od::WRENCH, i as u8 + 1, i64::from(*c));
        }
        self.ft_od.set(sensor_od::STATUS, 0, i64::from(status));
        self.ft_od.set(sensor_od::SYNC_COUNT, 0, i64::from(counter));
        for k in 0..FT_FRAMES {
            let m = Message::Wrench {
                part: k,
                counts: [counts[2 * k], counts[2 * k + 1]],
                status,
                counter,
            };
            self.answer(FT_INDEX, &m, out);
        }
    }

    /// Node `i`'s TPDO through its active bus faults.
    fn answer(&mut self, i: usize, m: &Message, out: &mut Vec<Outgoing>) {
        if self.state[i] != NmtState::Operational {
            return;
        }
        if let Ok(frame) = self.map.encode(m) {
            self.answer_frame(i, frame, out);
        }
    }

    fn answer_frame(&mut self, i: usize, mut frame: CanFrame, out: &mut Vec<Outgoing>) {
        let e = self.effect(i);
        if e.lost || e.silent {
            return;
        }
        let data = frame.data();
        if e.wrong_dlc {
            frame = CanFrame::new(frame.id(), &data[..data.len().saturating_sub(1)]).unwrap_or(frame);
        }
        if e.garbage {
            let mut bytes = [0u8; 8];
            bytes
                .iter_mut()
                .for_each(|b| *b = (self.rng.next_u64() & 0xff) as u8);
            frame = CanFrame::new(frame.id(), &bytes[..frame.dlc()]).unwrap_or(frame);
            // And a stray frame: a random id and length.
            let id = (self.rng.next_u64() & 0x7ff) as u16;
            let len = (self.rng.next_u64() % 9) as usize;
            if let Ok(stray) = CanFrame::new(id, &bytes[..len]) {
                out.push(Outgoing {
                    frame: stray,
                    delay_s: 0.0,
                });
            }
        }
        out.push(Outgoing {
            frame,
            delay_s: e.late_s,
        });
    }
}

fn register_reply(joint: usize, command: u8, register: u8, value: i32, bytes: u8) -> Message {
    Message::RegisterReply {
        joint,
        command,
        register,
        value,
        bytes,
    }
}
