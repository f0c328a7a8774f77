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

    // 20 steps of 1 mrad, then 400 periods holding the target (2 s: the servoJoint law the
    // peer asks for, lookahead 0.2 s and gain 120, brings the joint within 1e-5 rad by then).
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
            "400",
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

    // 420 servoJoints taken and the refused jump, which is a period too; refused: the
    // one before servo mode, the jump, the one after.
    assert_eq!(held["servo_periods"], 421);
    assert_eq!(held["refused"], 3);
    assert_eq!(held["servo_mode"], false);
    assert_eq!(seen["servoed"], 420);
    // The jump and the period after it held the target: the joints the SDK read last are
    // the emulator's (the refused jump is a period, in which the smoothed joint still comes
    // on by under a µrad), and joint 3 is at the ramp's end.
    let (h, s) = (floats(&held["joints_rad"]), floats(&seen["q_end"]));
    for (i, (a, b)) in h.iter().zip(&s).enumerate() {
        assert!((a - b).abs() <= 1e-6, "joint {}: emulator {a}, SDK {b}", i + 1);
    }
    let q0 = floats(&seen["q0"]);
    assert!(
        (s[2] - (q0[2] + 0.02)).abs() < 1e-5,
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

/// The passwords of the login test: edge cases and random ones, as UTF-8.
fn login_passwords() -> Vec<String> {
    let mut v: Vec<String> = [
        "",
        "123456",
        "1",
        "password",
        "a b\tc",
        "a\nb",
        "pässwörd",
        "日本語",
        "🔒x",
        "ÿ",
        "\u{7f}\u{1}",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // 64 bytes, and longer.
    v.push("abcdefghijklmnopqrstuvwxyz0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ01".into());
    v.push("X".repeat(300));
    // Random printable ASCII and random code points, from a fixed seed (xorshift).
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    for _ in 0..8 {
        let n = 1 + (next() % 40) as usize;
        v.push((0..n).map(|_| char::from(0x20 + (next() % 95) as u8)).collect());
    }
    for _ in 0..4 {
        let n = 1 + (next() % 12) as usize;
        v.push(
            (0..n)
                .filter_map(|_| char::from_u32(0x80 + (next() % 0x2_0000) as u32))
                .collect(),
        );
    }
    assert_eq!(v[11].len(), 64);
    v
}

fn hex_lines(passwords: &[String]) -> String {
    passwords
        .iter()
        .map(|p| {
            let hex: String = p.bytes().map(|b| format!("{b:02x}")).collect();
            format!("x{hex}\n")
        })
        .collect()
}

/// A listener that answers the SDK's connect sequence and records every login body.
fn recording_listener(logins: usize) -> (u16, std::thread::JoinHandle<Vec<Vec<u8>>>) {
    use saac_console::arcs::codec::{self, Decoder, Incoming};
    use std::io::Write;
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = l.local_addr().unwrap().port();
    let h = std::thread::spawn(move || {
        let mut bodies = Vec::new();
        for _ in 0..logins {
            let (mut s, _) = l.accept().unwrap();
            s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
            let mut d = Decoder::new(1 << 20);
            let mut buf = [0u8; 4096];
            'conn: loop {
                while let Some(b) = d.next_body().unwrap() {
                    let reply = match codec::parse_incoming(&b).unwrap() {
                        Incoming::Login(_) => {
                            bodies.push(b.clone());
                            codec::LOGIN_ACCEPTED.to_vec()
                        }
                        Incoming::Request(r) => {
                            let v = match r.method.as_str() {
                                "SystemInfo.getInterfaceVersionCode" => serde_json::json!(24000),
                                "getRobotNames" => serde_json::json!(["rob1"]),
                                _ => serde_json::json!([]),
                            };
                            codec::encode_result(r.id.as_ref(), &v)
                        }
                    };
                    s.write_all(&codec::frame(&reply)).unwrap();
                }
                match s.read(&mut buf) {
                    Ok(0) | Err(_) => break 'conn,
                    Ok(n) => d.push(&buf[..n]),
                }
            }
        }
        bodies
    });
    (port, h)
}

/// The SDK's login body, recorded, is ours byte for byte, for every password.
#[test]
#[cfg_attr(
    not(saac_peer_aubo),
    ignore = "needs .venv-aubo with pyaubo-sdk (as .ci/run makes it) or SAAC_AUBO_PYTHON; then touch build.rs"
)]
fn the_sdks_login_body_is_ours_byte_for_byte() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = peer_python(root);
    let passwords = login_passwords();
    assert!(passwords.len() >= 20);
    let dir = tempfile::tempdir().unwrap();
    let list = dir.path().join("passwords");
    std::fs::write(&list, hex_lines(&passwords)).unwrap();
    let (port, listener) = recording_listener(passwords.len());
    let peer = Command::new(&python)
        .arg(root.join("tests/python/aubo_login_peer.py"))
        .args(["--port", &port.to_string(), "--passwords"])
        .arg(&list)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&peer.stdout).to_string();
    assert!(
        peer.status.success(),
        "aubo_login_peer.py: {out}{}",
        String::from_utf8_lossy(&peer.stderr)
    );
    let bodies = listener.join().unwrap();
    assert_eq!(bodies.len(), passwords.len(), "{out}");
    for (pw, body) in passwords.iter().zip(&bodies) {
        let ours = saac_console::arcs::codec::encode_login("aubo", pw);
        assert_eq!(
            &ours,
            body,
            "password {pw:?}: ours {:?}, the SDK's {:?}",
            String::from_utf8_lossy(&ours),
            String::from_utf8_lossy(body)
        );
    }
    // And the SDK took the emulator's success reply as one: every login returned 0.
    let seen = json(out.trim());
    for r in seen["results"].as_array().unwrap() {
        assert_eq!(r["login"], 0, "{r}");
    }
}

