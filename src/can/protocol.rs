//! The cell's frames (docs/can.md, profiles/aubo-i5.dbc): encode and decode, pure.
//! CANopen-style: the console is the master; it sends SYNC and one RPDO per joint, each
//! joint answers SYNC with a TPDO, the F/T sensor with three. Ids, scaling and byte order
//! come from the profile's `[can]` table.
//!
//! Decoding trusts nothing: an unknown id, a wrong length or an impossible value is an
//! error, never a guess. Positions and wrench values carry a "no value" marker (the most
//! negative count), which decodes to `None` / NaN, so a sensor's own fault stays visible.

use crate::can_frame::CanFrame;
use crate::profile::can::{ByteOrder, CanParams, JointProtocol};

pub const JOINTS: usize = 6;
/// The sensor's TPDOs: (Fx, Fy), (Fz, Tx), (Ty, Tz).
pub const FT_FRAMES: usize = 3;
/// SYNC counter range (CiA 301: 1 to 240, then back to 1).
pub const SYNC_COUNTER_MAX: u8 = 240;
/// i32 position count that means "no valid position".
pub const POSITION_INVALID: i32 = i32::MIN;
/// i24 wrench count that means "no valid value".
pub const I24_INVALID: i32 = -(1 << 23);
pub const I24_MAX: i32 = (1 << 23) - 1;

pub const JOINT_RPDO_LEN: usize = 4;
/// CiA 402 RPDO1 {controlword u16, target position i32} and TPDO1 {statusword u16,
/// position actual i32}, little-endian as CiA 301 has every PDO.
pub const DRIVE_PDO_LEN: usize = 6;
pub const JOINT_TPDO_LEN: usize = 7;
pub const FT_TPDO_LEN: usize = 8;
pub const SYNC_LEN: usize = 1;
pub const HEARTBEAT_LEN: usize = 1;
pub const NMT_LEN: usize = 2;
pub const EMCY_LEN: usize = 8;
/// AUBO joints answer from 0x100 + the joint's id.
pub const AUBO_REPLY_BASE: u32 = 0x100;

/// AUBO joint registers (reconstructed, see `JointProtocol::AuboJoints`).
pub mod aubo_register {
    pub const ERROR: u8 = 0x04;
    pub const ENABLE: u8 = 0x0A;
    pub const CLEAR_ERROR: u8 = 0x0F;
    pub const ACTUAL_POSITION: u8 = 0x14;
    pub const ENCODER_LINES: u8 = 0x24;
    pub const TARGET_POSITION: u8 = 0x36;
}

/// AUBO joint commands (D0).
pub mod aubo_command {
    pub const READ: u8 = 0x01;
    pub const WRITE_ACK: u8 = 0x02;
    pub const WRITE: u8 = 0x03;
}

/// Bits of a joint's status word.
pub mod joint_status {
    /// The drive follows its target.
    pub const ENABLED: u16 = 1 << 0;
    /// The drive has a fault (it also sends EMCY).
    pub const FAULT: u16 = 1 << 3;
    pub const WARNING: u16 = 1 << 7;
    /// The drive's own limit acted.
    pub const LIMIT: u16 = 1 << 11;
}

/// Bits of the sensor's status byte.
pub mod ft_status {
    /// Measuring.
    pub const OK: u8 = 1 << 0;
    /// A value was clipped to the i24 range.
    pub const SATURATED: u8 = 1 << 1;
    pub const FAULT: u8 = 1 << 3;
}

pub use crate::canopen::nmt::{NmtCommand, NmtState};

