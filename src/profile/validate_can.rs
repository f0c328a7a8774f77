//! Validation of `[can]` and `[emulator]`: ids that collide on the bus,
//! scalings that cannot carry the sensor's range, watchdogs that could never trip.

use super::can::{BusFaultKind, CanParams, JointProtocol, TransportKind, MAX_BUS_FAULTS};
use super::Profile;
use crate::validate::{non_negative, positive, Check, Invalid, Num};

/// Largest 11-bit identifier.
const MAX_COB_ID: u16 = 0x7FF;
/// Largest magnitude an i24 field carries (−2^23 is the "no value" marker).
const I24_MAX: f64 = 8_388_607.0;

pub(super) fn triple(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", Num(v[0]), Num(v[1]), Num(v[2]))
}

impl Profile {
    pub(super) fn validate_can(&self) -> Check {
        if let Some(c) = &self.can {
            self.check_can(c)?;
        }
        self.check_emulator()
    }

    fn check_can(&self, c: &CanParams) -> Check {
        check_transport(c)?;
        self.check_ids(c)?;
        if c.protocol == JointProtocol::Saac && c.sync_counter == Some(false) {
            return Err(Invalid::new(
                "can.sync_counter",
                "false",
                "the project's own mapping (can.protocol = \"saac\") needs the SYNC counter: its TPDOs echo it",
            ));
        }
        positive("can.position_rad_per_count", c.position_rad_per_count)?;
        positive("can.force_n_per_count", c.force_n_per_count)?;
        positive("can.torque_nm_per_count", c.torque_nm_per_count)?;
        if c.protocol == JointProtocol::AuboJoints {
            check_aubo(c)?;
        }
        self.check_count_reach(c)?;
        positive("can.rx_timeout_s", c.rx_timeout_s)?;
        if c.rx_timeout_s >= self.control.period_s {
            return Err(Invalid::new(
                "can.rx_timeout_s",
                Num(c.rx_timeout_s),
                format!(
                    "must be shorter than control.period_s = {} s: the period must end in time",
                    Num(self.control.period_s)
                ),
            ));
        }
        if c.missing_periods == 0 {
            return Err(Invalid::new("can.missing_periods", 0, "must be >= 1"));
        }
        positive("can.heartbeat_timeout_s", c.heartbeat_timeout_s)?;
        positive("can.startup_timeout_s", c.startup_timeout_s)?;
        self.check_drive_watch(c)
    }

