//! The RDT link against the emulator, one behaviour at a time: the sensor's own tare
//! (software bias) and the biased stream after it, a sample count honoured to the record,
//! the stream stopped when the device is dropped, and the sensor's frame on the flange.
//! Every expected value is worked out by hand from the wrench held and the calibration.

use std::net::UdpSocket;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use saac_console::device::ForceDevice;
use saac_console::io::runtime::Placement;
use saac_console::netft::client;
use saac_console::netft::codec::{RdtCommand, Record};
use saac_console::netft::device::NetftForce;
use saac_console::netft::emulator::{EmulatorSetup, RdtEmulator};
use saac_console::netft::feed::WrenchFeed;
use saac_console::netft::gauges::SensorModel;
use saac_console::profile::netft::{NetftParams, NetftTare};

/// 1,000 counts/N and counts/N·m: a wrench is read to 1e-3.
const CPF: f64 = 1000.0;

fn setup() -> EmulatorSetup {
    EmulatorSetup {
        rate_hz: 1000.0,
        counts_per_n: CPF,
        counts_per_nm: CPF,
        faults: vec![],
        seed: 7,
        fifo_priority: None,
        // A perfect sensor: the wrenches below are read to the count.
        sensor: SensorModel::default(),
    }
}

fn params(addr: std::net::SocketAddr) -> NetftParams {
    NetftParams {
        address: addr.to_string(),
        counts_per_n: CPF,
        counts_per_nm: CPF,
        ..NetftParams::default()
    }
}

