//! socketcand over TCP: the client the console uses to reach a bus through the cabinet,
//! and the server side `saac emulate` offers (the same one python-can's `socketcand`
//! interface talks to).
//!
//! The socket lives on a tokio task on an I/O thread (`conn`), never on the caller's
//! thread: the caller (the 200 Hz control thread, or the emulator's cell) pushes frames
//! into an rtrb ring and rings a doorbell, and pops the bus's events from another ring,
//! sleeping on a futex (`wake`) while that one is empty. So `send` never waits and `recv`
//! waits only until its deadline, whatever the peer does, and neither allocates.

mod conn;
mod wake;

use std::net::{SocketAddr, TcpListener, ToSocketAddrs};
use std::sync::atomic::{fence, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use rtrb::{Consumer, Producer, RingBuffer};

use self::conn::TaskEnd;
use self::wake::Wake;
use super::{BusEvent, Transport, TransportError};
use crate::can_frame::CanFrame;
use crate::io::doorbell::{self, Bell};
use crate::io::runtime::IoRuntime;

/// Frames queued for the socket, at most: 146 periods of the console's seven frames. A
/// peer that reads none of them for that long has failed.
pub const FRAME_RING: usize = 1024;
/// Bus events queued for the caller, at most; beyond that the I/O task stops reading and
/// TCP holds the rest back.
pub const EVENT_RING: usize = 1024;
/// How long dropping a connection waits for its task to write what was queued (the
/// console's last NMT stop) and close.
const LINGER: Duration = Duration::from_millis(500);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Client,
    Server,
}

/// To the socket.
#[derive(Debug, Clone, Copy)]
enum Outbound {
    Frame(CanFrame),
    /// An error frame of this class (server side: an emulated bus error).
    Error {
        class: u32,
    },
}

/// From the socket.
#[derive(Debug, Clone, Copy)]
enum Inbound {
    Event(BusEvent),
    /// The connection is over; nothing follows.
    End(TransportError),
}

/// One side of a socketcand connection in raw mode, seen from the thread that uses it.
pub struct Socketcand {
    /// `None` once hung up (in `drop`).
    frames: Option<Producer<Outbound>>,
    events: Consumer<Inbound>,
    bell: Bell,
    wake: Arc<Wake>,
    /// How the connection ended, once `recv` has seen it.
    ended: Option<TransportError>,
    /// Disconnected when the task is over.
    done: mpsc::Receiver<()>,
    /// A client's own runtime (a server's connections share the server's). Declared last:
    /// it is shut down after `drop` has given the task its time.
    rt: Option<IoRuntime>,
}

#[derive(Debug, thiserror::Error)]
pub enum ConnectError {
    #[error("cannot resolve {0}")]
    Resolve(String),
    // The I/O reasons are in the messages, not also `source()`s: printed as a chain
    // (`{:#}`) they would show twice.
    #[error("cannot start the socketcand I/O thread: {0}")]
    Runtime(std::io::Error),
    #[error("cannot connect to socketcand at {addr}: {cause}")]
    Connect { addr: String, cause: std::io::Error },
    #[error("socketcand at {addr}: {what}")]
    Handshake { addr: String, what: String },
}

impl Socketcand {
    /// Connect to `addr`, open `bus` and switch to raw mode, within `timeout` (to connect,
    /// and again for the handshake). The I/O thread may run on any CPU.
    pub fn connect(addr: &str, bus: &str, timeout: Duration) -> Result<Socketcand, ConnectError> {
        Socketcand::connect_with(addr, bus, timeout, None)
    }

    /// `connect`, with the I/O thread kept off `control_cpu` (the control thread's).
    pub fn connect_with(
        addr: &str,
        bus: &str,
        timeout: Duration,
        control_cpu: Option<usize>,
    ) -> Result<Socketcand, ConnectError> {
        let sock: SocketAddr = addr
            .to_socket_addrs()
            .ok()
            .and_then(|mut a| a.next())
            .ok_or_else(|| ConnectError::Resolve(addr.to_string()))?;
        let rt = IoRuntime::new("saac-can-io", 1, control_cpu).map_err(ConnectError::Runtime)?;
        let handle = rt.handle();
        let (mut conn, end) = {
            // The doorbell's listener registers with this runtime's reactor.
            let _in_runtime = handle.enter();
            Socketcand::pair().map_err(ConnectError::Runtime)?
        };
        let (ready_tx, ready_rx) = mpsc::sync_channel(1);
        handle.spawn(conn::client(
            sock,
            addr.to_string(),
            bus.to_string(),
            timeout,
            end,
            ready_tx,
        ));
        match ready_rx.recv() {
            Ok(Ok(())) => {
                conn.rt = Some(rt);
                Ok(conn)
            }
            Ok(Err(e)) => Err(e),
            Err(_) => Err(ConnectError::Handshake {
                addr: addr.to_string(),
                what: "the I/O task ended before the handshake".into(),
            }),
        }
    }

