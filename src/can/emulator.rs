//! `saac emulate`: the AUBO-i5 cell (six joints and the F/T sensor) on a socketcand
//! server or an in-process bus, driven by the built-in simulator, with the simulator's
//! feedback faults and bus faults of its own (`[[emulator.fault]]`). Tests and new users
//! run against it instead of a robot.

pub mod bus_faults;
pub mod cell;

use std::net::TcpListener;
use std::time::{Duration, Instant};

pub use cell::{Cell, Outgoing, Snapshot};

use super::frame::CanFrame;
use super::transport::inproc::{self, InprocEnd};
use super::transport::socketcand::Socketcand;
use super::transport::{BusEvent, Transport, TransportError};
use crate::profile::Profile;

/// Longest wait for a frame, so heartbeats and late frames go out on time.
const POLL: Duration = Duration::from_millis(2);

fn send_due<T: Transport>(
    bus: &mut T,
    out: &mut Vec<Outgoing>,
    delayed: &mut Vec<(Instant, CanFrame)>,
    now: Instant,
) -> Result<(), TransportError> {
    for o in out.drain(..) {
        if o.delay_s > 0.0 {
            delayed.push((now + Duration::from_secs_f64(o.delay_s), o.frame));
        } else {
            bus.send(&o.frame)?;
        }
    }
    // In order of due time, each frame once.
    delayed.sort_by_key(|(t, _)| *t);
    while delayed.first().is_some_and(|(t, _)| *t <= now) {
        let (_, f) = delayed.remove(0);
        bus.send(&f)?;
    }
    Ok(())
}

/// Play `cell` on `bus` until the other side goes away or `stop()` says so.
pub fn serve<T: Transport>(
    bus: &mut T,
    cell: &mut Cell,
    stop: &dyn Fn() -> bool,
) -> Result<(), TransportError> {
    let start = Instant::now();
    let mut out = Vec::with_capacity(64);
    let mut delayed = Vec::new();
    let result = loop {
        if stop() {
            break Ok(());
        }
        let now = Instant::now();
        cell.tick(now.duration_since(start).as_secs_f64(), &mut out);
        if let Err(e) = send_due(bus, &mut out, &mut delayed, now) {
            break Err(e);
        }
        let mut deadline = now + POLL;
        if let Some((t, _)) = delayed.first() {
            deadline = deadline.min(*t);
        }
        match bus.recv(deadline) {
            Ok(Some(BusEvent::Frame(f))) => cell.on_frame(&f, start.elapsed().as_secs_f64(), &mut out),
            Ok(_) => {}
            Err(e) => break Err(e),
        }
        if let Err(e) = send_due(bus, &mut out, &mut delayed, Instant::now()) {
            break Err(e);
        }
    };
    match result {
        // The console hung up: the end of a session, not a failure.
        Err(TransportError::Closed) => Ok(()),
        r => r,
    }
}

/// An emulated cell on its own thread behind an in-process bus; the returned end is the
/// console's. The thread ends when that end is dropped.
pub fn spawn_inproc(p: &Profile) -> Result<InprocEnd, String> {
    let mut cell = Cell::new(p)?;
    let (console, mut emulator) = inproc::pair();
    std::thread::Builder::new()
        .name("saac-emulator".into())
        .spawn(move || {
            let _ = serve(&mut emulator, &mut cell, &|| false);
        })
        .map_err(|e| format!("cannot start the emulator thread: {e}"))?;
    Ok(console)
}

/// Serve socketcand clients on `listener`, one at a time, each with a fresh cell. With
/// `once`, return after the first client with what the cell last sent.
pub fn run_server(
    listener: &TcpListener,
    p: &Profile,
    once: bool,
    stop: &dyn Fn() -> bool,
) -> Result<Option<Snapshot>, String> {
    loop {
        if stop() {
            return Ok(None);
        }
        let Some(mut conn) = Socketcand::accept(listener, Instant::now() + Duration::from_millis(200))?
        else {
            continue;
        };
        let mut cell = Cell::new(p)?;
        serve(&mut conn, &mut cell, stop).map_err(|e| format!("emulator: {e}"))?;
        if once {
            return Ok(Some(cell.snapshot));
        }
    }
}
