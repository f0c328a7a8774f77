//! Validation of `[cell]` (which parts make a cell, and the tables they need), `[arm]`
//! (the real arm's kinematics and tool) and `[arcs]` (the cabinet interface).

use super::arcs::{ArcsFaultKind, ArcsParams, MAX_ARCS_FAULTS};
use super::arm::{ArmKind, SensorKind};
use super::netft::{NetftParams, MAX_NETFT_FAULTS, RATE_RANGE_HZ};
use super::validate_can::triple;
use super::Profile;
use crate::validate::{non_negative, positive, Check, Invalid, Num};

/// The work frame's orientation: one of `work_rpy_rad` and `work_rotation`, finite, and a
/// rotation (orthonormal rows, determinant +1).
fn check_work_rotation(a: &super::arm::ArmParams) -> Check {
    if !a.work_rpy_rad.iter().all(|v| v.is_finite()) {
        return Err(Invalid::new(
            "arm.work_rpy_rad",
            triple(a.work_rpy_rad),
            "must be finite angles, rad",
        ));
    }
    let Some(rows) = &a.work_rotation else {
        return Ok(());
    };
    let shown = || {
        let r: Vec<String> = rows.iter().map(|r| triple(*r)).collect();
        format!("[{}]", r.join(", "))
    };
    if a.work_rpy_rad != [0.0; 3] {
        return Err(Invalid::new(
            "arm.work_rotation",
            shown(),
            "give the work frame's orientation once: arm.work_rpy_rad or arm.work_rotation, not both",
        ));
    }
    super::arm::rotation_from_rows(rows)
        .map(|_| ())
        .map_err(|e| Invalid::new("arm.work_rotation", shown(), format!("is not a rotation: {e}")))
}

/// Whether `host:port` has a host and a port number.
pub(super) fn host_port_ok(address: &str) -> bool {
    address
        .rsplit_once(':')
        .is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok())
}

impl Profile {
    pub(super) fn validate_cell(&self) -> Check {
        let (arm, sensor) = (self.cell.arm, self.cell.sensor);
        // A sensor on the arm's own link goes with that arm; the Ethernet F/T sensor is a
        // device of its own and joins any arm.
        if super::arm::cell_name(arm, sensor).is_none() {
            return Err(Invalid::new(
                "cell.sensor",
                format!("{:?}", sensor.name()),
                format!(
                    "cannot go with cell.arm = {:?}: the sensor must be {:?} (the sensor on the arm's own link)",
                    arm.name(),
                    arm.name()
                ),
            ));
        }
        let aubo = self
            .can
            .as_ref()
            .is_some_and(|c| c.protocol == crate::profile::can::JointProtocol::AuboJoints);
        if arm == ArmKind::Can && sensor == SensorKind::Can && aubo {
            return Err(Invalid::new(
                "cell.sensor",
                "\"can\"",
                "the AUBO joint bus (can.protocol = \"aubo_joints\") has no SYNC and no F/T node: use sensor = \"netft\"",
            ));
        }
        if arm == ArmKind::Can && self.can.is_none() {
            return Err(Invalid::new(
                "cell.arm",
                "\"can\"",
                "needs a [can] table (the frame mapping and the transport)",
            ));
        }
        if arm == ArmKind::Arcs && self.arcs.is_none() {
            return Err(Invalid::new(
                "cell.arm",
                "\"arcs\"",
                "needs an [arcs] table (the cabinet's address and the servo settings)",
            ));
        }
        if sensor == SensorKind::Netft && self.netft.is_none() {
            return Err(Invalid::new(
                "cell.sensor",
                "\"netft\"",
                "needs a [netft] table (the sensor's address and calibration)",
            ));
        }
        self.check_arm()?;
        if let Some(a) = &self.arcs {
            self.check_arcs(a)?;
        }
        if let Some(n) = &self.netft {
            check_netft(n)?;
        }
        Ok(())
    }