    /// Both ends of a new connection's rings. Inside a runtime (the doorbell registers).
    fn pair() -> std::io::Result<(Socketcand, TaskEnd)> {
        let (frames_tx, frames_rx) = RingBuffer::new(FRAME_RING);
        let (events_tx, events_rx) = RingBuffer::new(EVENT_RING);
        let (bell, listen) = doorbell::new()?;
        let listener = listen()?;
        let wake = Arc::new(Wake::default());
        let (done_tx, done_rx) = mpsc::sync_channel(1);
        let conn = Socketcand {
            frames: Some(frames_tx),
            events: events_rx,
            bell,
            wake: wake.clone(),
            ended: None,
            done: done_rx,
            rt: None,
        };
        let end = TaskEnd {
            events: events_tx,
            frames: frames_rx,
            bell: listener,
            wake,
            _done: done_tx,
        };
        Ok((conn, end))
    }

    fn push(&mut self, o: Outbound) -> Result<(), TransportError> {
        // Once a receive has said how the connection ended, so does a send: the I/O task
        // may not have let go of the ring yet (a race the unit test lost under load).
        if let Some(ended) = self.ended {
            return Err(ended);
        }
        let ended = TransportError::Closed;
        let Some(ring) = self.frames.as_mut() else {
            return Err(ended);
        };
        if ring.is_abandoned() {
            // The task is over: nothing would write this.
            return Err(ended);
        }
        ring.push(o)
            .map_err(|_| TransportError::Protocol("send ring full"))?;
        self.bell.ring();
        Ok(())
    }

    /// Send an error frame of `class` (server side: an emulated bus error).
    pub fn send_error(&mut self, class: u32) -> Result<(), TransportError> {
        self.push(Outbound::Error { class })
    }
}

impl Transport for Socketcand {
    fn name(&self) -> &'static str {
        "socketcand"
    }

    /// Queue the frame for the I/O task: never waits on the socket. A full ring (the peer
    /// has read nothing for many periods) is an error.
    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        self.push(Outbound::Frame(*frame))
    }

    /// The next event the I/O task has queued, waiting on the ring (not the socket) until
    /// `deadline`. After the last event of a connection that ended, how it ended
    /// (`Closed` for the peer hanging up), then the same again.
    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        if let Some(e) = self.ended {
            return Err(e);
        }
        loop {
            // Before looking, so that a push after the look wakes the wait below.
            let seen = self.wake.seen();
            match self.events.pop() {
                Ok(Inbound::Event(e)) => return Ok(Some(e)),
                Ok(Inbound::End(e)) => {
                    self.ended = Some(e);
                    return Err(e);
                }
                Err(_) => {}
            }
            if self.events.is_abandoned() {
                fence(Ordering::Acquire);
                // It may have pushed its last events between the pop and the look.
                if !self.events.is_empty() {
                    continue;
                }
                self.ended = Some(TransportError::Closed);
                return Err(TransportError::Closed);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.wake.wait(seen, left);
        }
    }
}

impl Drop for Socketcand {
    fn drop(&mut self) {
        // Hang up: the writer writes what is queued, closes its side and ends the task.
        drop(self.frames.take());
        self.bell.ring();
        // Returns as the task ends (the sender drops), or after LINGER for a peer that
        // reads nothing; then the runtime, if ours, cancels it.
        let _ = self.done.recv_timeout(LINGER);
    }
}

/// Why `Server::next` has no client.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AcceptError {
    /// A client failed the handshake, or `accept` itself failed: the next may do better.
    #[error("{0}")]
    Refused(String),
    /// The accept loop is gone (its runtime stopped).
    #[error("the socketcand server has stopped")]
    Down,
}

