//! The CAN backend alone against the emulator on an in-process bus: what `connect`
//! refuses, an IK refusal, a bus-off, a cell that goes away. Each one a clear error or a
//! typed fault, never a panic, never a jump of the joints.

use std::path::Path;
use std::time::{Duration, Instant};

use saac_console::backend::Backend;
use saac_console::can::emulator::{self, Cell};
use saac_console::can::transport::inproc::{self, InprocEnd};
use saac_console::can::transport::{error_class, BusEvent, Transport, TransportError};
use saac_console::can_frame::CanFrame;
use saac_console::cell::open_can::CanCell;
use saac_console::cycle::{Faults, Mode};
use saac_console::device::LinkStatus;
use saac_console::profile::{self, Profile};

fn emulated(extra: &str) -> Profile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"")
        + "\n"
        + extra;
    profile::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// Connected and started: the CiA 402 drives enable on Run, as at the operator's Start.
fn connect(p: &Profile) -> Result<CanCell<InprocEnd>, String> {
    started(
        saac_console::cell::open_can::connect(emulator::spawn_inproc(p)?, p, true)?,
        p,
    )
}

/// The project's own mapping: no enabling.
fn connect_saac(p: &Profile) -> Result<CanCell<InprocEnd>, String> {
    saac_console::cell::open_can::connect(emulator::spawn_inproc(p)?, p, true)
}

/// Periods of SYNC that enabling takes: the first sample is read at connect, then
/// shutdown and enable operation each act at a SYNC, and the third shows it enabled.
const ENABLING_SYNCS: u64 = 3;

/// Run and held at the start pose until every drive is enabled.
fn started<T: Transport>(mut b: CanCell<T>, p: &Profile) -> Result<CanCell<T>, String> {
    b.mode(Mode::Run, false);
    b.read().map_err(|e| e.to_string())?;
    for _ in 0..ENABLING_SYNCS {
        b.write(p.start.x_m).map_err(|e| e.to_string())?;
        b.read().map_err(|e| e.to_string())?;
    }
    assert_eq!(b.link(), Some(LinkStatus::ServoOn), "enabled");
    Ok(b)
}

#[test]
fn the_first_sample_is_the_start_pose() {
    let p = emulated("");
    let mut b = connect(&p).unwrap();
    let fb = b.read().unwrap().expect("fresh");
    assert!((fb.x_m - p.start.x_m).abs() < 1e-6, "x = {}", fb.x_m);
    // Free space: the tool's weight (7.85 N) is compensated and the sensor has no bias,
    // so what is left is its noise (sim.sensor.noise_n = 0.05 N) and a count (1e-4 N).
    assert!(fb.f_n.abs() <= 0.05 + 1e-4, "f = {}", fb.f_n);
    assert!(b.take_faults().is_empty());
}

#[test]
fn a_refused_ik_keeps_the_last_targets() {
    let p = emulated("");
    let mut b = connect(&p).unwrap();
    b.read().unwrap();
    b.write(0.0).unwrap();
    let before = b.read().unwrap().unwrap();
    // 5 m up: out of reach. The joints get their last targets again.
    b.write(5.0).unwrap();
    assert_eq!(b.take_faults(), Faults::KINEMATICS);
    let after = b.read().unwrap().unwrap();
    assert!(
        (after.x_m - before.x_m).abs() < 1e-9,
        "moved {} m",
        after.x_m - before.x_m
    );
    // A step bigger than a joint can make in a period is refused the same way.
    b.write(0.05).unwrap();
    assert_eq!(b.take_faults(), Faults::KINEMATICS);
}

#[test]
fn an_arm_away_from_the_start_pose_is_refused() {
    // The emulated arm starts 2 cm higher than the console expects.
    let console = emulated("");
    let mut cell_profile = console.clone();
    cell_profile.start.x_m += 0.02;
    let bus = emulator::spawn_inproc(&cell_profile).unwrap();
    let e = saac_console::cell::open_can::connect(bus, &console, true)
        .err()
        .expect("refused");
    assert!(e.starts_with("the arm is not at the start pose: joint "), "{e}");
}

