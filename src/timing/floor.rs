//! Slice A, the floor: the engine's own pacer (absolute deadlines, clock_nanosleep on
//! CLOCK_MONOTONIC) with no work at all, on a thread with the profile's real-time settings.

use crate::pacer::{Pace, Pacer};
use crate::rt::{self, RtSettings};

pub struct FloorSlice {
    /// How late each period woke, µs.
    pub errors_us: Vec<f64>,
    /// The real-time settings the OS refused.
    pub refused: Vec<&'static str>,
}

pub fn slice(settings: RtSettings, period_ns: u64, periods: u64) -> anyhow::Result<FloorSlice> {
    let h = std::thread::Builder::new()
        .name("saac-timing-floor".into())
        .spawn(move || {
            let refused = rt::apply(&settings);
            // Allocated before the first deadline, so the loop itself never allocates.
            let mut errors_us = Vec::with_capacity(periods as usize);
            let pacer = Pacer::new(Pace::Realtime, period_ns as f64 / 1e9);
            for n in 0..periods {
                if crate::engine::signals::requested().is_some() {
                    break;
                }
                let (_, late_ns) = pacer.wait(n);
                errors_us.push(late_ns as f64 / 1e3);
            }
            FloorSlice { errors_us, refused }
        })
        .map_err(|e| anyhow::anyhow!("cannot start the floor loop's thread: {e}"))?;
    h.join()
        .map_err(|_| anyhow::anyhow!("the floor loop's thread panicked"))
}
