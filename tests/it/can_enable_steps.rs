//! The console's CiA 402 master steps its drives through the states one command at a
//! time and watches them (issue 25, item 11), with S1 headless on the emulated CAN cell
//! in process, every frame logged:
//! - drives that take one transition per command (`[emulator] strict_drives`) are still
//!   enabled (0x06, 0x07, 0x0F, each answered), and S1 tracks its set-point;
//! - a drive that never leaves SWITCH ON DISABLED (`drive_off` from the start) times out
//!   after `can.drive.state_timeout_s` with one `drive` event naming the joint, the node,
//!   the statusword and the state it waited for (a warning of the run's report and of the
//!   report made from the log too), and no target ever moves;
//! - a drive that drops out of OPERATION ENABLED mid-run is a fault in that period, and
//!   every drive quick-stops at its own position in the same period;
//! - while a drive is not enabled, its RPDO target is its own position.
//!
//! The values asserted come from CiA 402 and the profile, not from the code: statuswords
//! by the standard's masks (with bit 4 voltage enabled and bit 9 remote, as the emulated
//! drive sets them), timings from `control.period_s` and the timeout.

use saac_console::cycle::{ControllerKind, Faults, Mode};
use saac_console::log::LogContents;
use saac_console::pacer::Pace;
use saac_console::report;

use crate::common_path;
use common_path::{run_s1, s1_text, Run};

/// The state codes of CiA 402-2 table 30 (mask 0x6F or 0x4F), with bit 4 (voltage
/// enabled) where the power stage is on, bit 9 (remote) always, and bit 12 (CSP: follows
/// the target) in operation.
const SWITCH_ON_DISABLED: u16 = 0x0040 | 0x0200;
const READY: u16 = 0x0021 | 0x0010 | 0x0200;
const SWITCHED_ON: u16 = 0x0023 | 0x0010 | 0x0200;
const ENABLED: u16 = 0x0027 | 0x0010 | 0x0200 | 0x1000;
const QUICK_STOP: u16 = 0x0007 | 0x0010 | 0x0200;

const PERIOD_S: f64 = 0.005;

/// S1 on six emulated CiA 402 drives and the bus's F/T node, in process, with `emulator`
/// as the `[emulator]` table's lines (the mapping is S1's fine one: tests/it/can_full_path.rs),
/// and the warnings of the report made again from its log (`saac report`).
fn run(emulator: &str, name: &str) -> (Run, Vec<String>) {
    let text = s1_text()
        + "\n[cell]\narm = \"can\"\nsensor = \"can\"\n\n[arm]\nwork_origin_m = [-0.40, -0.12, 0.60]\n\n\
           [can]\nprotocol = \"cia402\"\ntransport = \"inproc\"\nemulated = true\nlog_frames = true\n\
           position_rad_per_count = 1e-8\nforce_n_per_count = 1e-5\ntorque_nm_per_count = 1e-6\n\n"
        + emulator;
    let dir = tempfile::tempdir().unwrap();
    let r = run_s1(
        &text,
        ControllerKind::Saac,
        (dir.path(), name),
        Pace::Fast,
        vec![],
    );
    let logged = report::from_log(&dir.path().join(format!("{name}.mcap")), None).unwrap();
    (r, logged.warnings)
}

/// One SYNC's exchange: the joints' TPDO1 {statusword, position} and RPDO1
/// {controlword, target}, decoded from the logged bytes (little-endian, CiA 301).
#[derive(Debug, Clone, Copy, Default)]
struct Exchange {
    tpdo: [Option<(u16, i32)>; 6],
    rpdo: [Option<(u16, i32)>; 6],
}

fn word(d: &[u8]) -> (u16, i32) {
    (
        u16::from_le_bytes([d[0], d[1]]),
        i32::from_le_bytes([d[2], d[3], d[4], d[5]]),
    )
}

