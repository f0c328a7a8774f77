//! Six CiA 402 drives that this project did not write, driven by the console's master:
//! tests/python/cia402_drives_peer.py runs PyPI canopen `LocalNode`s with the shipped EDS
//! (their SDO servers and dictionaries), a strict CiA 402 state machine of its own on top
//! (one transition per command: 0x0F from READY TO SWITCH ON does nothing), and a small
//! socketcand relay to this test. The master sets them up by SDO, starts them by NMT,
//! steps them through the states with SYNC and RPDOs, and they follow a move; a drive that
//! never switches on times out with one line naming it, and nothing moves.
//!
//! Only the arm's link is under test (no force loop: the drives move no simulated arm);
//! S1 with strict drives runs on the project's emulator (tests/it/can_enable_steps.rs).
//! Ignored where `canopen` was missing when it was built (build.rs).

use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use saac_console::can::arm::{CanArm, CanArmSettings};
use saac_console::can::transport::socketcand::Socketcand;
use saac_console::cycle::{Faults, Mode};
use saac_console::device::ArmDevice;
use saac_console::profile::can::{CanParams, TransportKind};

const PERIOD: Duration = Duration::from_millis(5);
/// The peer's counts per radian are the profile's: 1e-7 rad a count.
const RAD_PER_COUNT: f64 = 1e-7;

struct Peer {
    child: Child,
    out: BufReader<ChildStdout>,
    port: u16,
}

fn start_peer(stuck: Option<u8>) -> Peer {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut cmd = Command::new("python3");
    cmd.arg(root.join("tests/python/cia402_drives_peer.py"))
        .arg("--eds")
        .arg(root.join("profiles/cia402-joint.eds"))
        .stdout(Stdio::piped());
    if let Some(n) = stuck {
        cmd.args(["--stuck", &n.to_string()]);
    }
    let mut child = cmd.spawn().expect("python3");
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    let port = line
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("no port: {line:?}"));
    Peer { child, out, port }
}

fn connect(port: u16) -> CanArm<Socketcand> {
    let c = CanParams {
        transport: TransportKind::Socketcand,
        address: format!("127.0.0.1:{port}"),
        ..CanParams::default()
    };
    let bus = Socketcand::connect(&c.address, "can0", Duration::from_secs(5)).unwrap();
    let s = CanArmSettings {
        can: &c,
        period_s: 0.005,
        max_joint_speed_rad_per_s: 3.0,
        sensor_on_bus: false,
        // Python answers when it can: each period waits for all six TPDOs.
        lockstep: true,
    };
    CanArm::connect(bus, &s).unwrap_or_else(|e| panic!("{e}")).0
}

/// What the loop saw: the period the drives followed from, the faults with their period,
/// the drive events, the last reading.
#[derive(Default)]
struct Seen {
    following_at: Option<usize>,
    fault_at: Option<usize>,
    faults: Faults,
    events: Vec<String>,
    last_q: [f64; 6],
}

/// `periods` periods at 200 Hz after Start: the joints commanded where they are until
/// the drives follow, then joint 6 turned by `step_rad` a period for `move_periods`.
fn run(arm: &mut CanArm<Socketcand>, periods: usize, step_rad: f64, move_periods: usize) -> Seen {
    let mut seen = Seen::default();
    arm.mode(Mode::Run, false);
    let mut q_cmd = [0.0; 6];
    let mut moved = 0;
    for n in 0..periods {
        let t0 = Instant::now();
        let q = arm.joints().unwrap_or_else(|| panic!("period {n}: no answer"));
        let f = arm.take_faults();
        if !f.is_empty() && seen.fault_at.is_none() {
            seen.fault_at = Some(n);
        }
        seen.faults.insert(f);
        while let Some(e) = arm.take_drive_fault() {
            seen.events.push(e.to_string());
        }
        if arm.following() && seen.fault_at.is_none() {
            seen.following_at.get_or_insert(n);
            if moved < move_periods {
                q_cmd[5] += step_rad;
                moved += 1;
            }
        } else {
            q_cmd = q;
        }
        seen.last_q = q;
        arm.command(&q_cmd);
        std::thread::sleep(PERIOD.saturating_sub(t0.elapsed()));
    }
    seen
}

