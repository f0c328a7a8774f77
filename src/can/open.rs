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

/// Whether a profile may run at this pace: a real arm moves in real time, so periods sent
/// faster than the profile's would move it faster than its limits allow.
pub fn check_pace(p: &Profile, pace: Pace) -> Result<(), String> {
    match &p.can {
        Some(c) if pace == Pace::Fast && !c.emulated => Err(format!(
            "profile {:?} drives a real cell (can.emulated = false): run it with --pace realtime; \
             at fast pace the arm would get its periods faster than every {} s",
            p.name, p.control.period_s
        )),
        _ => Ok(()),
    }
}

/// Connect to the cell as the profile's `[can]` says; one line for the operator on failure.
pub fn backend(p: &Profile, pace: Pace) -> Result<CanBackend<Box<dyn Transport>>, String> {
    let c = p
        .can
        .as_ref()
        .ok_or("backend.kind = \"can\" needs a [can] table")?;
    check_pace(p, pace)?;
    let bus: Box<dyn Transport> = match c.transport {
        TransportKind::Socketcan => Box::new(SocketCan::open(&c.interface)?),
        TransportKind::Socketcand => Box::new(
            Socketcand::connect(&c.address, &c.bus, Duration::from_secs_f64(c.startup_timeout_s))
                .map_err(|e| e.to_string())?,
        ),
        TransportKind::Inproc => Box::new(emulator::spawn_inproc(p)?),
    };
    // An emulated cell's time advances by SYNC: at fast pace wait for it, period by period.
    CanBackend::connect(bus, p, c.emulated && pace == Pace::Fast)
}
