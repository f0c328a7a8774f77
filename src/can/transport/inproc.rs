//! An in-process bus between two ends (the console and an emulator), over bounded
//! channels: sending allocates nothing, and a full bus drops the frame as a real one would
//! fail to send it. Receiving polls with short sleeps rather than std's blocking receive,
//! whose first wait on a thread registers a waiter and allocates (twice): that showed as
//! allocations on the control thread under load.

use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError, TrySendError};
use std::time::{Duration, Instant};

use super::{BusEvent, Transport, TransportError};
use crate::can_frame::CanFrame;

/// Frames in flight each way; a period has 16.
const CAPACITY: usize = 4096;

/// The longest nap between two looks at an empty bus: a frame waits at most this long
/// past its arrival (a tenth of a millisecond, against a 5 ms period).
const NAP: Duration = Duration::from_micros(100);

pub struct InprocEnd {
    tx: SyncSender<BusEvent>,
    rx: Receiver<BusEvent>,
}

/// Two connected ends.
pub fn pair() -> (InprocEnd, InprocEnd) {
    let (a_tx, b_rx) = sync_channel(CAPACITY);
    let (b_tx, a_rx) = sync_channel(CAPACITY);
    (InprocEnd { tx: a_tx, rx: a_rx }, InprocEnd { tx: b_tx, rx: b_rx })
}

impl InprocEnd {
    /// Put any event on the bus, e.g. an error frame in a test.
    pub fn send_event(&mut self, e: BusEvent) -> Result<(), TransportError> {
        match self.tx.try_send(e) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => Err(TransportError::Io(std::io::ErrorKind::WouldBlock)),
            Err(TrySendError::Disconnected(_)) => Err(TransportError::Closed),
        }
    }
}

impl Transport for InprocEnd {
    fn name(&self) -> &'static str {
        "inproc"
    }

    fn send(&mut self, frame: &CanFrame) -> Result<(), TransportError> {
        self.send_event(BusEvent::Frame(*frame))
    }

    fn recv(&mut self, deadline: Instant) -> Result<Option<BusEvent>, TransportError> {
        loop {
            match self.rx.try_recv() {
                Ok(e) => return Ok(Some(e)),
                Err(TryRecvError::Disconnected) => return Err(TransportError::Closed),
                Err(TryRecvError::Empty) => {}
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            std::thread::sleep(left.min(NAP));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn frames_cross_and_time_out() {
        let (mut a, mut b) = pair();
        let f = CanFrame::new(0x181, &[1, 2, 3]).unwrap();
        a.send(&f).unwrap();
        let soon = Instant::now() + Duration::from_millis(50);
        assert_eq!(b.recv(soon).unwrap(), Some(BusEvent::Frame(f)));
        let t0 = Instant::now();
        assert_eq!(b.recv(t0 + Duration::from_millis(20)).unwrap(), None);
        assert!(t0.elapsed() >= Duration::from_millis(20));
        drop(a);
        assert_eq!(b.recv(Instant::now()), Err(TransportError::Closed));
    }
}
