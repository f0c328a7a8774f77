//! The CAN backend of a profile: its transport opened and the cell started.

use std::time::Duration;

use super::backend::{CanBackend, OffBusSensor};
use super::emulator;
use super::transport::socketcan::SocketCan;
use super::transport::socketcand::Socketcand;
use super::transport::Transport;
use crate::netft::device::NetftForce;
use crate::pacer::Pace;
use crate::profile::arm::SensorKind;
use crate::profile::can::TransportKind;
use crate::profile::Profile;

/// Connect to the cell as the profile's `[can]` says; one line for the operator on failure.
/// With `cell.sensor = "netft"` the force comes from the RDT sensor off the bus (played
/// in process, beside the in-process bus, when `netft.emulated`).
pub fn backend(p: &Profile, pace: Pace) -> Result<CanBackend<Box<dyn Transport>>, String> {
    let c = p.can.as_ref().ok_or("cell.arm = \"can\" needs a [can] table")?;
    let rdt = match (p.cell.sensor, &p.netft) {
        (SensorKind::Netft, Some(n)) => Some(n),
        (SensorKind::Netft, None) => return Err("cell.sensor = \"netft\" needs a [netft] table".into()),
        _ => None,
    };
    // An emulated sensor beside the in-process bus reads that bus's cell.
    let played = match rdt {
        Some(n) if n.emulated && c.transport == TransportKind::Inproc => {
            Some(crate::netft::emulator::play(p, n, [0.0; 6])?)
        }
        _ => None,
    };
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
        TransportKind::Inproc => Box::new(emulator::spawn_inproc_with(
            p,
            played.as_ref().map(|(feed, _)| feed.clone()),
        )?),
    };
    let sensor = match rdt {
        Some(n) => {
            let mut link = n.clone();
            if let Some((_, e)) = &played {
                link.address = e.addr().to_string();
            }
            let (device, first_wrench) =
                NetftForce::start(&link, crate::netft::client::placement(&p.realtime))
                    .map_err(|e| format!("RDT sensor: {e}"))?;
            Some(OffBusSensor {
                device: Box::new(device),
                first_wrench,
                tare_periods: n.console_tare_periods(),
                keep: played.map(|(_, e)| Box::new(e) as Box<dyn Send>),
            })
        }
        None => None,
    };
    // An emulated cell's time advances by SYNC: at fast pace wait for it, period by period.
    CanBackend::connect_with(bus, p, c.emulated && pace == Pace::Fast, sensor)
}