/// The log's frames, one exchange per SYNC (0x080): TPDOs 0x181–0x186, RPDOs 0x201–0x206.
fn exchanges(log: &LogContents) -> Vec<Exchange> {
    let mut out: Vec<Exchange> = Vec::new();
    for f in &log.can_frames {
        match (f.rx, f.id) {
            (false, 0x080) => out.push(Exchange::default()),
            (true, 0x181..=0x186) => {
                if let Some(e) = out.last_mut() {
                    e.tpdo[usize::from(f.id - 0x181)] = Some(word(&f.data));
                }
            }
            (false, 0x201..=0x206) => {
                if let Some(e) = out.last_mut() {
                    e.rpdo[usize::from(f.id - 0x201)] = Some(word(&f.data));
                }
            }
            _ => {}
        }
    }
    out
}

/// The values in order, each once (runs of the same value merged).
fn runs<T: PartialEq + Copy>(v: impl Iterator<Item = T>) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for x in v {
        if out.last() != Some(&x) {
            out.push(x);
        }
    }
    out
}

/// While a drive is not in operation, its RPDO target is where its TPDO says it is.
fn targets_at_actual_while_not_enabled(ex: &[Exchange]) -> usize {
    let mut checked = 0;
    for (n, e) in ex.iter().enumerate() {
        for j in 0..6 {
            let (Some((sw, at)), Some((_, target))) = (e.tpdo[j], e.rpdo[j]) else {
                continue;
            };
            if sw & 0x6F != 0x27 {
                assert_eq!(target, at, "SYNC {n}, joint {}: statusword {sw:#06x}", j + 1);
                checked += 1;
            }
        }
    }
    checked
}

fn drive_events(log: &LogContents) -> Vec<String> {
    log.events
        .iter()
        .filter(|e| e.name == "drive")
        .map(|e| e.message.clone())
        .collect()
}

/// The first period whose faults hold `f`.
fn first_fault(log: &LogContents, f: Faults) -> Option<u64> {
    log.cycles.iter().find(|c| c.faults.contains(f)).map(|c| c.n)
}

#[test]
fn drives_of_one_transition_at_a_time_are_enabled_and_s1_tracks() {
    let (r, logged) = run("[emulator]\nstrict_drives = true\n", "strict");
    assert!(r.metrics.faults.is_empty(), "{:?}", r.metrics.faults);
    assert!(drive_events(&r.log).is_empty(), "{:?}", drive_events(&r.log));
    assert!(
        r.warnings.is_empty() && logged.is_empty(),
        "{:?} {logged:?}",
        r.warnings
    );
    let ex = exchanges(&r.log);
    for j in 0..6 {
        // Each command answered by its state before the next goes out.
        let cws = runs(ex.iter().filter_map(|e| e.rpdo[j]).map(|(cw, _)| cw));
        assert_eq!(cws[..3], [0x06, 0x07, 0x0F], "joint {}: {cws:#04x?}", j + 1);
        let sws = runs(ex.iter().filter_map(|e| e.tpdo[j]).map(|(sw, _)| sw));
        assert_eq!(
            sws[..4],
            [SWITCH_ON_DISABLED, READY, SWITCHED_ON, ENABLED],
            "joint {}: {sws:#06x?}",
            j + 1
        );
    }
    assert!(targets_at_actual_while_not_enabled(&ex) >= 6 * 3);
    // S1 tracks: the force reaches the set-point (10 N, set_point.f_d_n) and stays there.
    assert!(r.metrics.t_settle_s.is_some(), "never settled");
    let last: Vec<f64> = r.log.cycles.iter().rev().take(400).map(|c| c.f_e_n).collect();
    let mean = last.iter().sum::<f64>() / last.len() as f64;
    assert!(
        (mean - 10.0).abs() < 0.05,
        "mean force over the last 2 s {mean} N"
    );
}

