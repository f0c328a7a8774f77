//! `saac emulate`: the AUBO-i5 cell (six joints and the F/T sensor) on a socketcand
//! server or an in-process bus, driven by the built-in simulator, with the simulator's
//! feedback faults and bus faults of its own (`[[emulator.fault]]`). Tests and new users
//! run against it instead of a robot.

pub mod bus_faults;
pub mod cell;

use std::net::TcpListener;
use std::time::{Duration, Instant};

pub use cell::{Cell, Outgoing, Snapshot};

use super::transport::inproc::{self, InprocEnd};
use super::transport::socketcand::{AcceptError, Server};
use super::transport::{BusEvent, Transport, TransportError};
use crate::can_frame::CanFrame;
use crate::netft::feed::WrenchFeed;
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
            // Idle for a poll: what was queued is taken, so the watchdogs may judge.
            Ok(None) => cell.idle(start.elapsed().as_secs_f64(), &mut out),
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
    spawn_inproc_with(p, None)
}

/// The same, feeding an RDT sensor off the bus with the cell's wrench.
pub fn spawn_inproc_with(p: &Profile, rdt: Option<WrenchFeed>) -> Result<InprocEnd, String> {
    let mut cell = with_rdt(Cell::new(p)?, &rdt);
    let (console, mut emulator) = inproc::pair();
    std::thread::Builder::new()
        .name("saac-emulator".into())
        .spawn(move || {
            let _ = serve(&mut emulator, &mut cell, &|| false);
        })
        .map_err(|e| format!("cannot start the emulator thread: {e}"))?;
    Ok(console)
}

/// How long the server's thread waits for a client before it looks at `stop` again.
const ACCEPT_POLL: Duration = Duration::from_millis(200);

/// Serve socketcand clients on `listener`, one at a time, each with a fresh cell. A client
/// that fails the handshake or whose connection fails is reported on stderr and the next
/// one served. With `once`, return after the first client with what the cell last sent.
/// The sockets live on tokio tasks (`socketcand::Server`); the cell runs on this thread.
pub fn run_server(
    listener: &TcpListener,
    p: &Profile,
    once: bool,
    stop: &dyn Fn() -> bool,
) -> Result<Option<Snapshot>, String> {
    run_server_with(listener, p, once, stop, None)
}

fn with_rdt(cell: Cell, rdt: &Option<WrenchFeed>) -> Cell {
    match rdt {
        Some(feed) => cell.with_rdt(feed.clone()),
        None => cell,
    }
}

/// The same, each client's cell feeding an RDT sensor off the bus with its wrench.
pub fn run_server_with(
    listener: &TcpListener,
    p: &Profile,
    once: bool,
    stop: &dyn Fn() -> bool,
    rdt: Option<WrenchFeed>,
) -> Result<Option<Snapshot>, String> {
    let server = Server::start(listener).map_err(|e| format!("cannot serve socketcand: {e}"))?;
    loop {
        if stop() {
            return Ok(None);
        }
        let mut conn = match server.next(ACCEPT_POLL) {
            Ok(Some(c)) => c,
            Ok(None) => continue,
            Err(AcceptError::Refused(e)) => {
                eprintln!("saac emulate: a client was refused: {e}");
                if once {
                    return Err(format!("the client was refused: {e}"));
                }
                continue;
            }
            Err(e @ AcceptError::Down) => return Err(e.to_string()),
        };
        let mut cell = with_rdt(Cell::new(p)?, &rdt);
        if let Err(e) = serve(&mut conn, &mut cell, stop) {
            eprintln!("saac emulate: the client's connection failed: {e}");
        }
        if once {
            return Ok(Some(cell.snapshot));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::can::transport::socketcand::Socketcand;
    use std::io::{Read, Write};

    #[test]
    fn a_bad_client_does_not_stop_the_server() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
        let p = crate::profile::load(&path).unwrap().0;
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = done.clone();
        let server = std::thread::spawn(move || {
            run_server(&listener, &p, false, &|| {
                flag.load(std::sync::atomic::Ordering::Relaxed)
            })
        });
        // A client that says the wrong thing, then one that does it right.
        let mut bad = std::net::TcpStream::connect(addr).unwrap();
        let mut hi = [0u8; 6];
        bad.read_exact(&mut hi).unwrap();
        bad.write_all(b"< rawmode >").unwrap();
        drop(bad);
        let good = Socketcand::connect(&addr.to_string(), "can0", Duration::from_secs(5));
        assert!(good.is_ok(), "{:?}", good.err());
        drop(good);
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        assert!(server.join().unwrap().is_ok());
    }
}