/// The device's next fresh wrench, within 1 s.
fn next_wrench(dev: &mut NetftForce) -> [f64; 6] {
    let t0 = Instant::now();
    loop {
        if let Some(w) = dev.wrench() {
            return w;
        }
        assert!(t0.elapsed() < Duration::from_secs(1), "no fresh record");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn close(got: [f64; 6], want: [f64; 6], what: &str) {
    for (g, w) in got.iter().zip(&want) {
        // One count of 1e-3, and the rounding of the emulator's counts.
        assert!((g - w).abs() <= 1.0 / CPF + 1e-12, "{what}: {got:?} vs {want:?}");
    }
}

fn until(what: &str, f: impl Fn() -> bool) {
    let t0 = Instant::now();
    while !f() {
        assert!(t0.elapsed() < Duration::from_secs(2), "{what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_sensor_tare_biases_the_stream_and_later_forces_read_against_it() {
    let held = [1.5, -2.0, 12.0, 0.1, -0.2, 0.05];
    let n = NetftParams::default();
    let (feed, reader) = WrenchFeed::new(&n, held);
    let emu = RdtEmulator::start(UdpSocket::bind("127.0.0.1:0").unwrap(), reader, setup()).unwrap();
    let p = NetftParams {
        tare: NetftTare::Sensor,
        ..params(emu.addr())
    };
    let (mut dev, first) = NetftForce::start(&p, Placement::default()).unwrap();
    assert_eq!(
        emu.counters().biases.load(Ordering::Relaxed),
        1,
        "one bias request"
    );
    // After the bias the sensor reads zero where it was.
    close(first, [0.0; 6], "first record after the bias");
    close(next_wrench(&mut dev), [0.0; 6], "the biased stream");
    // 3 N more on z: the stream reads 3 N, not 15 N.
    feed.publish_flange([1.5, -2.0, 15.0, 0.1, -0.2, 0.05]);
    std::thread::sleep(Duration::from_millis(20));
    close(
        next_wrench(&mut dev),
        [0.0, 0.0, 3.0, 0.0, 0.0, 0.0],
        "after 3 N more",
    );
}

#[test]
fn without_a_tare_the_device_reads_the_wrench_held() {
    let held = [1.5, -2.0, 12.0, 0.1, -0.2, 0.05];
    let (_feed, reader) = WrenchFeed::new(&NetftParams::default(), held);
    let emu = RdtEmulator::start(UdpSocket::bind("127.0.0.1:0").unwrap(), reader, setup()).unwrap();
    let (mut dev, first) = NetftForce::start(&params(emu.addr()), Placement::default()).unwrap();
    assert_eq!(emu.counters().biases.load(Ordering::Relaxed), 0);
    close(first, held, "first record");
    close(next_wrench(&mut dev), held, "the stream");
}

#[test]
fn a_start_with_a_sample_count_gets_that_many_records() {
    let (_feed, reader) = WrenchFeed::new(&NetftParams::default(), [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let emu = RdtEmulator::start(UdpSocket::bind("127.0.0.1:0").unwrap(), reader, setup()).unwrap();
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    client::send(&s, emu.addr(), RdtCommand::Start, 25).unwrap();
    let mut buf = [0u8; 64];
    let mut seqs = Vec::new();
    while let Ok((len, _)) = s.recv_from(&mut buf) {
        assert_eq!(len, 36, "a record is 36 bytes");
        let r = Record::decode(&buf[..len]).unwrap();
        assert_eq!(r.status, 0);
        // 1 N at 1,000 counts/N.
        assert_eq!(r.counts[2], 1000);
        seqs.push(r.rdt_sequence);
    }
    assert_eq!(seqs.len(), 25, "{seqs:?}");
    assert!(seqs.windows(2).all(|w| w[1] == w[0] + 1), "{seqs:?}");
}

#[test]
fn dropping_the_device_stops_the_stream() {
    let (_feed, reader) = WrenchFeed::new(&NetftParams::default(), [0.0; 6]);
    let emu = RdtEmulator::start(UdpSocket::bind("127.0.0.1:0").unwrap(), reader, setup()).unwrap();
    let (dev, _) = NetftForce::start(&params(emu.addr()), Placement::default()).unwrap();
    assert_eq!(emu.counters().stops.load(Ordering::Relaxed), 0);
    drop(dev);
    until("the emulator saw the stop", || {
        emu.counters().stops.load(Ordering::Relaxed) == 1
    });
    // Stopped: nothing more is sent.
    std::thread::sleep(Duration::from_millis(20));
    let sent = emu.counters().sent.load(Ordering::Relaxed);
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(
        emu.counters().sent.load(Ordering::Relaxed),
        sent,
        "still streaming"
    );
}

#[test]
fn a_turned_sensor_reads_in_its_frame_and_the_device_gives_the_flange_wrench() {
    // Yawed 90° on the flange, 0.1 m out along the flange's z.
    let n = NetftParams {
        sensor_rpy_rad: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
        sensor_xyz_m: [0.0, 0.0, 0.1],
        ..NetftParams::default()
    };
    // 10 N along the flange's x, no torque about the flange's origin.
    let flange = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let (_feed, reader) = WrenchFeed::new(&n, flange);
    let emu = RdtEmulator::start(UdpSocket::bind("127.0.0.1:0").unwrap(), reader, setup()).unwrap();
    // What the sensor itself sends: its x is the flange's y, so the flange's x is its −y,
    // and about its origin (0.1 m up) the force has torque −p × f = −(0,0,0.1) × (10,0,0)
    // = (0, −1, 0) N·m in the flange's axes, (−1, 0, 0) in the sensor's.
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    client::send(&s, emu.addr(), RdtCommand::Start, 1).unwrap();
    let mut buf = [0u8; 64];
    let (len, _) = s.recv_from(&mut buf).unwrap();
    let r = Record::decode(&buf[..len]).unwrap();
    assert_eq!(r.counts, [0, -10_000, 0, -1000, 0, 0]);
    let (_, first) = NetftForce::start(
        &NetftParams {
            address: emu.addr().to_string(),
            counts_per_n: CPF,
            counts_per_nm: CPF,
            ..n
        },
        Placement::default(),
    )
    .unwrap();
    close(first, flange, "the flange's wrench back");
}