/// The peer's record once the master hung up: each drive's (controlword taken or null,
/// statusword sent, position) per SYNC.
fn record(mut peer: Peer) -> serde_json::Value {
    let mut rest = String::new();
    peer.out.read_to_string(&mut rest).unwrap();
    assert!(peer.child.wait().unwrap().success(), "the peer failed");
    serde_json::from_str(rest.trim()).unwrap_or_else(|e| panic!("{e}: {rest}"))
}

fn runs(v: impl Iterator<Item = u64>) -> Vec<u64> {
    let mut out: Vec<u64> = Vec::new();
    for x in v {
        if out.last() != Some(&x) {
            out.push(x);
        }
    }
    out
}

#[test]
#[cfg_attr(
    not(saac_peer_canopen),
    ignore = "needs python3 with canopen (pip install canopen); then touch build.rs"
)]
fn the_master_enables_strict_python_canopen_drives_and_they_follow() {
    let peer = start_peer(None);
    let mut arm = connect(peer.port);
    let seen = run(&mut arm, 160, 1e-3, 100);
    arm.shutdown();
    drop(arm);
    assert!(seen.faults.is_empty(), "{:?} {:?}", seen.faults, seen.events);
    assert!(seen.events.is_empty(), "{:?}", seen.events);
    // 0x06, 0x07, 0x0F at three SYNCs, operation shown at the fourth period's answers.
    assert_eq!(seen.following_at, Some(3));
    let v = record(peer);
    for node in 1..=6u64 {
        let d = &v[node.to_string()];
        let seen_d = d["seen"].as_array().unwrap();
        let cws = runs(seen_d.iter().filter_map(|s| s[0].as_u64()));
        assert_eq!(cws[..3], [0x06, 0x07, 0x0F], "node {node}: {cws:x?}");
        // CiA 402 statuswords: switch on disabled, ready, switched on, operation enabled
        // (with remote, voltage and, in CSP, "target followed").
        let sws = runs(seen_d.iter().map(|s| s[1].as_u64().unwrap()));
        assert_eq!(
            sws[..4],
            [0x0240, 0x0231, 0x0233, 0x1237],
            "node {node}: {sws:x?}"
        );
        assert_eq!(d["mode"], 8, "CSP by SDO");
        // The master's shutdown: disabled at the end.
        assert_eq!(d["final_state"], "switch on disabled");
    }
    // Joint 6 turned 0.1 rad (100 periods of 1 mrad) from where it started (600,000 counts).
    let end = v["6"]["seen"].as_array().unwrap().last().unwrap()[2]
        .as_i64()
        .unwrap();
    assert_eq!(end, 600_000 + 1_000_000);
    assert!((seen.last_q[5] - 1_600_000.0 * RAD_PER_COUNT).abs() < 1e-9);
    // The others never moved.
    for node in 1..=5i64 {
        let pos = v[node.to_string()]["seen"].as_array().unwrap();
        assert!(
            pos.iter().all(|s| s[2].as_i64() == Some(100_000 * node)),
            "node {node}"
        );
    }
}

#[test]
#[cfg_attr(
    not(saac_peer_canopen),
    ignore = "needs python3 with canopen (pip install canopen); then touch build.rs"
)]
fn a_python_drive_that_never_switches_on_times_out_in_one_line_and_nothing_moves() {
    let peer = start_peer(Some(3));
    let mut arm = connect(peer.port);
    let seen = run(&mut arm, 140, 1e-3, 100);
    arm.mode(Mode::Hold, true);
    arm.shutdown();
    drop(arm);
    assert_eq!(
        seen.events,
        vec!["joint 3 (node 3), statusword 0x0231 (ready to switch on): did not reach switched on within 0.5 s"]
    );
    assert_eq!(seen.faults, Faults::NODE_FAULT);
    // 0x07 first went out at period 1 (READY seen): 0.5 s of 5 ms periods later, at
    // period 101, the master holds, and the next period's faults carry it.
    assert_eq!(seen.fault_at, Some(102));
    assert_eq!(seen.following_at, None);
    let v = record(peer);
    for node in 1..=6i64 {
        let pos = v[node.to_string()]["seen"].as_array().unwrap();
        assert!(
            pos.iter().all(|s| s[2].as_i64() == Some(100_000 * node)),
            "node {node} moved"
        );
    }
}
