//! A target beyond a joint's range faults and holds, on every arm, through the one joint
//! cell: the ARCS cabinet, CiA 402 joints, AUBO's joint registers, the project's own CAN
//! mapping. Each runs headless against `saac emulate` (which keeps the AUBO-i5's real
//! ±175°), the console with a range of ±1.86 rad: the start pose keeps it (its largest
//! joint, joint 4, is at −1.8455 rad), and a retract to 50 mm above the start leaves it
//! (the IK of the level frame's tool pose has joint 4 at −1.859 rad 20 mm up and at
//! −1.887 rad 50 mm up, so the range ends between 20 and 30 mm).
//! The cell refuses the first target past it: KINEMATICS, then the hold; no target past
//! the range is ever sent, and none moves after the fault.

use crate::common_arms;

use std::process::Command;

use common_arms::*;
use saac_console::cycle::{Cycle, Faults, Mode};
use saac_console::log::read_log;

const LIMIT_RAD: f64 = 1.86;

fn targets(c: &Cycle) -> [f64; 6] {
    [
        c.q1_cmd_rad,
        c.q2_cmd_rad,
        c.q3_cmd_rad,
        c.q4_cmd_rad,
        c.q5_cmd_rad,
        c.q6_cmd_rad,
    ]
}

/// S1 pressing on the plate, then a retract at 3 s, on `arm` with the narrowed range.
fn run(arm: Arm) -> Vec<Cycle> {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let cell = Cell::new(dir.path(), arm, "soft-patch.toml", "");
    // The console's range narrowed on top of the cell's profile; the emulator keeps the
    // arm's whole range.
    let (p, _) = saac_console::profile::load(&cell.profile).unwrap_or_else(|e| panic!("{e}"));
    assert!(p.arm.joint_limit_rad > LIMIT_RAD + 1.0, "{}", arm.name());
    let console = dir.path().join("console.toml");
    std::fs::write(
        &console,
        format!(
            "extends = {:?}\n[arm]\njoint_limit_rad = {LIMIT_RAD}\n",
            cell.profile.display().to_string()
        ),
    )
    .unwrap();
    let _emu = Emulator::start(&cell.profile, cell.port);
    let log = dir.path().join("run.mcap");
    let mut cmd = Command::new(BIN);
    cmd.args([
        "run",
        "--headless",
        "--duration",
        "7",
        "--command",
        "3:retract",
        "--profile",
    ])
    .arg(&console)
    .arg("--log")
    .arg(&log);
    if !arm.realtime() {
        cmd.args(["--pace", "fast"]);
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        arm.name(),
        String::from_utf8_lossy(&out.stderr)
    );
    read_log(&log, false).unwrap().cycles
}

fn a_target_beyond_the_range_faults_and_holds(arm: Arm) {
    let c = run(arm);
    let name = arm.name();
    let at = c
        .iter()
        .position(|x| x.faults.contains(Faults::KINEMATICS))
        .unwrap_or_else(|| panic!("{name}: no kinematics fault"));
    // The measured tip lags the refused target: by the cabinet's servoJoint lookahead
    // (0.1 s at the 20 mm/s retract, 2 mm) and the drives' own lag.
    let z = c[at].tip_z_m;
    assert!(z > 0.015 && z < 0.03, "{name}: refused at {z} m");
    // No target past the range went out, before or after (period 0 sends none: NaN).
    for x in &c[1..] {
        let q = targets(x);
        assert!(
            q.iter().all(|v| v.abs() <= LIMIT_RAD),
            "{name}: sent {q:?} at {} s",
            x.t_s
        );
    }
    // The hold from the next period on; the targets stay where the refusal left them, or
    // (CiA 402's quick stop) go to where the joints are, once: no further, never back.
    // The hold from the next period on. The targets stay where the last accepted one
    // left them, or (CiA 402's quick stop: the master sends what the drives hold) follow
    // the joints as they come to rest on it: never past the range, never outside what
    // the joints and that target span (to 1e-5 rad: the servo's overshoot as it settles,
    // and a count of 1e-7 rad).
    let accepted = targets(&c[at]);
    let joints = |x: &Cycle| [x.q1_rad, x.q2_rad, x.q3_rad, x.q4_rad, x.q5_rad, x.q6_rad];
    let lag = joints(&c[at]);
    for x in &c[at + 1..] {
        assert_eq!(x.mode, Mode::Hold, "{name} at {} s", x.t_s);
        let q = targets(x);
        for j in 0..6 {
            let (lo, hi) = (accepted[j].min(lag[j]) - 1e-5, accepted[j].max(lag[j]) + 1e-5);
            assert!(
                (lo..=hi).contains(&q[j]),
                "{name}: joint {} target {} rad at {} s, outside [{lo}, {hi}]",
                j + 1,
                q[j],
                x.t_s
            );
        }
    }
    // The joints come to rest on the last accepted target.
    let rest = joints(c.last().unwrap());
    for j in 0..6 {
        assert!(
            (rest[j] - accepted[j]).abs() < 1e-4,
            "{name}: joint {} at {} rad, accepted {}",
            j + 1,
            rest[j],
            accepted[j]
        );
    }
    // And the arm stays there: the tip within 3 mm of where it was refused (the lag above,
    // caught up), still over the last half second.
    let last = c.last().unwrap();
    assert!((last.tip_z_m - z).abs() < 3e-3, "{name}: {} m", last.tip_z_m);
    let tail = &c[c.len() - 100..];
    let (lo, hi) = tail.iter().fold((f64::MAX, f64::MIN), |(l, h), x| {
        (l.min(x.tip_z_m), h.max(x.tip_z_m))
    });
    assert!(
        hi - lo < 1e-4,
        "{name}: the tip moved {} m in the last half second",
        hi - lo
    );
    assert!(c.len() - at > 100, "{name}: held {} periods", c.len() - at);
}

#[test]
fn on_the_arcs_cabinet() {
    a_target_beyond_the_range_faults_and_holds(Arm::Arcs);
}

#[test]
fn on_cia402_joints() {
    a_target_beyond_the_range_faults_and_holds(Arm::Cia402);
}

#[test]
fn on_aubos_joint_registers() {
    a_target_beyond_the_range_faults_and_holds(Arm::AuboRdt);
}

#[test]
fn on_the_saac_mapping() {
    a_target_beyond_the_range_faults_and_holds(Arm::Saac);
}
