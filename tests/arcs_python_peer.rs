//! An independent peer: AUBO's own Python SDK (PyPI pyaubo-sdk, module pyaubo_sdk) drives
//! `saac emulate`'s ARCS cabinet (tests/python/aubo_peer.py): connect, login, servo mode,
//! a ramp of joint 3 and a hold, the joints and the wrench read back, a jump the cabinet
//! refuses, servo mode off. What the SDK read must be what the emulator held (printed by
//! `--once` when the client leaves).
//!
//! The peer's Python: `SAAC_AUBO_PYTHON`, else `.venv-aubo/bin/python` at the repo's root
//! (.ci/run makes it). Without one (at build time: build.rs) the test is ignored; on CI,
//! and wherever it runs, a Python without pyaubo_sdk fails it.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_saac");

/// The Python that imports pyaubo_sdk; without one the test fails (build.rs has it
/// ignored where there was none when it was built).
fn peer_python(root: &Path) -> PathBuf {
    let candidate = match std::env::var_os("SAAC_AUBO_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => root.join(".venv-aubo/bin/python"),
    };
    let ok = Command::new(&candidate)
        .args(["-c", "import pyaubo_sdk"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "{} cannot import pyaubo_sdk (set SAAC_AUBO_PYTHON to a Python with pyaubo-sdk, or \
         python3 -m venv .venv-aubo && .venv-aubo/bin/pip install pyaubo-sdk)",
        candidate.display()
    );
    candidate
}

fn json(line: &str) -> serde_json::Value {
    serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"))
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
#[cfg_attr(
    not(saac_peer_aubo),
    ignore = "needs .venv-aubo with pyaubo-sdk (as .ci/run makes it) or SAAC_AUBO_PYTHON; then touch build.rs"
)]
fn aubos_sdk_drives_the_emulated_cabinet_and_reads_what_it_holds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = peer_python(root);
    let mut emu = Command::new(BIN)
        .args(["emulate", "--listen", "127.0.0.1:0", "--once", "--profile"])
        .arg(root.join("profiles/aubo-i5-arcs-emulated.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(emu.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    assert!(first.starts_with("saac emulate: ARCS on "), "{first:?}");
    let addr = first
        .split_whitespace()
        .find(|w| w.starts_with("127.0.0.1:"))
        .unwrap_or_else(|| panic!("no address in {first:?}"));
    let port = addr.rsplit(':').next().unwrap();

    // 20 steps of 1 mrad, then 100 periods holding the target.
    let peer = Command::new(&python)
        .arg(root.join("tests/python/aubo_peer.py"))
        .args([
            "--port",
            port,
            "--steps",
            "20",
            "--step-rad",
            "0.001",
            "--hold",
            "100",
        ])
        .output()
        .unwrap();
    let peer_out = String::from_utf8_lossy(&peer.stdout).to_string();
    let peer_err = String::from_utf8_lossy(&peer.stderr).to_string();
    let seen = json(peer_out.trim());
    assert!(
        peer.status.success() && seen["ok"] == true,
        "aubo_peer.py's checks failed: {peer_out}{peer_err}"
    );

    // The emulator exits once the client has gone; bounded wait.
    let t0 = Instant::now();
    while emu.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(10) {
            let _ = emu.kill();
            panic!("saac emulate did not exit after the client left");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut rest = String::new();
    out.read_to_string(&mut rest).unwrap();
    let held = json(rest.trim());

    // 120 servoJoints taken and the refused jump, which is a period too; refused: the
    // one before servo mode, the jump, the one after.
    assert_eq!(held["servo_periods"], 121);
    assert_eq!(held["refused"], 3);
    assert_eq!(held["servo_mode"], false);
    assert_eq!(seen["servoed"], 120);
    // The jump and the period after it held the target: the joints the SDK read last are
    // the emulator's, and joint 3 is at the ramp's end.
    let (h, s) = (floats(&held["joints_rad"]), floats(&seen["q_end"]));
    for (i, (a, b)) in h.iter().zip(&s).enumerate() {
        assert!((a - b).abs() <= 1e-12, "joint {}: emulator {a}, SDK {b}", i + 1);
    }
    let q0 = floats(&seen["q0"]);
    assert!(
        (s[2] - (q0[2] + 0.02)).abs() < 1e-6,
        "joint 3 {} from {}",
        s[2],
        q0[2]
    );
    // The tool in free space: the sensor reads its weight, 0.8 kg · g = 7.845 N, within
    // the sensor's noise (±0.05 N), mostly along the flange's z.
    let w = floats(&seen["wrench"]);
    let f = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    assert!((f - 0.8 * 9.80665).abs() < 0.1, "|F| = {f} N: {w:?}");
    assert!(w[2] > 7.5, "{w:?}");
}
