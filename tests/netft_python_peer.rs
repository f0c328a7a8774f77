//! An independent peer: PyPI `NetFT` (2.0.1) reads the RDT emulator (tests/python/
//! netft_peer.py): one measurement, then 50 records of a stream, then stop. Its values,
//! scaled by the profile's counts, must be the wrench the emulator held, to one count.
//!
//! NetFT always uses port 49152, so the emulator binds 127.0.0.7:49152 (all of 127/8 is
//! loopback). Ignored where `NetFT` was missing when it was built (build.rs), except on
//! CI, where a missing one fails it.

use std::net::UdpSocket;
use std::process::Command;
use std::time::Duration;

use saac_console::io::latest;
use saac_console::netft::emulator::{EmulatorSetup, RdtEmulator};

fn python() -> String {
    let py = std::env::var("SAAC_NETFT_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&py)
        .args(["-c", "import NetFT"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(ok, "{py} cannot import NetFT (pip install NetFT==2.0.1)");
    py
}

#[test]
#[cfg_attr(
    not(saac_peer_netft),
    ignore = "needs python3 (or SAAC_NETFT_PYTHON) with NetFT (pip install NetFT==2.0.1); then touch build.rs"
)]
fn pypi_netft_reads_the_wrench_the_emulator_holds_to_one_count() {
    let py = python();
    // OnRobot HEX's calibration: 10,000 counts/N, 100,000 counts/N·m.
    let (cpf, cpt) = (1e4, 1e5);
    let wrench = [1.25, -2.5, 12.3456, 0.125, -0.0625, 0.03125];
    let (mut w, r) = latest::cell(wrench);
    w.publish(wrench);
    let socket = UdpSocket::bind("127.0.0.7:49152").expect("127.0.0.7:49152 is free");
    let emu = RdtEmulator::start(
        socket,
        r,
        EmulatorSetup {
            rate_hz: 1000.0,
            counts_per_n: cpf,
            counts_per_nm: cpt,
            faults: vec![],
            seed: 1,
            fifo_priority: None,
        },
    )
    .unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/netft_peer.py");
    let out = Command::new(&py).args([script, "127.0.0.7"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let line = String::from_utf8(out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    // Counts by hand: 1.25 N × 10,000 = 12,500; 0.125 N·m × 100,000 = 12,500; …
    let want = [12_500.0, -25_000.0, 123_456.0, 12_500.0, -6_250.0, 3_125.0];
    for key in ["one", "stream_last"] {
        let got: Vec<f64> = v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (i, (g, e)) in got.iter().zip(want).enumerate() {
            assert!((g - e).abs() <= 1.0, "{key}[{i}]: {g} counts, want {e}");
            let scale = if i < 3 { cpf } else { cpt };
            assert!((g / scale - wrench[i]).abs() <= 1.0 / scale, "{key}[{i}]");
        }
    }
    assert_eq!(v["stream_n"], 50);
    // NetFT's stop reached the emulator, which sent nothing more.
    std::thread::sleep(Duration::from_millis(300));
    assert!(emu.counters().stops.load(std::sync::atomic::Ordering::Relaxed) >= 1);
    let sent = emu.counters().sent.load(std::sync::atomic::Ordering::Relaxed);
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(
        emu.counters().sent.load(std::sync::atomic::Ordering::Relaxed),
        sent
    );
}
