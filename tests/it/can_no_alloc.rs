//! The CAN backend runs on the 200 Hz thread: after `connect`, a period (SYNC, TPDOs,
//! watchdogs, FK and wrench, IK, RPDOs, the frame log) must not allocate, over the
//! in-process bus and over socketcand on loopback. Counted per thread, so the emulator's
//! own thread does not count.

use crate::common_alloc;

use common_alloc::allocations;

use std::net::TcpListener;
use std::path::Path;

use saac_console::backend::Backend;
use saac_console::can::emulator;
use saac_console::can::transport::socketcand::Socketcand;
use saac_console::can::transport::Transport;
use saac_console::cell::open_can::CanCell;
use saac_console::cycle::Mode;
use saac_console::device::LinkStatus;
use saac_console::pacer::Pace;
use saac_console::profile::{self, Profile};

fn emulated(transport: &str) -> Profile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "transport = \"socketcand\"",
        &format!("transport = \"{transport}\""),
    );
    profile::parse(&text, &path).unwrap()
}

/// 400 periods after a warm-up (which enables the drives, as Start does): read, the
/// watchdogs, write (with one refused IK), frames.
fn periods<T: Transport>(b: &mut CanCell<T>, x0: f64) -> u64 {
    b.mode(Mode::Run, false);
    let mut frames = 0u64;
    let mut period = |b: &mut CanCell<T>, x: f64| {
        let _ = b.read();
        let _ = b.take_faults();
        let _ = b.write(x);
        let _ = b.take_faults();
        b.take_frames(&mut |_| frames += 1);
    };
    for _ in 0..20 {
        period(b, x0);
    }
    assert_eq!(b.link(), Some(LinkStatus::ServoOn), "enabled");
    let (n, ()) = allocations(|| {
        for i in 0..400 {
            // Down 1 µm a period, and once an unreachable command.
            let x = if i == 200 { 5.0 } else { x0 - 1e-6 * f64::from(i) };
            period(b, x);
        }
    });
    assert!(frames > 400 * 16, "frames were logged ({frames})");
    n
}

#[test]
fn a_period_over_the_in_process_bus_does_not_allocate() {
    let p = emulated("inproc");
    let mut b = saac_console::cell::open_can::connect(emulator::spawn_inproc(&p).unwrap(), &p, true).unwrap();
    assert_eq!(periods(&mut b, p.start.x_m), 0);
}

/// Strict drives stepped up one command a SYNC, joint 2's never (its power is off): the
/// steps, the timeout, its event and the hold do not allocate either.
#[test]
fn stepping_the_drives_up_and_a_drive_that_times_out_do_not_allocate() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"")
        .replace("strict_drives = false", "strict_drives = true")
        + "\n[[emulator.fault]]\nkind = \"drive_off\"\nnode = 2\nat = 0.0\nduration = 10.0\n";
    let p = profile::parse(&text, &path).unwrap();
    let mut b = saac_console::cell::open_can::connect(emulator::spawn_inproc(&p).unwrap(), &p, true).unwrap();
    let mut events = 0;
    let (n, ()) = allocations(|| {
        b.mode(Mode::Run, false);
        for _ in 0..130 {
            let _ = b.read();
            let faulted = !b.take_faults().is_empty();
            let _ = b.write(p.start.x_m);
            let _ = b.take_faults();
            while b.take_emcy().is_some() {
                events += 1;
            }
            if faulted {
                b.mode(Mode::Hold, true);
            }
        }
    });
    assert_eq!(events, 1, "the timeout's one event");
    assert_eq!(n, 0);
}

#[test]
fn a_period_over_socketcand_does_not_allocate() {
    let p = emulated("socketcand");
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let cell_profile = p.clone();
    let server = std::thread::spawn(move || emulator::run_server(&listener, &cell_profile, true, &|| false));
    let bus = Socketcand::connect(&addr, "can0", std::time::Duration::from_secs(5)).unwrap();
    let mut b = saac_console::cell::open_can::connect(bus, &p, true).unwrap();
    assert_eq!(periods(&mut b, p.start.x_m), 0);
    drop(b);
    server.join().unwrap().unwrap();
}

#[test]
fn a_period_on_the_aubo_joint_registers_does_not_allocate() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-joints-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"")
        .replace("address = \"127.0.0.1:49152\"", "address = \"127.0.0.1:0\"");
    let p = profile::parse(&text, &path).unwrap();
    let mut b = saac_console::cell::open_can::cell(&p, Pace::Fast).unwrap();
    assert_eq!(periods(&mut b, p.start.x_m), 0);
}

#[test]
fn the_counter_sees_an_allocation() {
    let (n, v) = allocations(|| vec![1u8; 16]);
    assert!(n >= 1 && v.len() == 16);
}
