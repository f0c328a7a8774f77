//! The RDT emulator's records as a real sensor's are: each one a sample of its own. With
//! the arm still, every record has fresh noise (bounded by the amplitude, of the uniform
//! law's variance, never the same twice in a row), and the same seed gives the same noise
//! record by record; within an arm period, the records follow the contact force at their
//! own instants, not the period's last value. Read over UDP with the codec, not the device.

use std::collections::BTreeMap;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

use saac_console::arm::period_wrench::PeriodWrench;
use saac_console::arm::trace::{ForceTrace, TraceRecorder};
use saac_console::netft::client;
use saac_console::netft::codec::{RdtCommand, Record};
use saac_console::netft::emulator::{EmulatorSetup, RdtEmulator};
use saac_console::netft::feed::WrenchFeed;
use saac_console::netft::gauges::SensorModel;
use saac_console::profile::netft::NetftParams;
use saac_console::sim::params::Sensor;

/// A count is a µN: the noise is read well below its amplitude.
const CPF: f64 = 1e6;

fn setup(seed: u64, noise_n: f64) -> EmulatorSetup {
    EmulatorSetup {
        rate_hz: 1000.0,
        counts_per_n: CPF,
        counts_per_nm: CPF,
        faults: vec![],
        seed,
        fifo_priority: None,
        sensor: SensorModel {
            sensor: Sensor {
                bias_n: 0.0,
                noise_n,
                cutoff_hz: None,
            },
            control_period_s: 0.005,
        },
    }
}

/// 5 N along the part's normal (the flange's z) on a tool weighing 2 N, in a period that is
/// over: the arm is still.
fn pressing(f: ForceTrace) -> PeriodWrench {
    PeriodWrench {
        base: [0.0, 0.0, -2.0, 0.0, 0.0, 0.0],
        per_newton: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        force: f,
        true_force: true,
    }
}

/// `n` records from the emulator: ft_sequence → (arrival, Fz in N).
fn records(emu: &RdtEmulator, n: u32) -> BTreeMap<u32, (Instant, f64)> {
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    client::send(&s, emu.addr(), RdtCommand::Start, n).unwrap();
    let mut buf = [0u8; 64];
    let mut out = BTreeMap::new();
    while let Ok((len, _)) = s.recv_from(&mut buf) {
        let r = Record::decode(&buf[..len]).unwrap();
        out.insert(r.ft_sequence, (Instant::now(), f64::from(r.counts[2]) / CPF));
        if out.len() == n as usize {
            break;
        }
    }
    out
}

fn noisy_stream(seed: u64) -> BTreeMap<u32, (Instant, f64)> {
    let (feed, reader) = WrenchFeed::new(&NetftParams::default(), [0.0; 6]);
    feed.publish_period(&pressing(ForceTrace::constant(5.0)), 0.005, 1.0);
    let emu = RdtEmulator::start(UdpSocket::bind("127.0.0.1:0").unwrap(), reader, setup(seed, 0.05)).unwrap();
    records(&emu, 600)
}

#[test]
fn with_the_arm_still_every_record_has_its_own_noise() {
    let a = noisy_stream(7);
    assert!(a.len() >= 590, "{} records", a.len());
    let fz: Vec<f64> = a.values().map(|(_, f)| *f).collect();
    // 5 N less the tool's 2 N, ±0.05 N (and a count of rounding).
    assert!(fz.iter().all(|f| (f - 3.0).abs() <= 0.05 + 1.0 / CPF), "{fz:?}");
    assert!(fz.windows(2).all(|w| w[0] != w[1]), "a record repeated");
    let mean = fz.iter().sum::<f64>() / fz.len() as f64;
    let var = fz.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / fz.len() as f64;
    assert!((mean - 3.0).abs() < 0.005, "mean {mean}");
    // Uniform on ±a: a²/3.
    let want = 0.05f64.powi(2) / 3.0;
    assert!((var / want - 1.0).abs() < 0.2, "variance {var}, uniform's {want}");
    // The same seed: the same noise, record by record; another seed: other noise.
    let b = noisy_stream(7);
    let c = noisy_stream(8);
    let same = a
        .iter()
        .filter(|(k, v)| b.get(k).is_some_and(|w| w.1 == v.1))
        .count();
    let common = a.keys().filter(|k| b.contains_key(k)).count();
    assert!(common >= 580 && same == common, "{same} of {common} alike");
    let alike = a
        .iter()
        .filter(|(k, v)| c.get(k).is_some_and(|w| w.1 == v.1))
        .count();
    assert!(alike < 5, "{alike} records alike under another seed");
}

#[test]
fn within_an_arm_period_the_records_follow_the_force_at_their_instants() {
    // A period of 200 ms over which the force rises from 0 to 16 N (no noise): a record at
    // 30 % of it reads 4.8 N, not the period's 16 N.
    let (feed, reader) = WrenchFeed::new(&NetftParams::default(), [0.0; 6]);
    let emu = RdtEmulator::start(UdpSocket::bind("127.0.0.1:0").unwrap(), reader, setup(1, 0.0)).unwrap();
    let mut ramp = TraceRecorder::start(0.0);
    for i in 1..=40 {
        let u = f64::from(i) / 40.0;
        ramp.push(u, 16.0 * u);
    }
    let period_s = 0.2;
    let s = UdpSocket::bind("127.0.0.1:0").unwrap();
    s.set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    client::send(&s, emu.addr(), RdtCommand::Start, 0).unwrap();
    let mut buf = [0u8; 64];
    s.recv_from(&mut buf).unwrap();
    let t0 = Instant::now();
    feed.publish_period(&pressing(ramp.finish(16.0)), period_s, 0.0);
    let mut seen = Vec::new();
    while t0.elapsed() < Duration::from_millis(300) {
        if let Ok((len, _)) = s.recv_from(&mut buf) {
            let r = Record::decode(&buf[..len]).unwrap();
            seen.push((t0.elapsed().as_secs_f64(), f64::from(r.counts[2]) / CPF + 2.0));
        }
    }
    client::send(&s, emu.addr(), RdtCommand::Stop, 0).unwrap();
    // A record that left before the publish reads the start's 0 N (the first one's hold).
    let during: Vec<(f64, f64)> = seen.iter().copied().filter(|(t, _)| *t < period_s).collect();
    assert!(during.len() > 150, "{} records in the period", during.len());
    assert!(
        during.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-6),
        "the force went back"
    );
    // Each record's force is the ramp's at its instant: made before it arrived, and not
    // long before (a 20 ms slack for this host's scheduling).
    let ramp_at = |t: f64| 16.0 * (t / period_s).clamp(0.0, 1.0);
    let off = during
        .iter()
        .filter(|(t, f)| *f > ramp_at(*t) + 1e-3 || *f < ramp_at(*t - 0.02) - 1e-3)
        .count();
    assert!(
        off * 20 <= during.len(),
        "{off} of {} records off the ramp: {during:?}",
        during.len()
    );
    let distinct = {
        let mut v: Vec<i64> = during.iter().map(|(_, f)| (f * 1e3) as i64).collect();
        v.dedup();
        v.len()
    };
    assert!(distinct > 100, "{distinct} distinct forces over the period");
    // After the period the arm is still: its end holds.
    let late: Vec<f64> = seen
        .iter()
        .filter(|(t, _)| *t > period_s + 0.02)
        .map(|p| p.1)
        .collect();
    assert!(
        !late.is_empty() && late.iter().all(|f| (f - 16.0).abs() < 1e-5),
        "{late:?}"
    );
}
