//! How frames reach the bus: one trait, chosen in the profile (`can.transport`).
//! SocketCAN on Linux, the socketcand TCP protocol to a remote bus (or `saac emulate`), and
//! an in-process bus for tests.

pub mod ascii;
pub mod inproc;
pub mod poll;
pub mod socketcan;
pub mod socketcand;

use std::time::Instant;

use crate::can_frame::CanFrame;

/// SocketCAN's error classes (linux/can/error.h), as error frames and socketcand carry them.
pub mod error_class {
    pub const TX_TIMEOUT: u32 = 0x0001;
    pub const LOST_ARBITRATION: u32 = 0x0002;
    pub const CONTROLLER: u32 = 0x0004;
    pub const PROTOCOL: u32 = 0x0008;
    pub const TRANSCEIVER: u32 = 0x0010;
    pub const NO_ACK: u32 = 0x0020;
    pub const BUS_OFF: u32 = 0x0040;
    pub const BUS_ERROR: u32 = 0x0080;
    pub const RESTARTED: u32 = 0x0100;
}

/// What the bus said.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BusEvent {
    Frame(CanFrame),
    /// An error frame: the controller's error classes (`error_class`).
    Error {
        class: u32,
    },
    /// Something that is no frame of ours: an extended id, a remote frame, a CAN FD frame.
    Foreign,
    /// A message the transport could not parse (socketcand text gone wrong).
    Malformed,
}

impl BusEvent {
    /// Whether an error frame endangers the link. Lost arbitration is normal bus traffic
    /// and a restart is the end of a bus-off, which was reported already.
    pub fn is_bus_fault(&self) -> bool {
        match *self {
            BusEvent::Error { class } => {
                class & !(error_class::LOST_ARBITRATION | error_class::RESTARTED) != 0
            }
            _ => false,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum TransportError {
    #[error("the bus connection is closed")]
    Closed,
    #[error("bus I/O failed: {0}")]
    Io(std::io::ErrorKind),
    #[error("the bus transport is out of step: {0}")]
    Protocol(&'static str),
}

impl From<std::io::Error> for TransportError {
    fn from(e: std::io::Error) -> Self {
        match e.kind() {
            std::io::ErrorKind::UnexpectedEof
            | std::io::ErrorKind::ConnectionReset
            | std::io::ErrorKind::ConnectionAborted
            | std::io::ErrorKind::BrokenPipe => TransportError::Closed,
            k => TransportError::Io(k),
        }
    }
}

/// A connection to the bus. `recv` blocks until `deadline` at most, so the control thread
/// always gets its period back.
pub trait Transport: Send {
    fn name(&self) -> &'static str;
    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError>;
    /// The next event, or `None` once `deadline` has passed without one.
    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError>;
}

impl Transport for Box<dyn Transport> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        (**self).send(frame)
    }
    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        (**self).recv(deadline)
    }
}