/// One message of the protocol, in counts (scaling is separate: see `CanMap`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Message {
    Sync {
        counter: u8,
    },
    /// RPDO: joint `joint` (0–5) to this position.
    JointTarget {
        joint: usize,
        counts: i32,
    },
    /// TPDO: joint `joint`'s actual position and status, sampled at the SYNC `counter`.
    JointActual {
        joint: usize,
        counts: i32,
        status: u16,
        counter: u8,
    },
    /// CiA 402 RPDO1 of joint `joint`: controlword and target position.
    DriveTarget {
        joint: usize,
        controlword: u16,
        counts: i32,
    },
    /// CiA 402 TPDO1 of joint `joint`: statusword and position actual value.
    DriveActual {
        joint: usize,
        statusword: u16,
        counts: i32,
    },
    /// AUBO joint register protocol: read `bytes` (1–4) of a register (DLC 3).
    RegisterRead {
        joint: usize,
        register: u8,
        bytes: u8,
    },
    /// A register write of `bytes` (1–4), little-endian, with or without acknowledge.
    RegisterWrite {
        joint: usize,
        register: u8,
        ack: bool,
        value: i32,
        bytes: u8,
    },
    /// From 0x100 + joint: a read's value (`command` 0x01, `bytes` of it), or a write's
    /// acknowledge (`command` 0x02, DLC 3).
    RegisterReply {
        joint: usize,
        command: u8,
        register: u8,
        value: i32,
        bytes: u8,
    },
    /// TPDO `part` (0–2) of the sensor: two i24 values, its status, the SYNC counter.
    Wrench {
        part: usize,
        counts: [i32; 2],
        status: u8,
        counter: u8,
    },
    Heartbeat {
        node: u8,
        state: NmtState,
    },
    /// Node 0 addresses every node.
    Nmt {
        command: NmtCommand,
        node: u8,
    },
    /// Error code 0 is "error reset / no error".
    Emcy {
        node: u8,
        code: u16,
        register: u8,
    },
    /// The emulator has sent every answer to SYNC `counter` (emulated cells only).
    EndOfAnswers {
        counter: u8,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("unknown CAN id {0:#05x}")]
    UnknownId(u16),
    #[error("CAN id {id:#05x}: {got} data bytes, the protocol has {expected}")]
    Length { id: u16, expected: usize, got: usize },
    #[error("CAN id {id:#05x}: {what}")]
    Value { id: u16, what: &'static str },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("no joint {0} (joints are 0 to 5)")]
    Joint(usize),
    #[error("no sensor frame {0} (frames are 0 to 2)")]
    Part(usize),
    #[error("node {0} is not on this bus")]
    Node(u8),
}

/// What an id means, for an O(1) lookup.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Free,
    Sync,
    Nmt,
    JointRpdo(u8),
    JointTpdo(u8),
    DriveRpdo(u8),
    DriveTpdo(u8),
    AuboRequest(u8),
    AuboReply(u8),
    FtTpdo(u8),
    Heartbeat(u8),
    Emcy(u8),
    Done,
}

const ID_SPACE: usize = 0x800;

/// The frame mapping of one profile.
#[derive(Debug, Clone)]
pub struct CanMap {
    joint_nodes: [u8; JOINTS],
    ft_node: u8,
    sync_id: u16,
    /// SYNC carries the counter (0x1019 > 1); CiA 402 cells default to none.
    sync_counter: bool,
    nmt_id: u16,
    rpdo_base: u16,
    tpdo_base: u16,
    ft_tpdo_bases: [u16; FT_FRAMES],
    heartbeat_base: u16,
    emcy_base: u16,
    done_id: u16,
    order: ByteOrder,
    /// Each joint's scaling (the AUBO joints differ by gear).
    position_rad_per_count: [f64; JOINTS],
    force_n_per_count: f64,
    torque_nm_per_count: f64,
    slots: Box<[Slot; ID_SPACE]>,
}