    /// Counts coarse enough that an i32 reaches the joint limit and an i24 the sensor's
    /// range.
    fn check_count_reach(&self, c: &CanParams) -> Check {
        if c.position_rad_per_count * f64::from(i32::MAX - 1) <= self.arm.joint_limit_rad {
            return Err(Invalid::new(
                "can.position_rad_per_count",
                Num(c.position_rad_per_count),
                "too fine: an i32 count cannot reach arm.joint_limit_rad",
            ));
        }
        if let Some(r) = self.limits.sensor_range_n {
            let top = c.force_n_per_count * I24_MAX;
            if top <= r {
                return Err(Invalid::new(
                    "can.force_n_per_count",
                    Num(c.force_n_per_count),
                    format!(
                        "too fine: an i24 count reaches {} N, below limits.sensor_range_n = {} N",
                        Num(top),
                        Num(r)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The CiA 402 master's watch of its drives: long enough for a command's answer, and
    /// wide enough for a move the arm may make.
    fn check_drive_watch(&self, c: &CanParams) -> Check {
        let period_s = self.control.period_s;
        let timeout = c.drive.state_timeout_s;
        positive("can.drive.state_timeout_s", timeout)?;
        // A command acts at the next SYNC and its statusword comes with the one after.
        if timeout < 2.0 * period_s * (1.0 - 1e-9) {
            return Err(Invalid::new(
                "can.drive.state_timeout_s",
                Num(timeout),
                format!(
                    "must be at least two control periods ({} s): a drive answers a command at the second SYNC",
                    Num(2.0 * period_s)
                ),
            ));
        }
        let bound = c.drive.following_error_rad;
        positive("can.drive.following_error_rad", bound)?;
        let step = self.arm.max_joint_speed_rad_per_s * period_s;
        if bound <= step {
            return Err(Invalid::new(
                "can.drive.following_error_rad",
                Num(bound),
                format!(
                    "must be above a period's travel at arm.max_joint_speed_rad_per_s ({} rad), or a move at that speed trips it",
                    Num(step)
                ),
            ));
        }
        Ok(())
    }

    /// Node ids 1–127, all different; every COB-id 11-bit and used once.
    fn check_ids(&self, c: &CanParams) -> Check {
        let mut nodes: Vec<(String, u8)> = c
            .joint_nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (format!("can.joint_nodes[{i}]"), *n))
            .collect();
        nodes.push(("can.ft_node".into(), c.ft_node));
        nodes.push(("can.console_node".into(), c.console_node));
        for (i, (key, n)) in nodes.iter().enumerate() {
            if !(1..=127).contains(n) {
                return Err(Invalid::new(key, n, "a CANopen node id is 1 to 127"));
            }
            if let Some((other, _)) = nodes[..i].iter().find(|(_, m)| m == n) {
                return Err(Invalid::new(key, n, format!("is also {other}")));
            }
        }
        let mut ids: Vec<(String, u32)> = vec![
            ("can.sync_cob_id".into(), u32::from(c.sync_cob_id)),
            ("can.nmt_cob_id".into(), u32::from(c.nmt_cob_id)),
            (
                "can.emulator_done_cob_id".into(),
                u32::from(c.emulator_done_cob_id),
            ),
        ];
        for (key, n) in &nodes {
            let n32 = u32::from(*n);
            ids.push((
                format!("can.heartbeat_base + {key}"),
                u32::from(c.heartbeat_base) + n32,
            ));
            ids.push((format!("can.emcy_base + {key}"), u32::from(c.emcy_base) + n32));
        }
        for (i, n) in c.joint_nodes.iter().enumerate() {
            let n32 = u32::from(*n);
            ids.push((
                format!("can.rpdo_base + can.joint_nodes[{i}]"),
                u32::from(c.rpdo_base) + n32,
            ));
            ids.push((
                format!("can.tpdo_base + can.joint_nodes[{i}]"),
                u32::from(c.tpdo_base) + n32,
            ));
        }
        for (k, b) in c.ft_tpdo_bases.iter().enumerate() {
            ids.push((
                format!("can.ft_tpdo_bases[{k}] + can.ft_node"),
                u32::from(*b) + u32::from(c.ft_node),
            ));
        }
        for (i, (key, id)) in ids.iter().enumerate() {
            if *id > u32::from(MAX_COB_ID) {
                return Err(Invalid::new(
                    key,
                    format!("{id:#05x}"),
                    "is not an 11-bit CAN id (max 0x7ff)",
                ));
            }
            if let Some((other, _)) = ids[..i].iter().find(|(_, j)| j == id) {
                return Err(Invalid::new(
                    key,
                    format!("{id:#05x}"),
                    format!("collides with {other} on the bus"),
                ));
            }
        }
        Ok(())
    }

    /// A `drive_off` fault hits a CiA 402 joint drive.
    fn check_drive_off(&self, node: Option<u8>, key: &str) -> Check {
        let Some(c) = &self.can else {
            return Ok(());
        };
        if c.protocol != JointProtocol::Cia402 {
            return Err(Invalid::new(
                key.replace(".node", ".kind"),
                "\"drive_off\"",
                "hits a CiA 402 drive: it needs can.protocol = \"cia402\"",
            ));
        }
        match node {
            Some(n) if n == c.ft_node => Err(Invalid::new(
                key,
                n,
                "is the F/T sensor's: kind = \"drive_off\" hits a joint drive (can.joint_nodes)",
            )),
            _ => Ok(()),
        }
    }

    fn check_emulator(&self) -> Check {
        let Some(e) = &self.emulator else {
            return Ok(());
        };
        positive("emulator.heartbeat_period_s", e.heartbeat_period_s)?;
        if let Some(c) = &self.can {
            if e.heartbeat_period_s >= c.heartbeat_timeout_s {
                return Err(Invalid::new(
                    "emulator.heartbeat_period_s",
                    Num(e.heartbeat_period_s),
                    format!(
                        "must be below can.heartbeat_timeout_s = {} s, or every node times out",
                        Num(c.heartbeat_timeout_s)
                    ),
                ));
            }
        }
        if e.fault.len() > MAX_BUS_FAULTS {
            return Err(Invalid::new(
                "emulator.fault",
                format!("{} entries", e.fault.len()),
                format!("at most {MAX_BUS_FAULTS}"),
            ));
        }
        let period_s = self.control.period_s;
        for (i, f) in e.fault.iter().enumerate() {
            let key = |name: &str| format!("emulator.fault[{i}].{name}");
            non_negative(&key("at"), f.at)?;
            positive(&key("duration"), f.duration)?;
            if f.duration < period_s * (1.0 - 1e-6) {
                return Err(Invalid::new(
                    key("duration"),
                    Num(f.duration),
                    format!("must be at least one control period ({} s)", Num(period_s)),
                ));
            }
            match (f.kind, f.value) {
                (BusFaultKind::Late, Some(v)) => {
                    if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                        return Err(Invalid::new(
                            key("value"),
                            Num(v),
                            "the delay must be > 0 and <= 1 s",
                        ));
                    }
                }
                (BusFaultKind::Late, None) => {
                    return Err(Invalid::new(
                        key("value"),
                        "(missing)",
                        "kind = \"late\" needs the delay in s",
                    ))
                }
                (kind, Some(v)) => {
                    return Err(Invalid::new(
                        key("value"),
                        Num(v),
                        format!("kind = \"{}\" takes no value", kind.name()),
                    ))
                }
                (_, None) => {}
            }
            if f.kind == BusFaultKind::DriveOff {
                self.check_drive_off(f.node, &key("node"))?;
            }
            if let (Some(node), Some(c)) = (f.node, &self.can) {
                if !c.joint_nodes.contains(&node) && node != c.ft_node {
                    return Err(Invalid::new(
                        key("node"),
                        node,
                        "is neither a joint's node nor the sensor's (can.joint_nodes, can.ft_node)",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The interface name (SocketCAN) or HOST:PORT (socketcand).
fn check_transport(c: &CanParams) -> Check {
    match c.transport {
        TransportKind::Socketcan => {
            if c.interface.is_empty() || c.interface.len() > 15 {
                return Err(Invalid::new(
                    "can.interface",
                    format!("{:?}", c.interface),
                    "needs a Linux interface name of 1 to 15 characters, e.g. \"can0\"",
                ));
            }
        }
        TransportKind::Socketcand => {
            let port_ok = c
                .address
                .rsplit_once(':')
                .is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok());
            if !port_ok {
                return Err(Invalid::new(
                    "can.address",
                    format!("{:?}", c.address),
                    "needs HOST:PORT, e.g. \"127.0.0.1:29536\"",
                ));
            }
        }
        TransportKind::Inproc => {}
    }
    Ok(())
}

/// AUBO's joints: gears and encoder lines that are not zero.
fn check_aubo(c: &CanParams) -> Check {
    if let Some(i) = c.aubo.gear.iter().position(|g| *g == 0) {
        return Err(Invalid::new(
            format!("can.aubo.gear[{i}]"),
            0,
            "a gear ratio is 1 or more",
        ));
    }
    if c.aubo.encoder_lines == 0 {
        return Err(Invalid::new(
            "can.aubo.encoder_lines",
            0,
            "an encoder has 1 line or more",
        ));
    }
    Ok(())
}