/// A socketcand server: the accept loop and each client's socket on a tokio task, one
/// client at a time, each handed over as a `Socketcand` once handshaken.
pub struct Server {
    sessions: mpsc::Receiver<Result<Socketcand, String>>,
    /// Declared last: the sessions still queued hang up before the runtime stops.
    _rt: IoRuntime,
}

impl Server {
    /// Serve on (a clone of) `listener`, which becomes non-blocking.
    pub fn start(listener: &TcpListener) -> std::io::Result<Server> {
        let rt = IoRuntime::new("saac-emulate-io", 1, None)?;
        let l = listener.try_clone()?;
        l.set_nonblocking(true)?;
        let handle = rt.handle();
        let listener = {
            // Registers with this runtime's reactor.
            let _in_runtime = handle.enter();
            tokio::net::TcpListener::from_std(l)?
        };
        let (tx, rx) = mpsc::channel();
        handle.spawn(conn::accept_loop(listener, tx));
        Ok(Server {
            sessions: rx,
            _rt: rt,
        })
    }

    /// The next handshaken client, waiting up to `timeout`; `Ok(None)` if none came. The
    /// next client is taken once the previous one's connection is over.
    pub fn next(&self, timeout: Duration) -> Result<Option<Socketcand>, AcceptError> {
        match self.sessions.recv_timeout(timeout) {
            Ok(Ok(c)) => Ok(Some(c)),
            Ok(Err(e)) => Err(AcceptError::Refused(e)),
            Err(mpsc::RecvTimeoutError::Timeout) => Ok(None),
            Err(mpsc::RecvTimeoutError::Disconnected) => Err(AcceptError::Down),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn client_and_server_talk_over_loopback() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        let server = Server::start(&listener).unwrap();
        let peer = std::thread::spawn(move || {
            let mut s = server.next(Duration::from_secs(5)).unwrap().unwrap();
            let soon = || Instant::now() + Duration::from_secs(2);
            let got = s.recv(soon()).unwrap();
            let Some(BusEvent::Frame(f)) = got else {
                panic!("{got:?}")
            };
            s.send(&CanFrame::new(f.id() + 1, f.data()).unwrap()).unwrap();
            s.send_error(0x40).unwrap();
        });
        let mut c = Socketcand::connect(&addr, "can0", Duration::from_secs(5)).unwrap();
        let f = CanFrame::new(0x201, &[1, 2, 3, 4]).unwrap();
        c.send(&f).unwrap();
        let soon = Instant::now() + Duration::from_secs(2);
        assert_eq!(
            c.recv(soon).unwrap(),
            Some(BusEvent::Frame(CanFrame::new(0x202, &[1, 2, 3, 4]).unwrap()))
        );
        assert_eq!(c.recv(soon).unwrap(), Some(BusEvent::Error { class: 0x40 }));
        // The server's connection and then the server itself are dropped: the end.
        peer.join().unwrap();
        assert_eq!(
            c.recv(Instant::now() + Duration::from_secs(2)),
            Err(TransportError::Closed)
        );
        assert_eq!(
            c.recv(Instant::now()),
            Err(TransportError::Closed),
            "it stays closed"
        );
        assert_eq!(c.send(&f), Err(TransportError::Closed));
    }

    #[test]
    fn no_server_is_a_clear_error() {
        // Bind and drop to get a port nobody listens on.
        let port = TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let e = Socketcand::connect(&format!("127.0.0.1:{port}"), "can0", Duration::from_secs(1))
            .err()
            .unwrap();
        assert!(
            e.to_string()
                .starts_with("cannot connect to socketcand at 127.0.0.1:"),
            "{e}"
        );
    }

    #[test]
    fn a_refused_client_is_reported_and_the_next_is_served() {
        use std::io::{Read, Write};
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let server = Server::start(&listener).unwrap();
        let mut bad = std::net::TcpStream::connect(addr).unwrap();
        let mut hi = [0u8; 6];
        bad.read_exact(&mut hi).unwrap();
        assert_eq!(&hi, b"< hi >");
        bad.write_all(b"< rawmode >").unwrap();
        let refused = server.next(Duration::from_secs(5)).err();
        assert_eq!(
            refused,
            Some(AcceptError::Refused("expected Open, got Rawmode".into()))
        );
        let client = std::thread::spawn(move || {
            Socketcand::connect(&addr.to_string(), "can0", Duration::from_secs(5))
        });
        assert!(server.next(Duration::from_secs(5)).unwrap().is_some());
        assert!(client.join().unwrap().is_ok());
    }
}