impl CanMap {
    /// From a validated `[can]` table (ids distinct and 11-bit). An id that would not fit
    /// is left out of the lookup, so it can only ever decode as unknown.
    pub fn new(p: &CanParams) -> CanMap {
        let mut slots = Box::new([Slot::Free; ID_SPACE]);
        let mut put = |id: u32, s: Slot| {
            if let Some(slot) = usize::try_from(id).ok().and_then(|i| slots.get_mut(i)) {
                *slot = s;
            }
        };
        put(u32::from(p.sync_cob_id), Slot::Sync);
        put(u32::from(p.nmt_cob_id), Slot::Nmt);
        put(u32::from(p.emulator_done_cob_id), Slot::Done);
        for (j, n) in p.joint_nodes.iter().enumerate() {
            let n32 = u32::from(*n);
            let jj = j as u8;
            match p.protocol {
                JointProtocol::Cia402 => {
                    put(u32::from(p.rpdo_base) + n32, Slot::DriveRpdo(jj));
                    put(u32::from(p.tpdo_base) + n32, Slot::DriveTpdo(jj));
                }
                JointProtocol::Saac => {
                    put(u32::from(p.rpdo_base) + n32, Slot::JointRpdo(jj));
                    put(u32::from(p.tpdo_base) + n32, Slot::JointTpdo(jj));
                }
                JointProtocol::AuboJoints => {
                    put(n32, Slot::AuboRequest(jj));
                    put(AUBO_REPLY_BASE + n32, Slot::AuboReply(jj));
                }
            }
        }
        for (k, b) in p.ft_tpdo_bases.iter().enumerate() {
            put(u32::from(*b) + u32::from(p.ft_node), Slot::FtTpdo(k as u8));
        }
        for n in p.joint_nodes.iter().chain(std::iter::once(&p.ft_node)) {
            put(u32::from(p.heartbeat_base) + u32::from(*n), Slot::Heartbeat(*n));
            put(u32::from(p.emcy_base) + u32::from(*n), Slot::Emcy(*n));
        }
        CanMap {
            joint_nodes: p.joint_nodes,
            ft_node: p.ft_node,
            sync_id: p.sync_cob_id,
            sync_counter: p.sync_counter(),
            nmt_id: p.nmt_cob_id,
            rpdo_base: p.rpdo_base,
            tpdo_base: p.tpdo_base,
            ft_tpdo_bases: p.ft_tpdo_bases,
            heartbeat_base: p.heartbeat_base,
            emcy_base: p.emcy_base,
            done_id: p.emulator_done_cob_id,
            order: p.byte_order,
            position_rad_per_count: p.joint_rad_per_count(),
            force_n_per_count: p.force_n_per_count,
            torque_nm_per_count: p.torque_nm_per_count,
            slots,
        }
    }

    pub fn joint_nodes(&self) -> [u8; JOINTS] {
        self.joint_nodes
    }

    pub fn ft_node(&self) -> u8 {
        self.ft_node
    }

    /// Every node: the six joints, then the sensor.
    pub fn nodes(&self) -> [u8; JOINTS + 1] {
        let j = self.joint_nodes;
        [j[0], j[1], j[2], j[3], j[4], j[5], self.ft_node]
    }

    fn is_node(&self, node: u8) -> bool {
        self.nodes().contains(&node)
    }

    pub fn encode(&self, m: &Message) -> Result<CanFrame, EncodeError> {
        let mut d = [0u8; 8];
        let (id, len) = match *m {
            Message::Sync { counter } => {
                d[0] = counter;
                (self.sync_id, if self.sync_counter { SYNC_LEN } else { 0 })
            }
            Message::EndOfAnswers { counter } => {
                d[0] = counter;
                (self.done_id, SYNC_LEN)
            }
            Message::DriveTarget {
                joint,
                controlword,
                counts,
            } => self.put_drive_pdo(&mut d, self.rpdo_base, joint, controlword, counts)?,
            Message::DriveActual {
                joint,
                statusword,
                counts,
            } => self.put_drive_pdo(&mut d, self.tpdo_base, joint, statusword, counts)?,
            Message::JointTarget { joint, counts } => {
                let node = self.joint_node(joint)?;
                put_i32(self.order, &mut d[0..4], counts);
                (self.rpdo_base + u16::from(node), JOINT_RPDO_LEN)
            }
            Message::JointActual {
                joint,
                counts,
                status,
                counter,
            } => self.put_joint_actual(&mut d, joint, counts, status, counter)?,
            Message::Wrench {
                part,
                counts,
                status,
                counter,
            } => self.put_wrench(&mut d, part, counts, status, counter)?,
            Message::Heartbeat { node, state } => {
                self.bus_node(node)?;
                d[0] = state.byte();
                (self.heartbeat_base + u16::from(node), HEARTBEAT_LEN)
            }
            Message::Nmt { command, node } => {
                if node != 0 {
                    self.bus_node(node)?;
                }
                d[0] = command.byte();
                d[1] = node;
                (self.nmt_id, NMT_LEN)
            }
            Message::Emcy { node, code, register } => self.put_emcy(&mut d, node, code, register)?,
            Message::RegisterRead {
                joint,
                register,
                bytes,
            } => self.put_register(&mut d, 0, joint, aubo_command::READ, register, &[bytes])?,
            Message::RegisterWrite {
                joint,
                register,
                ack,
                value,
                bytes,
            } => self.put_register_write(&mut d, joint, register, ack, value, bytes)?,
            Message::RegisterReply {
                joint,
                command,
                register,
                value,
                bytes,
            } => self.put_register_reply(&mut d, joint, command, register, value, bytes)?,
        };
        // Ids were validated 11-bit; a profile that slipped past fails here, not on the bus.
        CanFrame::new(id, &d[..len]).map_err(|_| EncodeError::Node(0))
    }