/// `saac emulate` checks the digest: the SDK gets in with the profile's password, and the
/// SDK itself reads the emulator's answer to a wrong one as a refusal (its login raises),
/// after which the connection is closed.
#[test]
#[cfg_attr(
    not(saac_peer_aubo),
    ignore = "needs .venv-aubo with pyaubo-sdk (as .ci/run makes it) or SAAC_AUBO_PYTHON; then touch build.rs"
)]
fn the_emulator_lets_the_right_password_in_and_the_sdk_reads_a_wrong_one_as_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = peer_python(root);
    let mut emu = Command::new(BIN)
        .args(["emulate", "--listen", "127.0.0.1:0", "--profile"])
        .arg(root.join("profiles/aubo-i5-arcs-emulated.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(emu.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    let port = first
        .split_whitespace()
        .find_map(|w| w.strip_prefix("127.0.0.1:"))
        .unwrap_or_else(|| panic!("no address in {first:?}"))
        .to_owned();
    let dir = tempfile::tempdir().unwrap();
    let list = dir.path().join("passwords");
    let tries = [
        "123456".to_string(),
        "654321".into(),
        String::new(),
        "123456".into(),
    ];
    std::fs::write(&list, hex_lines(&tries)).unwrap();
    let peer = Command::new(&python)
        .arg(root.join("tests/python/aubo_login_peer.py"))
        .args(["--port", &port, "--timeout-ms", "500", "--passwords"])
        .arg(&list)
        .output()
        .unwrap();
    let _ = emu.kill();
    let mut err = String::new();
    let _ = emu.stderr.take().unwrap().read_to_string(&mut err);
    let _ = emu.wait();
    let text = String::from_utf8_lossy(&peer.stdout).to_string();
    assert!(
        peer.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&peer.stderr)
    );
    let seen = json(text.trim());
    let r = seen["results"].as_array().unwrap();
    for ok in [&r[0], &r[3]] {
        assert_eq!(ok["login"], 0, "{ok}");
        assert_eq!(ok["names"], serde_json::json!(["rob1"]), "{ok}");
    }
    for refused in [&r[1], &r[2]] {
        assert!(
            refused.get("login").is_none(),
            "the SDK's login returned: {refused}"
        );
        assert!(refused["raised"].as_str().is_some(), "{refused}");
        assert_eq!(refused["connected_after"], false, "{refused}");
    }
    assert_eq!(
        err.matches("login refused for user \"aubo\": wrong password; closing")
            .count(),
        2,
        "{err}"
    );
}

