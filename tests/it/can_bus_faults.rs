//! Every bus fault of the emulator, and the simulator's faults played through it, on the
//! full CAN path (in-process bus, profiles/aubo-i5-emulated.toml, log on): the reaction
//! comes within the watchdog time, the fault event is in the log, x_c never jumps, and the
//! log is complete — every period and every frame.

use std::path::Path;

use saac_console::cycle::{Faults, Mode};
use saac_console::headless;
use saac_console::log::{read_log, LogContents};
use saac_console::pacer::Pace;
use saac_console::profile;
use saac_console::run_setup::{LogChoice, Options};

/// Faults start at 6 s (period 1200), while tracking; 5 ms periods; 9 s runs.
const AT_N: usize = 1200;
const PERIODS: usize = 1800;
/// `can.missing_periods` and `can.heartbeat_timeout_s` of the profile.
const MISSING: usize = 3;
const HEARTBEAT_TIMEOUT_S: f64 = 0.35;

fn run_with(extra: &str) -> LogContents {
    let dir = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"")
        + "\n"
        + extra;
    let p = profile::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let log = dir.path().join("run.mcap");
    let opts = Options {
        profile_path: path,
        controller: None,
        duration_s: Some(9.0),
        pace: Pace::Fast,
        log: LogChoice::File(log.clone()),
        script: vec![],
        window_s: Some([1.0, 9.0]),
        task_path: None,
    };
    let mut p = p;
    p.metrics.duration_s = 9.0;
    p.metrics.window = [1.0, 9.0];
    headless::run(&opts, p, &text).unwrap_or_else(|e| panic!("{e:#}"));
    let back = read_log(&log, false).unwrap_or_else(|e| panic!("{e}"));
    assert!(back.complete, "log not complete");
    assert_eq!(back.cycles.len(), PERIODS, "one message per period");
    assert!(!back.can_frames.is_empty(), "frames logged");
    back
}

fn bus_fault(kind: &str, node: u8, duration_s: f64, value: Option<f64>) -> String {
    let value = value.map(|v| format!("value = {v:?}\n")).unwrap_or_default();
    format!(
        "[[emulator.fault]]\nkind = \"{kind}\"\nnode = {node}\nat = 6.0\nduration = {duration_s:?}\n{value}"
    )
}

fn sim_fault(kind: &str, duration_s: f64) -> String {
    format!("[[sim.fault]]\nkind = \"{kind}\"\nat = 6.0\nduration = {duration_s:?}\n")
}

/// x_c within v_max·T a period, inside the box and finite (the profile's limits).
fn assert_no_jump(log: &LogContents) {
    let (v_max, t, lo, hi) = (0.05, 0.005, -0.05, 0.1);
    for w in log.cycles.windows(2) {
        let dx = (w[1].x_c_m - w[0].x_c_m).abs();
        assert!(dx <= v_max * t + 1e-12, "x_c moved {dx} m at period {}", w[1].n);
        assert!(
            (lo..=hi).contains(&w[1].x_c_m),
            "x_c left the box at period {}",
            w[1].n
        );
    }
}

/// The period `bit` first latches; the hold comes in that period and an error event at
/// that period's log time names the fault.
fn detected(log: &LogContents, bit: Faults, name: &str) -> usize {
    let n = log
        .cycles
        .iter()
        .position(|c| c.faults.contains(bit))
        .unwrap_or_else(|| panic!("{name} never latched"));
    assert_eq!(
        log.cycles[n].mode,
        Mode::Hold,
        "{name}: hold in the period of detection"
    );
    let t_ns = log.cycle_log_times_ns[n];
    let ev = log
        .events
        .iter()
        .find(|e| e.name == "fault" && e.message.contains(name))
        .unwrap_or_else(|| panic!("no fault event for {name}"));
    assert_eq!(
        ev.log_time_ns, t_ns,
        "{name}: event at the period that latched it"
    );
    assert_eq!(ev.level, 4, "{name}: an error");
    assert!(
        log.cycles[..AT_N].iter().all(|c| c.faults.is_empty()),
        "nothing before the fault"
    );
    n
}

#[test]
fn lost_tpdos_hold_after_missing_periods() {
    let log = run_with(&bus_fault("lost", 1, 0.5, None));
    let n = detected(&log, Faults::NODE_MISSING, "node_missing");
    // Periods 1200, 1201, 1202 lost: the third is the watchdog's.
    assert_eq!(n, AT_N + MISSING - 1);
    assert_no_jump(&log);
}

