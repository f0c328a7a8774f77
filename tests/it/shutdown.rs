//! Shutdown keeps the data: SIGINT and SIGTERM during a realtime run leave a complete
//! MCAP with its summary; a SIGKILLed run reads back up to within a second of the kill.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use saac_console::log::read_log;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn start(log: &Path) -> Child {
    start_with(&["--log".as_ref(), log.as_os_str()])
}

fn start_with(log_args: &[&std::ffi::OsStr]) -> Child {
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    Command::new(BIN)
        .args([
            "run",
            "--headless",
            "--pace",
            "realtime",
            "--duration",
            "60",
            "--report",
            "json",
            "--profile",
        ])
        .arg(profile)
        .args(log_args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait until the log file has its first flushed chunk, so the run is really under way.
fn wait_for_log(log: &Path) {
    let t0 = Instant::now();
    while std::fs::metadata(log).map_or(0, |m| m.len()) < 4096 {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "the run never wrote its log"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn kill(child: &Child, sig: i32) {
    // SAFETY: plain syscall on our own child's pid.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, sig) };
    assert_eq!(rc, 0);
}

fn stop_with(sig: i32, name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let log: PathBuf = dir.path().join("run.mcap");
    let child = start(&log);
    wait_for_log(&log);
    std::thread::sleep(Duration::from_millis(500));
    kill(&child, sig);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(128 + sig), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "stopped by {name}; the log is complete: {}",
            log.display()
        )),
        "{stderr}"
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

    // Strict read: summary, indexes, every period the report counted, and the end event.
    let back = read_log(&log, false).unwrap();
    assert!(back.complete);
    let cycles = report["cycles"].as_u64().unwrap();
    // It ran (half a second or more of periods) before the signal stopped it.
    assert!(cycles > 20, "ran {cycles} periods");
    assert_eq!(back.cycles.len() as u64, cycles);
    for (i, c) in back.cycles.iter().enumerate() {
        assert_eq!(c.n, i as u64);
    }
    let names: Vec<_> = back.events.iter().map(|e| e.message.as_str()).collect();
    assert!(names.contains(&format!("command {name}").as_str()), "{names:?}");
    assert_eq!(names.last(), Some(&"run ended"), "{names:?}");
    // The last period commanded the safe state: hold, x_c where it was.
    let last = back.cycles.last().unwrap();
    assert_eq!(serde_json::to_value(last.mode).unwrap(), "hold");
}

#[test]
fn sigint_during_a_realtime_run_leaves_a_complete_log() {
    stop_with(libc::SIGINT, "SIGINT");
}

#[test]
fn sigterm_during_a_realtime_run_leaves_a_complete_log() {
    stop_with(libc::SIGTERM, "SIGTERM");
}

/// A run without a log, stopped by `sig`: it says so, and claims no log.
fn stop_without_log(sig: i32, name: &str) {
    let child = start_with(&["--no-log".as_ref()]);
    // Under way: past the profile's load and the signals' set-up (no log to watch for).
    std::thread::sleep(Duration::from_millis(1500));
    kill(&child, sig);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(128 + sig), "{stderr}");
    assert!(
        stderr.contains(&format!("stopped by {name}; no log (--no-log)")),
        "{stderr}"
    );
    assert!(!stderr.contains("log is complete"), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(report["log"].is_null());
    assert!(report["cycles"].as_u64().unwrap() > 20);
}

#[test]
fn sigint_during_a_run_without_log_claims_no_log() {
    stop_without_log(libc::SIGINT, "SIGINT");
}

#[test]
fn sigterm_during_a_run_without_log_claims_no_log() {
    stop_without_log(libc::SIGTERM, "SIGTERM");
}

#[test]
fn a_sigkilled_run_reads_back_to_within_a_second_of_the_kill() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let mut child = start(&log);
    wait_for_log(&log);
    std::thread::sleep(Duration::from_millis(2300));
    let killed_at_ns = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_nanos() as u64;
    kill(&child, libc::SIGKILL);
    child.wait().unwrap();

    assert!(
        read_log(&log, false).is_err(),
        "an unfinished file must not pass a strict read"
    );
    let back = read_log(&log, true).unwrap();
    assert!(!back.complete);
    assert!(back.recovered_note.is_some());
    assert!(!back.cycles.is_empty());
    let last_ns = *back.cycle_log_times_ns.last().unwrap();
    let lost_s = killed_at_ns.saturating_sub(last_ns) as f64 / 1e9;
    // One flush a second, plus the time a flush itself takes on a loaded machine.
    assert!(lost_s <= 1.2, "lost {lost_s} s of periods");

    // A recovering reader nobody here wrote, where it is installed (CI installs it).
    let have_python = Command::new("python3")
        .args(["-c", "import mcap.stream_reader, zstandard"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have_python {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but python3 cannot import mcap"
        );
        eprintln!("skipped the Python part: python mcap not installed");
        return;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/recover_count.py");
    let out = Command::new("python3").arg(script).arg(&log).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let py: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(py["cycles"].as_u64().unwrap(), back.cycles.len() as u64);
    assert_eq!(py["last_n"].as_u64().unwrap(), back.cycles.last().unwrap().n);
}