    fn check_arm(&self) -> Check {
        let a = &self.arm;
        if !(a.joint_limit_rad.is_finite()
            && a.joint_limit_rad > 0.0
            && a.joint_limit_rad <= std::f64::consts::PI)
        {
            return Err(Invalid::new(
                "arm.joint_limit_rad",
                Num(a.joint_limit_rad),
                "must be > 0 and <= pi",
            ));
        }
        for (i, q) in a.q_seed_rad.iter().enumerate() {
            if !(q.is_finite() && q.abs() < a.joint_limit_rad) {
                return Err(Invalid::new(
                    format!("arm.q_seed_rad[{i}]"),
                    Num(*q),
                    format!("must be inside ±arm.joint_limit_rad = {}", Num(a.joint_limit_rad)),
                ));
            }
        }
        positive("arm.max_joint_speed_rad_per_s", a.max_joint_speed_rad_per_s)?;
        non_negative("arm.min_singular_value", a.min_singular_value)?;
        if !a.work_origin_m.iter().all(|v| v.is_finite()) {
            return Err(Invalid::new(
                "arm.work_origin_m",
                triple(a.work_origin_m),
                "must be finite numbers",
            ));
        }
        check_work_rotation(a)?;
        for (key, v) in self.transit.keys() {
            positive(key, v)?;
        }
        for (key, v) in self.setup.keys() {
            positive(key, v)?;
        }
        if self.setup.probe_speed_m_per_s > super::setup::MAX_PROBE_SPEED_M_PER_S {
            return Err(Invalid::new(
                "setup.probe_speed_m_per_s",
                Num(self.setup.probe_speed_m_per_s),
                "must be at most 0.005 m/s (5 mm/s): faster, the tool runs too far past the threshold",
            ));
        }
        if self.transit.joint_speed_rad_per_s > a.max_joint_speed_rad_per_s {
            return Err(Invalid::new(
                "transit.joint_speed_rad_per_s",
                Num(self.transit.joint_speed_rad_per_s),
                format!(
                    "must be at most arm.max_joint_speed_rad_per_s = {}",
                    Num(a.max_joint_speed_rad_per_s)
                ),
            ));
        }
        non_negative("arm.tool.mass_kg", a.tool.mass_kg)?;
        for (key, v) in [("arm.tool.com_m", a.tool.com_m), ("arm.tool.tcp_m", a.tool.tcp_m)] {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(Invalid::new(key, triple(v), "must be finite numbers"));
            }
        }
        Ok(())
    }

    fn check_arcs(&self, a: &ArcsParams) -> Check {
        if !host_port_ok(&a.address) {
            return Err(Invalid::new(
                "arcs.address",
                format!("{:?}", a.address),
                "needs HOST:PORT, e.g. \"127.0.0.1:30004\"",
            ));
        }
        if a.user.is_empty() || a.user.contains('\n') {
            return Err(Invalid::new(
                "arcs.user",
                format!("{:?}", a.user),
                "needs a user name on one line (AUBO's default: \"aubo\")",
            ));
        }
        if a.password.contains('\n') {
            return Err(Invalid::new("arcs.password", "(hidden)", "must be on one line"));
        }
        if !(a.connect_timeout_s.is_finite() && a.connect_timeout_s > 0.0 && a.connect_timeout_s <= 60.0) {
            return Err(Invalid::new(
                "arcs.connect_timeout_s",
                Num(a.connect_timeout_s),
                "must be > 0 and <= 60 s",
            ));
        }
        if !(1..=1000).contains(&a.late_periods) {
            return Err(Invalid::new(
                "arcs.late_periods",
                a.late_periods,
                "must be 1 to 1000 periods",
            ));
        }
        check_arcs_servo(a)?;
        check_arcs_faults(a)
    }
}

/// servoJoint's lookahead and gain, the message cap and the tare.
fn check_arcs_servo(a: &ArcsParams) -> Check {
    // AUBO documents these ranges for servoJoint.
    if !(a.lookahead_time_s.is_finite() && (0.03..=0.2).contains(&a.lookahead_time_s)) {
        return Err(Invalid::new(
            "arcs.lookahead_time_s",
            Num(a.lookahead_time_s),
            "must be 0.03 to 0.2 s (AUBO's servoJoint range)",
        ));
    }
    if !(a.gain.is_finite() && (100.0..=200.0).contains(&a.gain)) {
        return Err(Invalid::new(
            "arcs.gain",
            Num(a.gain),
            "must be 100 to 200 (AUBO's servoJoint range)",
        ));
    }
    if !(1024..=(64 << 20)).contains(&a.max_message_bytes) {
        return Err(Invalid::new(
            "arcs.max_message_bytes",
            a.max_message_bytes,
            "must be 1024 to 67108864 bytes",
        ));
    }
    if a.tare_periods > 10_000 {
        return Err(Invalid::new(
            "arcs.tare_periods",
            a.tare_periods,
            "must be at most 10000 periods",
        ));
    }
    Ok(())
}