    fn joint_node(&self, joint: usize) -> Result<u8, EncodeError> {
        self.joint_nodes
            .get(joint)
            .copied()
            .ok_or(EncodeError::Joint(joint))
    }

    fn bus_node(&self, node: u8) -> Result<(), EncodeError> {
        if self.is_node(node) {
            Ok(())
        } else {
            Err(EncodeError::Node(node))
        }
    }

    /// A CiA 402 PDO (RPDO1 or TPDO1 by `base`): the control or status word, the position.
    fn put_drive_pdo(
        &self,
        d: &mut [u8; 8],
        base: u16,
        joint: usize,
        word: u16,
        counts: i32,
    ) -> Result<(u16, usize), EncodeError> {
        let node = self.joint_node(joint)?;
        d[0..2].copy_from_slice(&word.to_le_bytes());
        d[2..6].copy_from_slice(&counts.to_le_bytes());
        Ok((base + u16::from(node), DRIVE_PDO_LEN))
    }

    fn put_joint_actual(
        &self,
        d: &mut [u8; 8],
        joint: usize,
        counts: i32,
        status: u16,
        counter: u8,
    ) -> Result<(u16, usize), EncodeError> {
        let node = self.joint_node(joint)?;
        put_i32(self.order, &mut d[0..4], counts);
        put_u16(self.order, &mut d[4..6], status);
        d[6] = counter;
        Ok((self.tpdo_base + u16::from(node), JOINT_TPDO_LEN))
    }

    fn put_wrench(
        &self,
        d: &mut [u8; 8],
        part: usize,
        counts: [i32; 2],
        status: u8,
        counter: u8,
    ) -> Result<(u16, usize), EncodeError> {
        let base = *self.ft_tpdo_bases.get(part).ok_or(EncodeError::Part(part))?;
        put_i24(self.order, &mut d[0..3], counts[0]);
        put_i24(self.order, &mut d[3..6], counts[1]);
        d[6] = status;
        d[7] = counter;
        Ok((base + u16::from(self.ft_node), FT_TPDO_LEN))
    }

    fn put_emcy(
        &self,
        d: &mut [u8; 8],
        node: u8,
        code: u16,
        register: u8,
    ) -> Result<(u16, usize), EncodeError> {
        self.bus_node(node)?;
        // CiA 301 fixes EMCY as little-endian whatever the PDOs use.
        d[0..2].copy_from_slice(&code.to_le_bytes());
        d[2] = register;
        Ok((self.emcy_base + u16::from(node), EMCY_LEN))
    }

    /// An AUBO joint frame at `base` + the joint's id: command, register, then `payload`.
    fn put_register(
        &self,
        d: &mut [u8; 8],
        base: u16,
        joint: usize,
        command: u8,
        register: u8,
        payload: &[u8],
    ) -> Result<(u16, usize), EncodeError> {
        let node = self.joint_node(joint)?;
        d[0] = command;
        d[1] = register;
        d[2..2 + payload.len()].copy_from_slice(payload);
        Ok((base + u16::from(node), 2 + payload.len()))
    }