/// AUBO's SDK beside the console: while the console polishes `line-tilted` on the
/// emulated cabinet (at real time), the SDK, a second client of the same cabinet, reads its
/// joints every 20 ms. Each reading is the joints of one of the console's periods (to the
/// bit: the same arm), and by their forward kinematics the tool goes along the path, from
/// its start to its end 80 mm on, and home.
#[test]
#[cfg_attr(
    not(saac_peer_aubo),
    ignore = "needs .venv-aubo with pyaubo-sdk (as .ci/run makes it) or SAAC_AUBO_PYTHON; then touch build.rs"
)]
fn aubos_sdk_reads_the_joints_of_a_task_the_console_runs_on_the_cabinet() {
    use saac_console::arm::frame::WorkFrame;
    use saac_console::arm::kinematics::Arm;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = peer_python(root);
    let dir = tempfile::tempdir().unwrap();
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let text = std::fs::read_to_string(root.join("profiles/aubo-i5-arcs-emulated.toml"))
        .unwrap()
        .replace(
            "extends = \"base/",
            concat!("extends = \"", env!("CARGO_MANIFEST_DIR"), "/profiles/base/"),
        )
        .replace("127.0.0.1:30004", &format!("127.0.0.1:{port}"))
        .replace("late_periods = 3 ", "late_periods = 40 ")
        + "\n[safety]\nmissed_deadline_burst = 40\nstale_periods = 40\n";
    let profile = dir.path().join("cell.toml");
    std::fs::write(&profile, &text).unwrap();
    let mut emu = Command::new(BIN)
        .args(["emulate", "--profile"])
        .arg(&profile)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "the emulator never listened"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
    let log = dir.path().join("task.mcap");
    let console = Command::new(BIN)
        .args(["run", "--headless", "--pace", "realtime", "--profile"])
        .arg(&profile)
        .arg("--task")
        .arg(root.join("profiles/tasks/line-tilted.toml"))
        .arg("--log")
        .arg(&log)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let watch = Command::new(&python)
        .arg(root.join("tests/python/aubo_watch.py"))
        .args(["--port", &port.to_string(), "--seconds", "12"])
        .output()
        .unwrap();
    let console = console.wait_with_output().unwrap();
    let _ = emu.kill();
    let _ = emu.wait();
    assert!(
        console.status.success(),
        "{}",
        String::from_utf8_lossy(&console.stderr)
    );
    let out = String::from_utf8_lossy(&watch.stdout).to_string();
    assert!(
        watch.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&watch.stderr)
    );
    let seen = json(out.trim());
    let samples: Vec<Vec<f64>> = seen["samples"].as_array().unwrap().iter().map(floats).collect();
    assert!(samples.len() > 200, "{} readings", samples.len());
    let cycles = saac_console::log::read_log(&log, false).unwrap().cycles;
    let logged: Vec<[f64; 6]> = cycles
        .iter()
        .map(|c| [c.q1_rad, c.q2_rad, c.q3_rad, c.q4_rad, c.q5_rad, c.q6_rad])
        .collect();
    // Each reading is the arm of one of the console's periods, to the bit, or one the
    // console skipped (a reply it read late, behind a newer one; after its last period,
    // where its last servoJoint took the arm): within a mrad of one it logged.
    let mut exact = 0;
    for s in &samples {
        let near = |tol: f64| {
            logged
                .iter()
                .any(|q| q.iter().zip(s).all(|(a, b)| (a - b).abs() <= tol))
        };
        if near(1e-12) {
            exact += 1;
        } else {
            assert!(
                near(1e-3),
                "the SDK read joints no period of the console had: {s:?}"
            );
        }
    }
    // Most of them are the console's own.
    assert!(
        2 * exact > samples.len(),
        "{exact} of {} readings are a period's",
        samples.len()
    );
    // By their FK the tool goes along the path: from x = 0 to 80 mm on it, y = 0.
    let p = saac_console::profile::load(&profile).unwrap().0;
    let arm = Arm::aubo_i5(p.arm.tool.tcp_m, p.arm.joint_limit_rad, p.arm.min_singular_value);
    let w = WorkFrame::of(&p.arm);
    let lateral: Vec<[f64; 2]> = samples
        .iter()
        .map(|s| w.lateral_m(&arm.tcp(&std::array::from_fn(|j| s[j]))))
        .collect();
    let xs: Vec<f64> = lateral.iter().map(|l| l[0]).collect();
    let (lo, hi) = (
        xs.iter().cloned().fold(f64::MAX, f64::min),
        xs.iter().cloned().fold(f64::MIN, f64::max),
    );
    assert!(
        lo.abs() < 1e-3 && (hi - 0.08).abs() < 1e-3,
        "the tool went from {lo} to {hi} m"
    );
    assert!(lateral.iter().all(|l| l[1].abs() < 1e-3), "off the path's line");
    let along = xs.windows(2).filter(|w| w[1] > w[0] + 1e-5).count();
    assert!(along > 100, "{along} readings along the path");
}
