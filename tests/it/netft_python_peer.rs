//! An independent peer: PyPI `NetFT` (2.0.1) reads the RDT emulator (tests/python/
//! netft_peer.py): one measurement, then a stream, then stop. A perfect sensor's values,
//! scaled by the profile's counts, must be the wrench the emulator held, to one count; a
//! noisy one's records, with the arm still, must each carry their own noise, of the
//! profile's law.
//!
//! NetFT always uses port 49152, so the emulator binds 127.0.0.7:49152 (all of 127/8 is
//! loopback). Ignored where `NetFT` was missing when it was built (build.rs), except on
//! CI, where a missing one fails it.

use std::net::UdpSocket;
use std::process::Command;
use std::time::Duration;

use saac_console::arm::period_wrench::PeriodWrench;
use saac_console::arm::trace::ForceTrace;
use saac_console::io::latest;
use saac_console::netft::emulator::{EmulatorSetup, RdtEmulator};
use saac_console::netft::feed::{SensedPeriod, WrenchFeed};
use saac_console::netft::gauges::SensorModel;
use saac_console::profile::netft::NetftParams;
use saac_console::sim::params::Sensor;

/// NetFT's port is fixed: one emulator on 127.0.0.7:49152 at a time.
static PORT: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn python() -> String {
    let py = std::env::var("SAAC_NETFT_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&py)
        .args(["-c", "import NetFT"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(ok, "{py} cannot import NetFT (pip install NetFT==2.0.1)");
    py
}

/// NetFT's reading of `n` streamed records (after one measurement), as its JSON line.
fn peer(py: &str, n: u32) -> serde_json::Value {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/netft_peer.py");
    let out = Command::new(py)
        .args([script, "127.0.0.7", &n.to_string()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let line = String::from_utf8(out.stdout).unwrap();
    serde_json::from_str(line.trim()).unwrap()
}

#[test]
#[cfg_attr(
    not(saac_peer_netft),
    ignore = "needs python3 (or SAAC_NETFT_PYTHON) with NetFT (pip install NetFT==2.0.1); then touch build.rs"
)]
fn pypi_netft_reads_the_wrench_the_emulator_holds_to_one_count() {
    let _port = PORT.lock().unwrap_or_else(|e| e.into_inner());
    let py = python();
    // OnRobot HEX's calibration: 10,000 counts/N, 100,000 counts/N·m.
    let (cpf, cpt) = (1e4, 1e5);
    let wrench = [1.25, -2.5, 12.3456, 0.125, -0.0625, 0.03125];
    let (mut w, r) = latest::cell(SensedPeriod::held(wrench));
    w.publish(SensedPeriod::held(wrench));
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
            sensor: SensorModel::default(),
        },
    )
    .unwrap();
    let v = peer(&py, 50);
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

#[test]
#[cfg_attr(
    not(saac_peer_netft),
    ignore = "needs python3 (or SAAC_NETFT_PYTHON) with NetFT (pip install NetFT==2.0.1); then touch build.rs"
)]
fn pypi_netft_sees_fresh_noise_in_every_record_with_the_arm_still() {
    let _port = PORT.lock().unwrap_or_else(|e| e.into_inner());
    let py = python();
    // 5 N along the flange's z on a tool of 2 N, the arm still (its period long over);
    // ±0.05 N uniform noise, no low-pass, at 1 kHz; a count is a µN.
    let cpf = 1e6;
    let (feed, reader) = WrenchFeed::new(&NetftParams::default(), [0.0; 6]);
    let still = PeriodWrench {
        base: [0.0, 0.0, -2.0, 0.0, 0.0, 0.0],
        per_newton: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        force: ForceTrace::constant(5.0),
        true_force: true,
    };
    feed.publish_period(&still, 0.005, 1.0);
    let noise = Sensor {
        bias_n: 0.0,
        noise_n: 0.05,
        cutoff_hz: None,
    };
    let socket = UdpSocket::bind("127.0.0.7:49152").expect("127.0.0.7:49152 is free");
    let _emu = RdtEmulator::start(
        socket,
        reader,
        EmulatorSetup {
            rate_hz: 1000.0,
            counts_per_n: cpf,
            counts_per_nm: cpf,
            faults: vec![],
            seed: 3,
            fifo_priority: None,
            sensor: SensorModel {
                sensor: noise,
                control_period_s: 0.005,
            },
        },
    )
    .unwrap();
    let v = peer(&py, 2000);
    let fz_n: Vec<f64> = v["stream_fz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() / cpf)
        .collect();
    assert_eq!(fz_n.len(), 2000);
    assert!(
        fz_n.iter().all(|f| (f - 3.0).abs() <= 0.05 + 1.0 / cpf),
        "beyond ±0.05 N"
    );
    assert!(fz_n.windows(2).all(|w| w[0] != w[1]), "a record repeated");
    let n = fz_n.len() as f64;
    let mean_n = fz_n.iter().sum::<f64>() / n;
    let sd_n = (fz_n.iter().map(|f| (f - mean_n).powi(2)).sum::<f64>() / n).sqrt();
    // Record to record, uncorrelated: the lag-1 correlation near 0.
    let lag1 = fz_n
        .windows(2)
        .map(|w| (w[0] - mean_n) * (w[1] - mean_n))
        .sum::<f64>()
        / ((n - 1.0) * sd_n * sd_n);
    let want_sd_n = 0.05 / 3f64.sqrt();
    eprintln!(
        "NetFT over 2000 records at 1 kHz: Fz mean {mean_n:.5} N, sd {sd_n:.5} N (uniform ±0.05 N: {want_sd_n:.5}), lag-1 correlation {lag1:.3}"
    );
    assert!((mean_n - 3.0).abs() < 0.004, "mean {mean_n} N");
    assert!((sd_n / want_sd_n - 1.0).abs() < 0.1, "sd {sd_n} N");
    assert!(lag1.abs() < 0.1, "lag-1 correlation {lag1}");
}