#[test]
fn a_node_that_never_comes_up_is_named() {
    let p = emulated("[[emulator.fault]]\nkind = \"silent\"\nnode = 16\nat = 0.0\nduration = 100.0\n");
    let t0 = Instant::now();
    let e = connect(&p).err().expect("refused");
    // CiA 402: its boot-up after the NMT reset (the project's mapping: its heartbeat).
    assert_eq!(
        e,
        "CAN: no boot-up within 2 s of NMT reset communication from node 16 (the F/T sensor)"
    );
    assert!(t0.elapsed() < Duration::from_secs(4));
    let mut q = emulated("[[emulator.fault]]\nkind = \"silent\"\nnode = 16\nat = 0.0\nduration = 100.0\n");
    q.can.as_mut().unwrap().protocol = saac_console::profile::can::JointProtocol::Saac;
    q.can.as_mut().unwrap().sync_counter = Some(true);
    let e = connect_saac(&q).err().expect("refused");
    assert!(
        e.contains("no operational heartbeat within 2 s from node 16 (the F/T sensor)"),
        "{e}"
    );
}

/// The emulator's end, with a bus-off error frame after the `at`-th SYNC.
struct BusOffAfter {
    inner: InprocEnd,
    syncs: u32,
    at: u32,
}

impl Transport for BusOffAfter {
    fn name(&self) -> &'static str {
        "bus-off"
    }
    fn send(&mut self, f: &CanFrame) -> Result<(), TransportError> {
        self.inner.send(f)
    }
    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        let e = self.inner.recv(deadline)?;
        if let Some(BusEvent::Frame(f)) = e {
            if f.id() == 0x080 {
                self.syncs += 1;
                if self.syncs == self.at {
                    self.inner.send_event(BusEvent::Error {
                        class: error_class::BUS_OFF,
                    })?;
                }
            }
        }
        Ok(e)
    }
}

#[test]
fn bus_off_is_a_bus_fault() {
    let p = emulated("");
    let (console, cell_end) = inproc::pair();
    let mut cell = Cell::new(&p).unwrap();
    let mut end = BusOffAfter {
        inner: cell_end,
        syncs: 0,
        at: 3,
    };
    std::thread::spawn(move || emulator::serve(&mut end, &mut cell, &|| false));
    let mut b = saac_console::cell::open_can::connect(console, &p, true).unwrap();
    let mut seen = Faults::NONE;
    for _ in 0..5 {
        b.read().unwrap();
        seen.insert(b.take_faults());
        b.write(p.start.x_m).unwrap();
    }
    assert_eq!(seen, Faults::BUS);
}

#[test]
fn a_cell_that_goes_away_is_a_bus_fault_at_once() {
    let p = emulated("");
    let (console, cell_end) = inproc::pair();
    let mut cell = Cell::new(&p).unwrap();
    let mut end = cell_end;
    // Serve until connect is done and two periods ran, then hang up.
    let server = std::thread::spawn(move || {
        let t0 = Instant::now();
        emulator::serve(&mut end, &mut cell, &|| t0.elapsed() > Duration::from_millis(300))
    });
    let mut b = saac_console::cell::open_can::connect(console, &p, true).unwrap();
    b.read().unwrap();
    server.join().unwrap().unwrap();
    let t0 = Instant::now();
    // No feedback from a dead link, and the bus fault (which holds) every period.
    for _ in 0..3 {
        assert_eq!(b.read(), Ok(None));
        assert!(b.take_faults().contains(Faults::BUS));
        b.write(0.0).unwrap();
    }
    assert_eq!(b.link(), Some(LinkStatus::Lost));
    // Far below the 2 s a read could wait in lockstep: the dead link fails at once.
    assert!(t0.elapsed() < Duration::from_secs(1), "no hang");
}

