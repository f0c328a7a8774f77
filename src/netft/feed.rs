//! The wrench an emulated RDT sensor streams, kept current by whoever plays the cell (the
//! simulated arm, or the ARCS cabinet of `saac emulate`): the flange's wrench goes in, the
//! sensor's reading of it (through the profile's mount) comes out to the emulator.

use std::sync::{Arc, Mutex};

use super::mount::Mount;
use crate::io::latest;
use crate::profile::netft::NetftParams;

/// Shared by the cell's clients (one ARCS cabinet per client): the newest-value cell has
/// one writer, so they take turns behind a lock. Never on the control thread.
#[derive(Clone)]
pub struct WrenchFeed {
    writer: Arc<Mutex<latest::Writer<[f64; 6]>>>,
    mount: Mount,
}

impl std::fmt::Debug for WrenchFeed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WrenchFeed").field("mount", &self.mount).finish()
    }
}

impl WrenchFeed {
    /// A feed and the emulator's end of it, holding `flange_wrench` until the first publish.
    pub fn new(p: &NetftParams, flange_wrench: [f64; 6]) -> (WrenchFeed, latest::Reader<[f64; 6]>) {
        let mount = Mount::new(p.sensor_rpy_rad, p.sensor_xyz_m);
        let (w, r) = latest::cell(mount.from_flange(flange_wrench));
        (
            WrenchFeed {
                writer: Arc::new(Mutex::new(w)),
                mount,
            },
            r,
        )
    }

    /// The wrench on the flange now (N, N·m, about its origin, in its axes).
    pub fn publish_flange(&self, flange_wrench: [f64; 6]) {
        let sensed = self.mount.from_flange(flange_wrench);
        // A poisoned lock only means a panicked publisher; the cell itself is still sound.
        let mut w = self.writer.lock().unwrap_or_else(|e| e.into_inner());
        w.publish(sensed);
    }
}
