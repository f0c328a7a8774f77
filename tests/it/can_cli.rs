//! The CAN commands on the command line: a cell that is not there is one line and exit
//! status 1; `saac emulate` refuses what it cannot play with status 2; and a console run
//! against `saac emulate` on loopback works as the README says.

use std::io::{BufRead, BufReader};
use std::net::TcpListener;
use std::path::Path;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn one_line_error(out: &std::process::Output, status: i32, starts: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(status), "{err}");
    assert_eq!(err.lines().count(), 1, "{err:?}");
    assert!(err.starts_with(starts), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn no_cell_at_the_address_is_one_line_and_status_1() {
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let text = std::fs::read_to_string(root().join("profiles/aubo-i5-emulated.toml"))
        .unwrap()
        .replace(
            "extends = \"base/",
            concat!("extends = \"", env!("CARGO_MANIFEST_DIR"), "/profiles/base/"),
        )
        .replace("127.0.0.1:29536", &format!("127.0.0.1:{port}"));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nobody.toml");
    std::fs::write(&p, text).unwrap();
    let out = Command::new(BIN)
        .args(["run", "--headless", "--no-log", "--profile"])
        .arg(&p)
        .output()
        .unwrap();
    one_line_error(
        &out,
        1,
        &format!("error: cannot connect to socketcand at 127.0.0.1:{port}: "),
    );
}

#[test]
fn emulate_refuses_a_profile_without_can_and_a_bad_address() {
    let out = Command::new(BIN)
        .args(["emulate", "--listen", "127.0.0.1:0", "--profile"])
        .arg(root().join("profiles/paper-s1.toml"))
        .output()
        .unwrap();
    one_line_error(&out, 2, "error: ");
    assert!(String::from_utf8_lossy(&out.stderr).contains("[can] table"));
    let out = Command::new(BIN)
        .args(["emulate", "--listen", "nonsense", "--profile"])
        .arg(root().join("profiles/aubo-i5-emulated.toml"))
        .output()
        .unwrap();
    one_line_error(&out, 2, "error: --listen nonsense: cannot listen: ");
}

#[test]
fn the_console_runs_against_saac_emulate() {
    let mut emu = Command::new(BIN)
        .args(["emulate", "--listen", "127.0.0.1:0", "--once", "--profile"])
        .arg(root().join("profiles/aubo-i5-emulated.toml"))
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    let mut emu_out = BufReader::new(emu.stdout.take().unwrap());
    emu_out.read_line(&mut first).unwrap();
    let addr = first
        .split_whitespace()
        .find(|w| w.starts_with("127.0.0.1:"))
        .unwrap();
    let text = std::fs::read_to_string(root().join("profiles/aubo-i5-emulated.toml"))
        .unwrap()
        .replace(
            "extends = \"base/",
            concat!("extends = \"", env!("CARGO_MANIFEST_DIR"), "/profiles/base/"),
        )
        .replace("127.0.0.1:29536", addr);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("emulated.toml");
    std::fs::write(&p, text).unwrap();
    let out = Command::new(BIN)
        .args([
            "run",
            "--headless",
            "--no-log",
            "--duration",
            "10",
            "--window",
            "5:10",
            "--report",
            "json",
        ])
        .arg("--profile")
        .arg(&p)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["faults"], serde_json::json!([]));
    assert!(r["t_settle_s"].is_number(), "{r}");
    // Within the ±5 % band in the window, as on the simulator (profiles_run.rs).
    assert!(r["max_abs_error_n"].as_f64().unwrap() <= 0.5, "{r}");
    assert!(emu.wait().unwrap().success());
    let mut held = String::new();
    emu_out.read_line(&mut held).unwrap();
    let held: serde_json::Value = serde_json::from_str(&held).unwrap();
    // And one after the run, at which the drives' disable takes effect.
    assert_eq!(held["syncs"], 2001, "one SYNC a period: {held}");
}

#[test]
fn a_real_cell_is_refused_at_fast_pace() {
    // A real arm would get its periods faster than 200 Hz.
    let out = Command::new(BIN)
        .args(["run", "--headless", "--no-log", "--pace", "fast", "--profile"])
        .arg(root().join("profiles/aubo-i5.toml"))
        .output()
        .unwrap();
    one_line_error(
        &out,
        2,
        "error: profile \"aubo-i5\" drives a real cell (can.emulated = false, can0)",
    );
    // Without --pace a real cell runs at its period: the pace is not what stops it (this
    // machine has no can0; the open is).
    let out = Command::new(BIN)
        .args(["run", "--headless", "--no-log", "--duration", "0.1", "--profile"])
        .arg(root().join("profiles/aubo-i5.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("--pace"), "{err}");
}
