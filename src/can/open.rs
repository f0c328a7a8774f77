//! The CAN backend of a profile: its transport opened and the cell started.

use std::time::Duration;

use super::backend::CanBackend;
use super::emulator;
use super::transport::socketcan::SocketCan;
use super::transport::socketcand::Socketcand;
use super::transport::Transport;
use crate::engine::Pace;
use crate::profile::can::TransportKind;
use crate::profile::Profile;

/// Connect to the cell as the profile's `[can]` says; one line for the operator on failure.
pub fn backend(p: &Profile, pace: Pace) -> Result<CanBackend<Box<dyn Transport>>, String> {
    let c = p.can.as_ref().ok_or("cell.arm = \"can\" needs a [can] table")?;
    let bus: Box<dyn Transport> = match c.transport {
        TransportKind::Socketcan => Box::new(SocketCan::open(&c.interface)?),
        TransportKind::Socketcand => Box::new(
            // The socket's I/O thread stays off the control thread's CPU.
            Socketcand::connect_with(
                &c.address,
                &c.bus,
                Duration::from_secs_f64(c.startup_timeout_s),
                p.realtime.cpu,
            )
            .map_err(|e| e.to_string())?,
        ),
        TransportKind::Inproc => Box::new(emulator::spawn_inproc(p)?),
    };
    // An emulated cell's time advances by SYNC: at fast pace wait for it, period by period.
    CanBackend::connect(bus, p, c.emulated && pace == Pace::Fast)
}
