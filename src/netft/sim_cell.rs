//! The simulated arm with the force from an RDT sensor: the simulator moves the tool and
//! the loop's force comes over UDP. With `netft.emulated` the run plays the sensor itself,
//! on loopback, from the simulator's sensor model (so the whole RDT path runs, with the
//! same numbers as the in-process cell to a count); otherwise a real sensor is read
//! beside a simulated arm (a bench check of the sensor and its link).
//!
//! With the simulated arm the flange's z axis is the tool axis, pressing positive; the
//! emulated sensor reads that through the profile's mount, and the client turns it back.

use super::client::{placement, NetftError};
use super::device::NetftForce;
use super::emulator::RdtEmulator;
use super::feed::WrenchFeed;
use crate::backend::{Backend, BackendError, Capabilities};
use crate::control::Feedback;
use crate::cycle::Faults;
use crate::device::{ForceDevice, LinkStatus, SensorHealth};
use crate::profile::netft::NetftParams;
use crate::profile::Profile;
use crate::sim::Simulator;

pub struct SimNetftCell {
    sim: Simulator,
    /// The simulator's measurement after the last advance: its x is this period's.
    next: Feedback,
    feed: Option<WrenchFeed>,
    force: NetftForce,
    /// Dropped after `force`, so the stop request finds it.
    _emulator: Option<RdtEmulator>,
}

fn wrench_of_force(f_n: f64) -> [f64; 6] {
    [0.0, 0.0, f_n, 0.0, 0.0, 0.0]
}

impl SimNetftCell {
    pub fn open(p: &Profile, n: &NetftParams) -> Result<SimNetftCell, String> {
        let mut sim = Simulator::new(&p.sim, p.control.period_s, p.start.x_m);
        let next = sim.measure();
        let (feed, emulator, address) = if n.emulated {
            let (w, e) = super::emulator::play(p, n, wrench_of_force(next.f_n))?;
            let addr = e.addr().to_string();
            (Some(w), Some(e), addr)
        } else {
            (None, None, n.address.clone())
        };
        let link = NetftParams { address, ..n.clone() };
        let (force, _first) =
            NetftForce::start(&link, placement(&p.realtime)).map_err(|e: NetftError| e.to_string())?;
        Ok(SimNetftCell {
            sim,
            next,
            feed,
            force,
            _emulator: emulator,
        })
    }
}

impl Backend for SimNetftCell {
    fn name(&self) -> &'static str {
        "sim+netft"
    }

    fn deadline_critical(&self) -> bool {
        false
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities { lateral: true }
    }

    fn set_lateral(&mut self, xy_m: [f64; 2]) -> Result<(), BackendError> {
        self.sim.set_lateral(xy_m);
        Ok(())
    }

    fn read(&mut self) -> Result<Option<Feedback>, BackendError> {
        Ok(self.force.wrench().map(|w| Feedback {
            x_m: self.next.x_m,
            f_n: w[2],
        }))
    }

    fn true_force_n(&self) -> Option<f64> {
        Some(self.sim.true_force_n())
    }

    fn write(&mut self, x_c_m: f64) -> Result<(), BackendError> {
        self.sim.advance(x_c_m);
        self.next = self.sim.measure();
        if let Some(f) = &self.feed {
            f.publish_flange(wrench_of_force(self.next.f_n));
        }
        Ok(())
    }

    fn take_faults(&mut self) -> Faults {
        self.force.take_faults()
    }

    fn link(&self) -> Option<LinkStatus> {
        Some(self.force.link())
    }

    fn sensor(&self) -> Option<SensorHealth> {
        self.force.health()
    }

    fn shutdown(&mut self) {
        self.force.shutdown();
    }
}