    /// A write of `bytes` (1 to 4) of `value`, little-endian.
    fn put_register_write(
        &self,
        d: &mut [u8; 8],
        joint: usize,
        register: u8,
        ack: bool,
        value: i32,
        bytes: u8,
    ) -> Result<(u16, usize), EncodeError> {
        let command = if ack {
            aubo_command::WRITE_ACK
        } else {
            aubo_command::WRITE
        };
        let n = usize::from(bytes.clamp(1, 4));
        self.put_register(d, 0, joint, command, register, &value.to_le_bytes()[..n])
    }

    /// A read's value (DLC 3 to 6), or a write's acknowledge (DLC 3).
    fn put_register_reply(
        &self,
        d: &mut [u8; 8],
        joint: usize,
        command: u8,
        register: u8,
        value: i32,
        bytes: u8,
    ) -> Result<(u16, usize), EncodeError> {
        let base = AUBO_REPLY_BASE as u16;
        if command == aubo_command::READ {
            let n = usize::from(bytes.clamp(1, 4));
            self.put_register(d, base, joint, command, register, &value.to_le_bytes()[..n])
        } else {
            self.put_register(d, base, joint, command, register, &[0])
        }
    }

    pub fn decode(&self, f: &CanFrame) -> Result<Message, DecodeError> {
        let id = f.id();
        let slot = self.slots.get(usize::from(id)).copied().unwrap_or(Slot::Free);
        let d = f.data();
        let want = |expected: usize| want_len(id, d, expected);
        match slot {
            Slot::Free => Err(DecodeError::UnknownId(id)),
            Slot::Sync => self.decode_sync(id, d),
            Slot::Nmt => self.decode_nmt(id, d),
            Slot::JointRpdo(j) => {
                want(JOINT_RPDO_LEN)?;
                Ok(Message::JointTarget {
                    joint: usize::from(j),
                    counts: get_i32(self.order, &d[0..4]),
                })
            }
            Slot::JointTpdo(j) => {
                want(JOINT_TPDO_LEN)?;
                Ok(Message::JointActual {
                    joint: usize::from(j),
                    counts: get_i32(self.order, &d[0..4]),
                    status: get_u16(self.order, &d[4..6]),
                    counter: d[6],
                })
            }
            Slot::DriveRpdo(j) => {
                want(DRIVE_PDO_LEN)?;
                Ok(Message::DriveTarget {
                    joint: usize::from(j),
                    controlword: u16::from_le_bytes([d[0], d[1]]),
                    counts: i32::from_le_bytes([d[2], d[3], d[4], d[5]]),
                })
            }
            Slot::DriveTpdo(j) => {
                want(DRIVE_PDO_LEN)?;
                Ok(Message::DriveActual {
                    joint: usize::from(j),
                    statusword: u16::from_le_bytes([d[0], d[1]]),
                    counts: i32::from_le_bytes([d[2], d[3], d[4], d[5]]),
                })
            }
            Slot::AuboRequest(j) => decode_aubo_request(id, usize::from(j), d),
            Slot::AuboReply(j) => decode_aubo_reply(id, usize::from(j), d),
            Slot::FtTpdo(k) => {
                want(FT_TPDO_LEN)?;
                Ok(Message::Wrench {
                    part: usize::from(k),
                    counts: [get_i24(self.order, &d[0..3]), get_i24(self.order, &d[3..6])],
                    status: d[6],
                    counter: d[7],
                })
            }
            Slot::Heartbeat(node) => {
                want(HEARTBEAT_LEN)?;
                let state = NmtState::from_byte(d[0]).ok_or(DecodeError::Value {
                    id,
                    what: "unknown NMT state in a heartbeat",
                })?;
                Ok(Message::Heartbeat { node, state })
            }
            Slot::Done => {
                want(SYNC_LEN)?;
                Ok(Message::EndOfAnswers { counter: d[0] })
            }
            Slot::Emcy(node) => {
                want(EMCY_LEN)?;
                Ok(Message::Emcy {
                    node,
                    code: u16::from_le_bytes([d[0], d[1]]),
                    register: d[2],
                })
            }
        }
    }