#[test]
fn late_tpdos_are_missing_and_never_used() {
    // 20 ms late: after this period's rx_timeout and the next SYNC, so they answer an old one.
    let log = run_with(&bus_fault("late", 3, 0.5, Some(0.02)));
    let n = detected(&log, Faults::NODE_MISSING, "node_missing");
    assert_eq!(n, AT_N + MISSING - 1);
    // The late frames came (they are in /can/rx), yet the node counted as missing in
    // each period: none was taken as the answer to a later SYNC.
    let late = log.can_frames.iter().filter(|f| f.rx && f.id == 0x183).count();
    assert!(late >= AT_N + 90, "joint 3's late TPDOs are logged ({late})");
    assert_no_jump(&log);
}

#[test]
fn a_wrong_dlc_is_a_bad_frame_at_once() {
    let log = run_with(&bus_fault("wrong_dlc", 2, 0.1, None));
    let n = detected(&log, Faults::BAD_FRAME, "bad_frame");
    assert_eq!(n, AT_N);
    let short = log
        .can_frames
        .iter()
        .filter(|f| f.rx && f.id == 0x182 && f.data.len() == 5);
    assert_eq!(short.count(), 20, "0.1 s of 5-byte TPDO1s (6 bytes), all logged");
    assert_no_jump(&log);
}

#[test]
fn garbage_never_reaches_the_command() {
    let log = run_with(&bus_fault("garbage", 16, 0.5, None));
    let any = Faults::BAD_FRAME
        .union(Faults::NODE_MISSING)
        .union(Faults::BAD_FORCE)
        .union(Faults::NODE_FAULT);
    let n = log
        .cycles
        .iter()
        .position(|c| c.faults.intersects(any))
        .expect("garbage detected");
    assert!(n < AT_N + MISSING, "detected at {n}");
    assert_eq!(log.cycles[n].mode, Mode::Hold);
    assert!(log.events.iter().any(|e| e.name == "fault"));
    // Whatever the bytes said, the force the law used stayed sane and x_c finite.
    assert!(log.cycles.iter().all(|c| c.x_c_m.is_finite()));
    assert!(log.cycles[n..].iter().all(|c| c.mode != Mode::Run));
    assert_no_jump(&log);
}

#[test]
fn a_silent_node_trips_the_missing_and_heartbeat_watchdogs_in_time() {
    let log = run_with(&bus_fault("silent", 16, 3.0, None));
    let n = detected(&log, Faults::NODE_MISSING, "node_missing");
    assert_eq!(n, AT_N + MISSING - 1);
    let h = log
        .cycles
        .iter()
        .position(|c| c.faults.contains(Faults::HEARTBEAT))
        .expect("heartbeat timeout");
    assert!(log.events.iter().any(|e| e.message.contains("heartbeat")));
    // The heartbeat watchdog counts periods (the emulator's time runs by SYNC; at real time
    // a period is 5 ms): from the period the sensor's last heartbeat came in to the period
    // that latched, the timeout's 70 periods (0.35 s), give or take the one period a
    // heartbeat may wait in the bus queue.
    let t_h = log.cycle_log_times_ns[h];
    let last_hb_ns = log
        .can_frames
        .iter()
        .filter(|f| f.rx && f.id == 0x710 && f.log_time_ns <= t_h)
        .map(|f| f.log_time_ns)
        .max()
        .expect("a heartbeat before");
    let hb = log
        .cycle_log_times_ns
        .iter()
        .position(|t| *t == last_hb_ns)
        .unwrap();
    assert!(hb < AT_N + 1, "the last heartbeat came before the silence ({hb})");
    let timeout_periods = (HEARTBEAT_TIMEOUT_S / 0.005_f64).round() as usize;
    assert!(
        (timeout_periods..=timeout_periods + 1).contains(&(h - hb)),
        "latched {} periods after the last heartbeat",
        h - hb
    );
    assert_no_jump(&log);
}

#[test]
fn the_simulators_faults_play_through_the_emulator() {
    // NaN force: the sensor sends its "no value" marker; bad force, hold, at once.
    let log = run_with(&sim_fault("nan", 0.05));
    assert_eq!(detected(&log, Faults::BAD_FORCE, "bad_force"), AT_N);
    assert!(log.cycles[AT_N].f_e_n.is_nan());
    assert_no_jump(&log);
    // Dropout: no node answers; node_missing after 3 periods, stale feedback after 4.
    let log = run_with(&sim_fault("dropout", 0.5));
    assert_eq!(
        detected(&log, Faults::NODE_MISSING, "node_missing"),
        AT_N + MISSING - 1
    );
    let stale = log
        .cycles
        .iter()
        .position(|c| c.faults.contains(Faults::STALE_FEEDBACK))
        .unwrap();
    assert_eq!(stale, AT_N + 3, "safety.stale_periods = 4");
    assert_no_jump(&log);
}