#[test]
fn a_remapped_bus_works_end_to_end() {
    // Other node ids, other COB-id bases, big-endian PDOs: the console and the cell read
    // the same [can] table, so they agree.
    let p = emulated("");
    let mut p2 = p.clone();
    let c = p2.can.as_mut().unwrap();
    c.joint_nodes = [11, 12, 13, 14, 15, 16];
    c.ft_node = 40;
    c.rpdo_base = 0x300;
    c.tpdo_base = 0x280;
    c.ft_tpdo_bases = [0x480, 0x500, 0x580];
    c.byte_order = saac_console::profile::can::ByteOrder::Big;
    let mut b = connect(&p2).unwrap();
    let fb = b.read().unwrap().unwrap();
    assert!((fb.x_m - p2.start.x_m).abs() < 1e-6);
    b.write(p2.start.x_m - 1e-4).unwrap();
    let fb = b.read().unwrap().unwrap();
    assert!(b.take_faults().is_empty());
    assert!(fb.x_m.is_finite() && fb.f_n.is_finite());
}

/// The console's end, keeping a copy of every frame it sends.
struct Recording {
    inner: InprocEnd,
    sent: std::sync::Arc<std::sync::Mutex<Vec<CanFrame>>>,
}

impl Transport for Recording {
    fn name(&self) -> &'static str {
        "recording"
    }
    fn send(&mut self, f: &CanFrame) -> Result<(), TransportError> {
        self.sent.lock().unwrap().push(*f);
        self.inner.send(f)
    }
    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        self.inner.recv(deadline)
    }
}

#[test]
fn shutdown_and_drop_stop_the_nodes_once() {
    let p = emulated("");
    let sent = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let nmt_stop = CanFrame::new(0x000, &[0x02, 0x00]).unwrap();
    let count = |s: &[CanFrame]| s.iter().filter(|f| **f == nmt_stop).count();
    {
        let bus = Recording {
            inner: emulator::spawn_inproc(&p).unwrap(),
            sent: sent.clone(),
        };
        let mut b = saac_console::cell::open_can::connect(bus, &p, true).unwrap();
        b.read().unwrap();
        b.shutdown();
        assert_eq!(count(&sent.lock().unwrap()), 1);
        b.shutdown();
    }
    assert_eq!(
        count(&sent.lock().unwrap()),
        1,
        "shutdown, then drop: one NMT stop"
    );
    // A backend dropped without shutdown (a control thread that panicked) stops them too.
    {
        let bus = Recording {
            inner: emulator::spawn_inproc(&p).unwrap(),
            sent: sent.clone(),
        };
        let _b = saac_console::cell::open_can::connect(bus, &p, true).unwrap();
    }
    assert_eq!(count(&sent.lock().unwrap()), 2);
}

/// The emulator's end, rewriting joint 4's position in its TPDOs from the `at`-th SYNC on.
struct RewriteJoint4 {
    inner: InprocEnd,
    syncs: u32,
    at: u32,
    position_rad: f64,
}

impl Transport for RewriteJoint4 {
    fn name(&self) -> &'static str {
        "rewrite"
    }
    fn send(&mut self, f: &CanFrame) -> Result<(), TransportError> {
        if f.id() == 0x184 && self.syncs >= self.at {
            // 1e-7 rad per count, TPDO1's little-endian i32 after the statusword (bytes 2-5).
            let counts = (self.position_rad / 1e-7).round() as i32;
            let mut d = f.data().to_vec();
            d[2..6].copy_from_slice(&counts.to_le_bytes());
            return self.inner.send(&CanFrame::new(f.id(), &d).unwrap());
        }
        self.inner.send(f)
    }
    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        let e = self.inner.recv(deadline)?;
        if let Some(BusEvent::Frame(f)) = e {
            if f.id() == 0x080 {
                self.syncs += 1;
            }
        }
        Ok(e)
    }
}