/// The emulator's scripted faults.
fn check_arcs_faults(a: &ArcsParams) -> Check {
    if a.fault.len() > MAX_ARCS_FAULTS {
        return Err(Invalid::new(
            "arcs.fault",
            format!("{} entries", a.fault.len()),
            format!("at most {MAX_ARCS_FAULTS}"),
        ));
    }
    for (i, f) in a.fault.iter().enumerate() {
        let key = |k: &str| format!("arcs.fault[{i}].{k}");
        if !(f.at.is_finite() && f.at >= 0.0) {
            return Err(Invalid::new(key("at"), Num(f.at), "must be >= 0 s"));
        }
        if !(f.duration.is_finite() && f.duration >= 0.0 && f.duration <= 3600.0) {
            return Err(Invalid::new(
                key("duration"),
                Num(f.duration),
                "must be 0 to 3600 s",
            ));
        }
        let needs_time = matches!(f.kind, ArcsFaultKind::Stall | ArcsFaultKind::NotServo);
        if needs_time && f.duration <= 0.0 {
            return Err(Invalid::new(
                key("duration"),
                Num(f.duration),
                format!("a {} fault needs a duration > 0 s", f.kind.name()),
            ));
        }
    }
    Ok(())
}

fn check_netft(n: &NetftParams) -> Check {
    if !host_port_ok(&n.address) {
        return Err(Invalid::new(
            "netft.address",
            format!("{:?}", n.address),
            "needs HOST:PORT, e.g. \"192.168.1.1:49152\"",
        ));
    }
    for (key, v) in [
        ("netft.counts_per_n", n.counts_per_n),
        ("netft.counts_per_nm", n.counts_per_nm),
    ] {
        positive(key, v)?;
    }
    for (key, v) in [
        ("netft.sensor_rpy_rad", n.sensor_rpy_rad),
        ("netft.sensor_xyz_m", n.sensor_xyz_m),
    ] {
        if !v.iter().all(|x| x.is_finite()) {
            return Err(Invalid::new(key, triple(v), "must be finite numbers"));
        }
    }
    if !(n.stale_s.is_finite() && n.stale_s > 0.0 && n.stale_s <= 1.0) {
        return Err(Invalid::new(
            "netft.stale_s",
            Num(n.stale_s),
            "must be > 0 and <= 1 s",
        ));
    }
    if !(n.connect_timeout_s.is_finite() && n.connect_timeout_s > 0.0 && n.connect_timeout_s <= 60.0) {
        return Err(Invalid::new(
            "netft.connect_timeout_s",
            Num(n.connect_timeout_s),
            "must be > 0 and <= 60 s",
        ));
    }
    if n.tare_periods > 10_000 {
        return Err(Invalid::new(
            "netft.tare_periods",
            n.tare_periods,
            "must be at most 10000 periods",
        ));
    }
    if !(n.rate_hz.is_finite() && (RATE_RANGE_HZ[0]..=RATE_RANGE_HZ[1]).contains(&n.rate_hz)) {
        return Err(Invalid::new(
            "netft.rate_hz",
            Num(n.rate_hz),
            format!(
                "must be {} to {} Hz (ATI Net F/T streams up to 7 kHz)",
                RATE_RANGE_HZ[0], RATE_RANGE_HZ[1]
            ),
        ));
    }
    if n.fault.len() > MAX_NETFT_FAULTS {
        return Err(Invalid::new(
            "netft.fault",
            format!("{} entries", n.fault.len()),
            format!("at most {MAX_NETFT_FAULTS}"),
        ));
    }
    for (i, f) in n.fault.iter().enumerate() {
        let key = |k: &str| format!("netft.fault[{i}].{k}");
        if !(f.at.is_finite() && f.at >= 0.0) {
            return Err(Invalid::new(key("at"), Num(f.at), "must be >= 0 s"));
        }
        if !(f.duration.is_finite() && f.duration > 0.0 && f.duration <= 3600.0) {
            return Err(Invalid::new(
                key("duration"),
                Num(f.duration),
                "must be > 0 and <= 3600 s",
            ));
        }
        if !(f.rate.is_finite() && f.rate > 0.0 && f.rate <= 1.0) {
            return Err(Invalid::new(key("rate"), Num(f.rate), "must be > 0 and <= 1"));
        }
    }
    Ok(())
}
