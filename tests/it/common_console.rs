//! Shared checks of a console run's log: the events it must hold, in order, and the
//! motion it must (not) show; and waits on what a run shows, with a deadline.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use saac_console::cycle::{Cycle, Mode};
use saac_console::log::{read_log, LogContents};

pub const BIN: &str = env!("CARGO_BIN_EXE_saac");

/// From profiles/spring-plate.toml: the retract height, the speed limit, the period.
pub const SAFE_X_M: f64 = 0.05;
pub const V_MAX_M_PER_S: f64 = 0.05;
pub const T_S: f64 = 0.005;

pub fn profile() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml")
}

pub fn keys(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/keys")
        .join(name)
}

/// The log, read strictly: a console run must leave a complete file.
pub fn complete_log(path: &Path) -> LogContents {
    let log = read_log(path, false).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(log.complete);
    for (i, c) in log.cycles.iter().enumerate() {
        assert_eq!(c.n, i as u64, "a period is missing");
    }
    log
}

/// What a running console has flushed so far (it flushes once a second), read tolerantly.
pub fn live_log(path: &Path) -> Option<LogContents> {
    read_log(path, true).ok()
}

/// Poll `done` every 50 ms until it holds; fails naming `what` after `timeout_s`.
pub fn wait_until(what: &str, timeout_s: u64, mut done: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !done() {
        assert!(
            t0.elapsed() < Duration::from_secs(timeout_s),
            "{what}: not within {timeout_s} s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Every message of `want` appears among the events, in this order.
pub fn assert_events_in_order(log: &LogContents, want: &[&str]) {
    let got: Vec<&str> = log.events.iter().map(|e| e.message.as_str()).collect();
    let mut at = 0;
    for w in want {
        match got[at..].iter().position(|g| g == w) {
            Some(i) => at += i + 1,
            None => panic!("{w:?} missing (or out of order) in {got:#?}"),
        }
    }
}

/// No step in x_c bigger than the speed limit allows: no jump at start, switch or stop.
pub fn assert_no_jump(cycles: &[Cycle]) {
    let max_step = V_MAX_M_PER_S * T_S * (1.0 + 1e-9);
    for w in cycles.windows(2) {
        let step = (w[1].x_c_m - w[0].x_c_m).abs();
        assert!(step <= max_step, "x_c jumped {step} m at period {}", w[1].n);
    }
}

/// The lateral set-point never steps faster than the feed (in free space, on a task's
/// transits, than the profiles' transit speed of 0.05 m/s).
pub fn assert_lateral_steps(cycles: &[Cycle], feed_m_per_s: f64) {
    use saac_console::cycle::TaskState;
    for w in cycles.windows(2) {
        let d = (w[1].lateral_x_m - w[0].lateral_x_m).hypot(w[1].lateral_y_m - w[0].lateral_y_m);
        let free = [w[0].task, w[1].task]
            .iter()
            .any(|t| matches!(t, TaskState::Transit | TaskState::Return));
        let v = if free { 0.05 } else { feed_m_per_s };
        assert!(d <= v * T_S + 1e-12, "lateral step {d} m at t = {}", w[1].t_s);
    }
}

/// While held, x_c does not move.
pub fn assert_hold_holds(cycles: &[Cycle]) {
    for w in cycles.windows(2) {
        if w[0].mode == Mode::Hold && w[1].mode == Mode::Hold {
            assert_eq!(w[1].x_c_m, w[0].x_c_m, "x_c moved in a hold at period {}", w[1].n);
        }
    }
}