#[test]
fn a_drive_that_never_switches_on_times_out_in_one_line_and_nothing_moves() {
    let (r, logged) = run(
        "[emulator]\n\n[[emulator.fault]]\nkind = \"drive_off\"\nnode = 3\nat = 0.0\nduration = 30.0\n",
        "stuck",
    );
    let events = drive_events(&r.log);
    assert_eq!(
        events,
        vec![format!(
            "drive joint 3 (node 3), statusword {SWITCH_ON_DISABLED:#06x} (switch on disabled): did not reach ready to switch on within 0.5 s"
        )],
    );
    // The one line is in the run's report, and in the report made from the log.
    assert_eq!(r.warnings, events);
    assert_eq!(logged, events);
    // 0.5 s of 5 ms periods after the first shutdown (period 0 or 1): then the hold.
    let at = first_fault(&r.log, Faults::NODE_FAULT).expect("node_fault");
    let timeout_periods = (0.5 / PERIOD_S) as u64;
    assert!(
        (timeout_periods..=timeout_periods + 3).contains(&at),
        "node_fault at period {at}"
    );
    assert!(r.log.cycles[at as usize..].iter().all(|c| c.mode == Mode::Hold));
    // No drive was ever enabled, so no target ever left the position the run began at.
    let ex = exchanges(&r.log);
    for j in 0..6 {
        let first = ex[0].tpdo[j].unwrap().1;
        assert!(
            ex.iter().filter_map(|e| e.rpdo[j]).all(|(_, t)| t == first),
            "joint {} moved",
            j + 1
        );
    }
    targets_at_actual_while_not_enabled(&ex);
}

#[test]
fn a_drive_that_drops_out_mid_run_faults_and_all_hold_at_once() {
    let (r, logged) = run(
        "[emulator]\n\n[[emulator.fault]]\nkind = \"drive_off\"\nnode = 2\nat = 3.0\nduration = 0.5\n",
        "drop",
    );
    let events = drive_events(&r.log);
    assert_eq!(
        events,
        vec![format!(
            "drive joint 2 (node 2), statusword {SWITCH_ON_DISABLED:#06x} (switch on disabled): left operation enabled"
        )],
    );
    assert_eq!(r.warnings, events);
    assert_eq!(logged, events);
    let ex = exchanges(&r.log);
    // The SYNC at which joint 2 shows it left operation (past the start-up's own SWITCH ON
    // DISABLED): the fault's window opens at 3 s.
    let drop = (0..ex.len())
        .find(|n| {
            *n as f64 * PERIOD_S > 2.9 && ex[*n].tpdo[1].is_some_and(|(sw, _)| sw == SWITCH_ON_DISABLED)
        })
        .expect("the drop-out");
    assert!(
        (3.0..3.02).contains(&(drop as f64 * PERIOD_S)),
        "dropped at SYNC {drop}"
    );
    // In that same period: the fault, quick stop (0x02) for the five in operation and
    // disable voltage (0x00) for the dropped one, every target at its drive's position.
    let fault_at = first_fault(&r.log, Faults::NODE_FAULT).expect("node_fault");
    assert!(
        fault_at.abs_diff(drop as u64) <= 1,
        "fault at period {fault_at}, drop at SYNC {drop}"
    );
    let e = ex[drop];
    for j in 0..6 {
        let (cw, target) = e.rpdo[j].unwrap();
        let (_, at) = e.tpdo[j].unwrap();
        assert_eq!(cw, if j == 1 { 0x00 } else { 0x02 }, "joint {}", j + 1);
        assert_eq!(target, at, "joint {}", j + 1);
    }
    // Then they stay quick-stopped where they are: no target moves on.
    for e in &ex[drop + 1..drop + 200] {
        for j in [0, 2, 3, 4, 5] {
            assert_eq!(e.tpdo[j].unwrap().0, QUICK_STOP, "joint {}", j + 1);
            assert_eq!(e.rpdo[j].unwrap(), (0x02, e.tpdo[j].unwrap().1));
        }
    }
    targets_at_actual_while_not_enabled(&ex);
}
