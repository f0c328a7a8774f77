//! A polishing task on every arm's joint cell, period by period as the engine runs it (the
//! task, the drives told of the mode, the read, the core, the IK and the write, the
//! faults, the frames): after the cell is connected and the task prepared, the control
//! thread allocates nothing, on the CiA 402 joints, the saac mapping, AUBO's joint
//! registers with an RDT sensor (all in process), and the emulated ARCS cabinet.

use crate::common_alloc;

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use common_alloc::allocations;
use saac_console::arcs::emulator::{CellSetup, Emulator};
use saac_console::backend::Backend;
use saac_console::control::{ControlCore, CoreCommand};
use saac_console::cycle::{Mode, TaskState};
use saac_console::pacer::Pace;
use saac_console::profile::{self, Profile};

fn profiles() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
}

/// A shipped cell profile, its CAN bus in process, with `edits`.
fn cell_profile(name: &str, edits: &[(&str, &str)]) -> Profile {
    let path = profiles().join(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        text = text.replace(from, to);
    }
    profile::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// `line-soft-patch` on `b`: allocations over the whole task, and the states it went through.
fn a_task(b: &mut dyn Backend, p: &Profile, realtime: bool) -> (u64, [bool; 11]) {
    let mut p = p.clone();
    let task = saac_console::task::load(&profiles().join("tasks/line-soft-patch.toml")).unwrap();
    let mut runner = saac_console::run_setup::prepare_task(&mut p, &task).unwrap();
    // Started, as the operator's `s` (or a headless run) starts it: the transit goes first.
    let mut core = ControlCore::new(&p.core_params(), Mode::Run);
    let period_s = p.control.period_s;
    let mut states = [false; 11];
    let mut last_mode = None;
    let mut fb = b.read().ok().flatten().expect("a first reading");
    let period_ns = (period_s * 1e9) as u64;
    let t0_ns = saac_console::pacer::monotonic_ns();
    let (n, ()) = allocations(|| {
        for k in 0..12_000u64 {
            if realtime {
                // A sensor streaming in wall time: the periods at its pace, as the engine
                // runs them (a fast loop outruns the stream on a loaded host).
                saac_console::pacer::sleep_until_ns(t0_ns + k * period_ns);
            }
            runner.set_arm_following(b.following());
            let out = runner.step(&mut core, period_s);
            states[out.state as usize] = true;
            let _ = b.set_lateral(out.lateral_m);
            let faulted = !core.faults().is_empty();
            let mode = match core.mode() {
                Mode::Idle if runner.moves_the_arm() => Mode::Run,
                m => m,
            };
            if last_mode != Some((mode, faulted)) {
                last_mode = Some((mode, faulted));
                b.mode(mode, faulted);
            }
            if let Ok(Some(f)) = b.read() {
                fb = f;
            }
            let c = core.step(k as f64 * period_s, fb);
            let _ = b.write(c.x_c_m);
            let f = b.take_faults();
            if !f.is_empty() {
                core.raise(f);
                let _ = core.command(CoreCommand::Hold);
            }
            b.take_frames(&mut |_| ());
            while b.take_emcy().is_some() {}
            if runner.is_over(&core) {
                break;
            }
        }
    });
    (n, states)
}

fn assert_no_allocation(arm: &str, b: &mut dyn Backend, p: &Profile) {
    assert_no_allocation_at(arm, b, p, false);
}

fn assert_no_allocation_at(arm: &str, b: &mut dyn Backend, p: &Profile, realtime: bool) {
    let (n, states) = a_task(b, p, realtime);
    // The whole task: the transit, the path, the lift-off and the way home (drives
    // enabled for them), and done.
    for s in [
        TaskState::Transit,
        TaskState::Running,
        TaskState::Lift,
        TaskState::Return,
        TaskState::Done,
    ] {
        assert!(states[s as usize], "{arm}: the task never reached {s:?}");
    }
    assert_eq!(n, 0, "{arm}: {n} allocations in a task");
}

const INPROC: (&str, &str) = ("transport = \"socketcand\"", "transport = \"inproc\"");

#[test]
fn a_task_on_cia402_joints_does_not_allocate() {
    let p = cell_profile("aubo-i5-emulated.toml", &[INPROC]);
    let bus = saac_console::can::emulator::spawn_inproc(&p).unwrap();
    let mut b = saac_console::cell::open_can::connect(bus, &p, true).unwrap();
    assert_no_allocation("CiA 402", &mut b, &p);
}

#[test]
fn a_task_on_the_saac_mapping_does_not_allocate() {
    let p = cell_profile(
        "aubo-i5-emulated.toml",
        &[INPROC, ("protocol = \"cia402\" ", "protocol = \"saac\" ")],
    );
    let bus = saac_console::can::emulator::spawn_inproc(&p).unwrap();
    let mut b = saac_console::cell::open_can::connect(bus, &p, true).unwrap();
    assert_no_allocation("saac", &mut b, &p);
}

#[test]
fn a_task_on_aubos_joint_registers_with_rdt_does_not_allocate() {
    let p = cell_profile(
        "aubo-i5-joints-emulated.toml",
        &[
            INPROC,
            ("address = \"127.0.0.1:49152\"", "address = \"127.0.0.1:0\""),
        ],
    );
    // Its RDT sensor streams in wall time: a real-time cell.
    let _slot = crate::realtime::slot();
    let mut b = saac_console::cell::open_can::cell(&p, Pace::Fast).unwrap();
    assert_no_allocation_at("AUBO joints + RDT", &mut b, &p, true);
}

#[test]
fn a_task_on_the_arcs_cabinet_does_not_allocate() {
    let mut p = cell_profile("aubo-i5-arcs-emulated.toml", &[]);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let arcs = p.arcs.clone().unwrap();
    let emu = Emulator::start(
        listener,
        CellSetup::new(&p, &arcs, &p.arm),
        true,
        Arc::new(AtomicBool::new(false)),
    )
    .unwrap();
    p.arcs.as_mut().unwrap().address = emu.local_addr().to_string();
    let mut b = saac_console::cell::open::open(&p, Pace::Fast).unwrap();
    assert_no_allocation("ARCS", b.as_mut(), &p);
}

/// A receive that must wait for its frame, on a thread that never waited before (the
/// control thread's first wait in a task, under load): std's blocking receive registers a
/// waiter, whose first registration allocates; the in-process bus must not.
#[test]
fn a_first_waiting_receive_on_the_in_process_bus_does_not_allocate() {
    use saac_console::can::transport::{inproc, Transport};
    use std::time::{Duration, Instant};
    let (mut console, mut emulator) = inproc::pair();
    let frame = saac_console::can_frame::CanFrame::new(0x181, &[1, 2]).unwrap();
    let sender = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(30));
        emulator.send(&frame).unwrap();
        emulator
    });
    let waiter = std::thread::spawn(move || {
        allocations(|| {
            let soon = Instant::now() + Duration::from_millis(2);
            let none = console.recv(soon).unwrap();
            let later = Instant::now() + Duration::from_secs(5);
            (none, console.recv(later).unwrap())
        })
    });
    let (n, (none, got)) = waiter.join().unwrap();
    let _emulator = sender.join().unwrap();
    assert!(none.is_none());
    assert!(got.is_some(), "the frame came");
    assert_eq!(n, 0, "{n} allocations in a waiting receive");
}
