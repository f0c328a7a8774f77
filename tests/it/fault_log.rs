//! Every injected fault kind, run through the real binary with the log on: the reaction
//! comes within one period of detection, x_c never jumps, the event is in the log and the
//! log is complete.

use std::path::Path;
use std::process::Command;

use saac_console::cycle::{Faults, Mode};
use saac_console::log::{read_log, LogContents};

const BIN: &str = env!("CARGO_BIN_EXE_saac");
/// Faults start at 6 s, while tracking; 5 ms periods.
const AT_S: f64 = 6.0;
const AT_N: usize = 1200;

fn run_with_fault(kind: &str, duration_s: f64, value: Option<f64>) -> LogContents {
    let dir = tempfile::tempdir().unwrap();
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let mut text = std::fs::read_to_string(base).unwrap();
    text.push_str(&format!(
        "\n[[sim.fault]]\nkind = \"{kind}\"\nat = {AT_S}\nduration = {duration_s}\n"
    ));
    if let Some(v) = value {
        text.push_str(&format!("value = {v}\n"));
    }
    let prof = dir.path().join(format!("fault-{kind}.toml"));
    std::fs::write(&prof, text).unwrap();
    let log = dir.path().join("run.mcap");
    let out = Command::new(BIN)
        .args([
            "run",
            "--headless",
            "--duration",
            "9",
            "--report",
            "json",
            "--profile",
        ])
        .arg(&prof)
        .arg("--log")
        .arg(&log)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{kind}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let back = read_log(&log, false).unwrap();
    assert!(back.complete, "{kind}: log not complete");
    assert_eq!(back.cycles.len(), 1800, "{kind}: one message per period");
    back
}

/// x_c stays within v_max·T a period and inside the box (spring-plate's limits).
fn assert_no_jump(log: &LogContents, kind: &str) {
    let (v_max, t, lo, hi) = (0.05, 0.005, -0.05, 0.1);
    for w in log.cycles.windows(2) {
        let dx = (w[1].x_c_m - w[0].x_c_m).abs();
        assert!(
            dx <= v_max * t + 1e-12,
            "{kind}: x_c moved {dx} m at period {}",
            w[1].n
        );
        assert!(
            (lo..=hi).contains(&w[1].x_c_m),
            "{kind}: x_c left the box at period {}",
            w[1].n
        );
    }
}

/// The period the fault bit is first latched, the event that says so, and its log time.
fn detected(log: &LogContents, bit: Faults, message: &str) -> usize {
    let n = log
        .cycles
        .iter()
        .position(|c| c.faults.contains(bit))
        .expect("fault latched");
    let t_ns = log.cycle_log_times_ns[n];
    let ev = log
        .events
        .iter()
        .find(|e| e.message == message)
        .unwrap_or_else(|| panic!("no event {message:?}"));
    assert_eq!(
        ev.log_time_ns, t_ns,
        "{message}: event at the period that latched it"
    );
    assert_eq!(ev.level, 4, "{message}: an error");
    n
}

#[test]
fn a_dropout_holds_once_feedback_is_stale() {
    let log = run_with_fault("dropout", 0.5, None);
    let n = detected(&log, Faults::STALE_FEEDBACK, "fault stale_feedback");
    // Four periods without a sample (safety.stale_periods = 4): the fourth is detection.
    assert_eq!(n, AT_N + 3);
    assert_eq!(
        log.cycles[n].mode,
        Mode::Hold,
        "reaction in the period of detection"
    );
    assert!(log.events.iter().any(|e| e.message == "mode run -> hold"));
    assert_no_jump(&log, "dropout");
}

#[test]
fn a_spike_over_the_force_limit_retracts() {
    let log = run_with_fault("spike", 0.05, Some(50.0));
    let n = detected(&log, Faults::FORCE_LIMIT, "fault force_limit");
    assert_eq!(n, AT_N);
    assert_eq!(log.cycles[n].mode, Mode::Retract);
    assert!(log.cycles[n + 1].x_c_m >= log.cycles[n].x_c_m);
    assert_no_jump(&log, "spike");
}

#[test]
fn a_nan_reading_holds_then_retracts() {
    let log = run_with_fault("nan", 0.05, None);
    let n = detected(&log, Faults::BAD_FORCE, "fault bad_force");
    assert_eq!(n, AT_N);
    assert_eq!(log.cycles[n].mode, Mode::Hold);
    assert!(
        log.cycles[n].f_e_n.is_nan(),
        "the log keeps the bad value as it came"
    );
    // Hold for safety.bad_data_hold_s = 0.5 s = 100 periods, then retract.
    assert_eq!(log.cycles[n + 99].mode, Mode::Hold);
    assert_eq!(log.cycles[n + 100].mode, Mode::Retract);
    assert!(log.events.iter().any(|e| e.message == "mode hold -> retract"));
    assert_no_jump(&log, "nan");
}

#[test]
fn a_spike_beyond_the_sensor_range_is_bad_data() {
    let log = run_with_fault("spike", 0.05, Some(250.0));
    let n = detected(&log, Faults::BAD_FORCE, "fault bad_force");
    assert_eq!(n, AT_N);
    assert_eq!(log.cycles[n].mode, Mode::Hold);
    assert_no_jump(&log, "spike beyond range");
}

#[test]
fn a_stuck_sensor_and_late_feedback_raise_nothing_and_stay_safe() {
    // Neither is detectable by a plausibility check (docs/faults.md): the loop must simply
    // stay inside its limits and keep logging every period.
    for (kind, value) in [("stuck", None), ("delay", Some(2.0))] {
        let log = run_with_fault(kind, 1.0, value);
        assert!(
            log.cycles.iter().all(|c| c.faults.is_empty()),
            "{kind}: no fault expected"
        );
        assert!(log.cycles.iter().all(|c| c.mode == Mode::Run), "{kind}");
        assert_no_jump(&log, kind);
        let max_force = log.cycles.iter().map(|c| c.f_e_n).fold(0.0, f64::max);
        assert!(max_force < 40.0, "{kind}: force {max_force} N reached the limit");
    }
}