    fn decode_sync(&self, id: u16, d: &[u8]) -> Result<Message, DecodeError> {
        if !self.sync_counter {
            // Without the counter (our own SYNC, echoed): counter 0.
            want_len(id, d, 0)?;
            return Ok(Message::Sync { counter: 0 });
        }
        want_len(id, d, SYNC_LEN)?;
        if d[0] == 0 || d[0] > SYNC_COUNTER_MAX {
            return Err(DecodeError::Value {
                id,
                what: "SYNC counter outside 1..240",
            });
        }
        Ok(Message::Sync { counter: d[0] })
    }

    fn decode_nmt(&self, id: u16, d: &[u8]) -> Result<Message, DecodeError> {
        want_len(id, d, NMT_LEN)?;
        let command = NmtCommand::from_byte(d[0]).ok_or(DecodeError::Value {
            id,
            what: "unknown NMT command",
        })?;
        if d[1] != 0 && !self.is_node(d[1]) {
            return Err(DecodeError::Value {
                id,
                what: "NMT for a node not on this bus",
            });
        }
        Ok(Message::Nmt { command, node: d[1] })
    }

    /// Counts for joint `j`'s angle; `None` for a non-finite angle or one the i32 cannot
    /// carry.
    pub fn position_counts(&self, j: usize, rad: f64) -> Option<i32> {
        let c = (rad / self.position_rad_per_count.get(j)?).round();
        // Strictly inside, so the invalid marker (i32::MIN) is never produced.
        (c.is_finite() && c > f64::from(i32::MIN) && c <= f64::from(i32::MAX)).then_some(c as i32)
    }

    /// Joint `j`'s angle of a count; `None` for the "no value" marker.
    pub fn position_rad(&self, j: usize, counts: i32) -> Option<f64> {
        let scale = *self.position_rad_per_count.get(j)?;
        (counts != POSITION_INVALID).then(|| f64::from(counts) * scale)
    }

    /// Counts of a wrench `[Fx, Fy, Fz, Tx, Ty, Tz]` in the order of the three frames, and
    /// whether any value had to be clipped. NaN becomes the "no value" marker.
    pub fn wrench_counts(&self, w: [f64; 6]) -> ([i32; 6], bool) {
        let mut out = [0i32; 6];
        let mut saturated = false;
        for (i, v) in w.iter().enumerate() {
            let scale = if i < 3 {
                self.force_n_per_count
            } else {
                self.torque_nm_per_count
            };
            let c = (v / scale).round();
            out[i] = if c.is_nan() {
                I24_INVALID
            } else if c.abs() > f64::from(I24_MAX) {
                saturated = true;
                // The cast is exact: the value is ±I24_MAX.
                (f64::from(I24_MAX) * c.signum()) as i32
            } else {
                c as i32
            };
        }
        (out, saturated)
    }

    /// The wrench of six counts; the "no value" marker becomes NaN.
    pub fn wrench_from_counts(&self, c: [i32; 6]) -> [f64; 6] {
        let mut w = [0.0; 6];
        for (i, (out, count)) in w.iter_mut().zip(c).enumerate() {
            let scale = if i < 3 {
                self.force_n_per_count
            } else {
                self.torque_nm_per_count
            };
            *out = if count == I24_INVALID {
                f64::NAN
            } else {
                f64::from(count) * scale
            };
        }
        w
    }
}

fn want_len(id: u16, d: &[u8], expected: usize) -> Result<(), DecodeError> {
    if d.len() == expected {
        Ok(())
    } else {
        Err(DecodeError::Length {
            id,
            expected,
            got: d.len(),
        })
    }
}

