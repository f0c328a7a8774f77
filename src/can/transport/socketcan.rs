//! Linux SocketCAN through the `socketcan` crate: blocking reads with a timeout, error
//! frames switched on. The conversions are pure and unit-tested; the socket itself needs a
//! kernel with CAN (see tests/it/socketcan_vcan.rs).

use std::os::fd::AsRawFd;
use std::time::Instant;

use socketcan::{CanDataFrame, CanSocket, EmbeddedFrame, Frame, Socket, SocketOptions, StandardId};

use super::poll::wait_readable;
use super::{BusEvent, Transport, TransportError};
use crate::can_frame::CanFrame;

pub struct SocketCan {
    sock: CanSocket,
}

impl SocketCan {
    pub fn open(interface: &str) -> Result<SocketCan, String> {
        let sock = CanSocket::open(interface).map_err(|e| {
            format!(
                "cannot open SocketCAN interface {interface}: {e} (is it up? `ip link set {interface} up`; \
                 a kernel without CAN support has no AF_CAN)"
            )
        })?;
        sock.set_error_filter_accept_all()
            .map_err(|e| format!("{interface}: cannot receive error frames: {e}"))?;
        Ok(SocketCan { sock })
    }
}

/// A frame of ours as SocketCAN's.
pub fn to_socketcan(f: &CanFrame) -> Option<socketcan::CanFrame> {
    let id = StandardId::new(f.id())?;
    CanDataFrame::new(id, f.data()).map(socketcan::CanFrame::Data)
}

/// What SocketCAN delivered, as a bus event.
pub fn from_socketcan(f: &socketcan::CanFrame) -> BusEvent {
    match f {
        socketcan::CanFrame::Data(d) => {
            if d.is_extended() {
                return BusEvent::Foreign;
            }
            // A standard id is 11 bits: it fits u16.
            let id = d.raw_id() as u16;
            CanFrame::new(id, d.data()).map_or(BusEvent::Malformed, BusEvent::Frame)
        }
        socketcan::CanFrame::Remote(_) => BusEvent::Foreign,
        socketcan::CanFrame::Error(e) => BusEvent::Error {
            class: e.error_bits(),
        },
    }
}

impl Transport for SocketCan {
    fn name(&self) -> &'static str {
        "socketcan"
    }

    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        let f = to_socketcan(frame).ok_or(TransportError::Protocol("frame not representable"))?;
        Ok(self.sock.write_frame(&f)?)
    }

    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        // A deadline of "now" still polls once.
        let wait = deadline.saturating_duration_since(Instant::now());
        if !wait_readable(self.sock.as_raw_fd(), wait)? {
            return Ok(None);
        }
        match self.sock.read_frame() {
            Ok(f) => Ok(Some(from_socketcan(&f))),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(e.into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socketcan::{CanError, CanErrorFrame, ExtendedId};

    #[test]
    fn frames_convert_both_ways() {
        let ours = CanFrame::new(0x183, &[0x4e, 0x61, 0xbc, 0, 1, 0, 0x11]).unwrap();
        let theirs = to_socketcan(&ours).unwrap();
        assert_eq!(theirs.raw_id(), 0x183);
        assert_eq!(theirs.data(), ours.data());
        assert_eq!(from_socketcan(&theirs), BusEvent::Frame(ours));
    }

    #[test]
    fn extended_and_remote_frames_are_foreign() {
        let ext = CanDataFrame::new(ExtendedId::new(0x183).unwrap(), &[1]).unwrap();
        assert_eq!(from_socketcan(&socketcan::CanFrame::Data(ext)), BusEvent::Foreign);
        let rtr = socketcan::CanRemoteFrame::new_remote(StandardId::new(0x183).unwrap(), 0).unwrap();
        assert_eq!(
            from_socketcan(&socketcan::CanFrame::Remote(rtr)),
            BusEvent::Foreign
        );
    }

    #[test]
    fn bus_off_and_error_frames_are_bus_faults() {
        let off = socketcan::CanFrame::Error(CanErrorFrame::from(CanError::BusOff));
        let e = from_socketcan(&off);
        assert_eq!(e, BusEvent::Error { class: 0x40 });
        assert!(e.is_bus_fault());
        let ack = from_socketcan(&socketcan::CanFrame::Error(CanErrorFrame::from(CanError::NoAck)));
        assert!(ack.is_bus_fault());
        let arb = from_socketcan(&socketcan::CanFrame::Error(CanErrorFrame::from(
            CanError::LostArbitration(3),
        )));
        assert!(!arb.is_bus_fault(), "lost arbitration is normal traffic");
    }
}