/// x_m from period 0 on, with joint 4 reading `position_rad` from the 3rd SYNC.
fn x_with_joint4(position_rad: f64) -> Vec<f64> {
    let p = emulated("");
    let (console, cell_end) = inproc::pair();
    let mut cell = Cell::new(&p).unwrap();
    let mut end = RewriteJoint4 {
        inner: cell_end,
        syncs: 0,
        // The probe SYNC and the enabling ones come first.
        at: 4 + ENABLING_SYNCS as u32,
        position_rad,
    };
    std::thread::spawn(move || emulator::serve(&mut end, &mut cell, &|| false));
    let mut b = started(
        saac_console::cell::open_can::connect(console, &p, true).unwrap(),
        &p,
    )
    .unwrap();
    (0..4)
        .map(|_| {
            let fb = b.read().unwrap().unwrap();
            b.write(p.start.x_m).unwrap();
            fb.x_m
        })
        .collect()
}

#[test]
fn an_out_of_range_or_jumping_joint_reaches_the_core_as_nan() {
    // Beyond ±175°: out of range. The core turns NaN into bad_position and holds.
    let x = x_with_joint4(3.2);
    assert!(x[0].is_finite() && x[1].is_finite(), "{x:?}");
    assert!(x[2].is_nan() && x[3].is_nan(), "{x:?}");
    // In range but 0.2 rad away from the last reading: 40 rad/s, faster than 3 rad/s.
    let start_q4 = -1.8455;
    let x = x_with_joint4(start_q4 + 0.2);
    assert!(x[1].is_finite() && x[2].is_nan(), "{x:?}");
}

#[test]
fn the_tare_at_start_removes_the_sensor_bias() {
    // A sensor that reads 0.7 N too much along the tool axis, no noise.
    let mut p = emulated("");
    p.sim.sensor.bias_n = 0.7;
    p.sim.sensor.noise_n = 0.0;
    let mut raw = connect(&p).unwrap();
    let f_raw = raw.read().unwrap().unwrap().f_n;
    assert!((f_raw - 0.7).abs() < 1e-3, "without tare: {f_raw}");
    p.can.as_mut().unwrap().tare_periods = 10;
    let mut tared = connect(&p).unwrap();
    let f = tared.read().unwrap().unwrap().f_n;
    assert!(f.abs() < 1e-3, "after the tare: {f}");
}

#[test]
fn climbing_into_the_stretched_arm_is_refused_before_the_singularity() {
    // Straight up from the start, 0.5 mm a period: the arm stretches (elbow q3 → 0 near
    // x = 0.16 m, where the Jacobian degenerates), the IK refuses before (its smallest
    // singular value or the joint speed), and the joints then keep their targets.
    let p = emulated("");
    let mut b = connect(&p).unwrap();
    b.read().unwrap();
    let mut x = p.start.x_m;
    let mut accepted = None;
    for _ in 0..1000 {
        x += 0.0005;
        b.write(x).unwrap();
        let f = b.take_faults();
        if f.contains(Faults::KINEMATICS) {
            accepted = Some(x - 0.0005);
            break;
        }
        assert!(f.is_empty(), "at {x}: {f:?}");
        b.read().unwrap();
    }
    let accepted = accepted.expect("refused somewhere on the way up");
    let up = accepted - p.start.x_m;
    assert!(up > 0.12 && up < 0.16, "refused {up} m up");
    // Held: the servo settles on the last accepted targets and goes no further (it is
    // second order with ζ = 0.9: a few µm of overshoot).
    let mut fb = b.read().unwrap().unwrap();
    for _ in 0..100 {
        b.write(x).unwrap();
        assert_eq!(b.take_faults(), Faults::KINEMATICS);
        fb = b.read().unwrap().unwrap();
        assert!(fb.x_m <= accepted + 1e-5, "went on to {}", fb.x_m);
    }
    assert!(
        (fb.x_m - accepted).abs() < 1e-6,
        "settled at {} for {accepted}",
        fb.x_m
    );
}
