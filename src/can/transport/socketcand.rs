//! socketcand over TCP: the client the console uses to reach a bus through the cabinet,
//! and the server side `saac emulate` offers (the same one python-can's `socketcand`
//! interface talks to).

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::os::fd::AsRawFd;
use std::time::{Duration, Instant};

use super::ascii::{frame_line, send_line, MessageBuffer, Msg};
use super::poll::wait_readable;
use super::{BusEvent, Transport, TransportError};
use crate::can::frame::CanFrame;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Client,
    Server,
}

/// One side of a socketcand connection in raw mode.
pub struct Socketcand {
    stream: TcpStream,
    buf: MessageBuffer,
    role: Role,
    started: Instant,
}

#[derive(Debug, thiserror::Error)]
pub enum ConnectError {
    #[error("cannot resolve {0}")]
    Resolve(String),
    #[error("cannot connect to socketcand at {addr}: {source}")]
    Connect {
        addr: String,
        #[source]
        source: std::io::Error,
    },
    #[error("socketcand at {addr}: {what}")]
    Handshake { addr: String, what: String },
}

impl Socketcand {
    /// Connect to `addr`, open `bus` and switch to raw mode, within `timeout`.
    pub fn connect(addr: &str, bus: &str, timeout: Duration) -> Result<Socketcand, ConnectError> {
        let sock: SocketAddr = addr
            .to_socket_addrs()
            .ok()
            .and_then(|mut a| a.next())
            .ok_or_else(|| ConnectError::Resolve(addr.to_string()))?;
        let stream = TcpStream::connect_timeout(&sock, timeout).map_err(|source| ConnectError::Connect {
            addr: addr.to_string(),
            source,
        })?;
        let fail = |what: String| ConnectError::Handshake {
            addr: addr.to_string(),
            what,
        };
        stream.set_nodelay(true).map_err(|e| fail(e.to_string()))?;
        let mut s = Socketcand {
            stream,
            buf: MessageBuffer::default(),
            role: Role::Client,
            started: Instant::now(),
        };
        let deadline = Instant::now() + timeout;
        s.expect(Msg::Hi, deadline).map_err(fail)?;
        s.write_text(&format!("< open {bus} >"))
            .map_err(|e| fail(e.to_string()))?;
        s.expect(Msg::Ok, deadline)
            .map_err(|w| fail(format!("{w} (after < open {bus} >)")))?;
        s.write_text("< rawmode >").map_err(|e| fail(e.to_string()))?;
        s.expect(Msg::Ok, deadline)
            .map_err(|w| fail(format!("{w} (after < rawmode >)")))?;
        Ok(s)
    }

    /// Take a client from `listener` and do the server's half of the handshake. Waits
    /// until `deadline` for the client (the listener is switched to non-blocking).
    pub fn accept(listener: &TcpListener, deadline: Instant) -> Result<Option<Socketcand>, String> {
        listener.set_nonblocking(true).map_err(|e| e.to_string())?;
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    if Instant::now() >= deadline {
                        return Ok(None);
                    }
                    std::thread::sleep(Duration::from_millis(2));
                }
                Err(e) => return Err(e.to_string()),
            }
        };
        stream.set_nonblocking(false).map_err(|e| e.to_string())?;
        stream.set_nodelay(true).map_err(|e| e.to_string())?;
        let mut s = Socketcand {
            stream,
            buf: MessageBuffer::default(),
            role: Role::Server,
            started: Instant::now(),
        };
        let hs = Instant::now() + Duration::from_secs(5);
        s.write_text("< hi >").map_err(|e| e.to_string())?;
        s.expect(Msg::Open, hs)?;
        s.write_text("< ok >").map_err(|e| e.to_string())?;
        s.expect(Msg::Rawmode, hs)?;
        s.write_text("< ok >").map_err(|e| e.to_string())?;
        Ok(Some(s))
    }

    fn write_text(&mut self, s: &str) -> std::io::Result<()> {
        self.stream.write_all(s.as_bytes())
    }

    fn expect(&mut self, want: Msg, deadline: Instant) -> Result<(), String> {
        match self.next_msg(deadline) {
            Ok(Some(m)) if m == want => Ok(()),
            Ok(Some(m)) => Err(format!("expected {want:?}, got {m:?}")),
            Ok(None) => Err(format!("no {want:?} in time")),
            Err(e) => Err(e.to_string()),
        }
    }

    /// The next message, reading until `deadline`.
    fn next_msg(&mut self, deadline: Instant) -> Result<Option<Msg>, TransportError> {
        // At least one poll, so that a deadline of "now" still reads what is there.
        let mut tried = false;
        loop {
            if let Some(m) = self.buf.next_message() {
                return Ok(Some(m));
            }
            let wait = deadline.saturating_duration_since(Instant::now());
            if wait.is_zero() && tried {
                return Ok(None);
            }
            tried = true;
            if !wait_readable(self.stream.as_raw_fd(), wait)? {
                continue;
            }
            let room = self.buf.spare();
            if room.is_empty() {
                return Err(TransportError::Protocol("receive buffer full"));
            }
            // Readable: this read returns at once, with data or the end of the stream.
            match self.stream.read(room) {
                Ok(0) => return Err(TransportError::Closed),
                Ok(n) => self.buf.filled(n),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted
                    ) => {}
                Err(e) => return Err(e.into()),
            }
        }
    }

    /// Send an error frame of `class` (server side: an emulated bus error).
    pub fn send_error(&mut self, class: u32) -> Result<(), TransportError> {
        let t = self.started.elapsed();
        let line = format!("< error {class:08X} {}.{:06} >", t.as_secs(), t.subsec_micros());
        Ok(self.write_text(&line)?)
    }
}

impl Transport for Socketcand {
    fn name(&self) -> &'static str {
        "socketcand"
    }

    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        let line = match self.role {
            Role::Client => send_line(frame),
            Role::Server => {
                let t_us = u64::try_from(self.started.elapsed().as_micros()).unwrap_or(u64::MAX);
                frame_line(frame, t_us)
            }
        };
        Ok(self.stream.write_all(line.as_bytes())?)
    }

    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        while let Some(m) = self.next_msg(deadline)? {
            let event = match (self.role, m) {
                (Role::Client, Msg::Frame(f)) | (Role::Server, Msg::Send(f)) => BusEvent::Frame(f),
                (Role::Client, Msg::Error { class }) => BusEvent::Error { class },
                (_, Msg::Extended) => BusEvent::Foreign,
                (_, Msg::Malformed) => BusEvent::Malformed,
                // Out of place here (a second `< hi >`, an `< echo >`): not bus traffic.
                _ => continue,
            };
            return Ok(Some(event));
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn client_and_server_talk_over_loopback() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        let server = std::thread::spawn(move || {
            let mut s = Socketcand::accept(&listener, Instant::now() + Duration::from_secs(5))
                .unwrap()
                .unwrap();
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
        server.join().unwrap();
        assert_eq!(
            c.recv(Instant::now() + Duration::from_secs(2)),
            Err(TransportError::Closed)
        );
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
}