/// From the console to AUBO joint `joint`: a register read or write.
fn decode_aubo_request(id: u16, joint: usize, d: &[u8]) -> Result<Message, DecodeError> {
    match (d.first().copied(), d.len()) {
        (Some(aubo_command::READ), 3) if (1..=4).contains(&d[2]) => Ok(Message::RegisterRead {
            joint,
            register: d[1],
            bytes: d[2],
        }),
        (Some(c @ (aubo_command::WRITE_ACK | aubo_command::WRITE)), 3..=6) => Ok(Message::RegisterWrite {
            joint,
            register: d[1],
            ack: c == aubo_command::WRITE_ACK,
            value: le_value(&d[2..]),
            bytes: (d.len() - 2) as u8,
        }),
        _ => Err(DecodeError::Value {
            id,
            what: "not an AUBO joint request (0x01 read, DLC 3; 0x02/0x03 write, DLC 3-6)",
        }),
    }
}

/// From AUBO joint `joint` (0x100 + its id): a read's value or a write's acknowledge.
fn decode_aubo_reply(id: u16, joint: usize, d: &[u8]) -> Result<Message, DecodeError> {
    match (d.first().copied(), d.len()) {
        (Some(aubo_command::READ), 3..=6) => Ok(Message::RegisterReply {
            joint,
            command: aubo_command::READ,
            register: d[1],
            value: le_value(&d[2..]),
            bytes: (d.len() - 2) as u8,
        }),
        (Some(aubo_command::WRITE_ACK), 3) => Ok(Message::RegisterReply {
            joint,
            command: aubo_command::WRITE_ACK,
            register: d[1],
            value: 0,
            bytes: 0,
        }),
        _ => Err(DecodeError::Value {
            id,
            what: "not an AUBO joint reply (0x01 with 1-4 bytes, or a write acknowledge)",
        }),
    }
}

/// A little-endian value of 1 to 4 bytes, sign-extended from its top byte (a shorter
/// register reads as what it is: positions are i32).
fn le_value(b: &[u8]) -> i32 {
    let n = b.len().min(4);
    if n == 0 {
        return 0;
    }
    let mut v = [0u8; 4];
    v[..n].copy_from_slice(&b[..n]);
    let shift = 8 * (4 - n as u32);
    (i32::from_le_bytes(v) << shift) >> shift
}

/// The SYNC counter after `c` (1..=240, then 1 again).
pub fn next_sync_counter(c: u8) -> u8 {
    if c >= SYNC_COUNTER_MAX {
        1
    } else {
        c + 1
    }
}

fn put_i32(order: ByteOrder, d: &mut [u8], v: i32) {
    d.copy_from_slice(&match order {
        ByteOrder::Little => v.to_le_bytes(),
        ByteOrder::Big => v.to_be_bytes(),
    });
}

fn get_i32(order: ByteOrder, d: &[u8]) -> i32 {
    let b = [d[0], d[1], d[2], d[3]];
    match order {
        ByteOrder::Little => i32::from_le_bytes(b),
        ByteOrder::Big => i32::from_be_bytes(b),
    }
}

fn put_u16(order: ByteOrder, d: &mut [u8], v: u16) {
    d.copy_from_slice(&match order {
        ByteOrder::Little => v.to_le_bytes(),
        ByteOrder::Big => v.to_be_bytes(),
    });
}

fn get_u16(order: ByteOrder, d: &[u8]) -> u16 {
    let b = [d[0], d[1]];
    match order {
        ByteOrder::Little => u16::from_le_bytes(b),
        ByteOrder::Big => u16::from_be_bytes(b),
    }
}

/// The low 24 bits of `v`, two's complement.
fn put_i24(order: ByteOrder, d: &mut [u8], v: i32) {
    let b = v.to_le_bytes();
    match order {
        ByteOrder::Little => d.copy_from_slice(&b[0..3]),
        ByteOrder::Big => d.copy_from_slice(&[b[2], b[1], b[0]]),
    }
}

fn get_i24(order: ByteOrder, d: &[u8]) -> i32 {
    let (lo, mid, hi) = match order {
        ByteOrder::Little => (d[0], d[1], d[2]),
        ByteOrder::Big => (d[2], d[1], d[0]),
    };
    // Sign-extend from bit 23.
    (i32::from_le_bytes([lo, mid, hi, 0]) << 8) >> 8
}

#[cfg(test)]
mod tests;
