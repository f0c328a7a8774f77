//! `--load`: a spinning thread per other core, so that the measurement sees a busy PC.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

pub struct Load {
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl Load {
    /// One spinner per core but one (at least one, on a single core).
    pub fn start() -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let stop = Arc::new(AtomicBool::new(false));
        let threads = (0..cores.saturating_sub(1).max(1))
            .filter_map(|i| {
                let stop = stop.clone();
                std::thread::Builder::new()
                    .name(format!("saac-timing-load-{i}"))
                    .spawn(move || {
                        let mut x = 0u64;
                        while !stop.load(Ordering::Relaxed) {
                            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
                        }
                    })
                    .ok()
            })
            .collect();
        Load { stop, threads }
    }

    /// Stop the spinners; returns how many ran.
    pub fn stop(self) -> usize {
        self.stop.store(true, Ordering::Relaxed);
        let n = self.threads.len();
        for t in self.threads {
            let _ = t.join();
        }
        n
    }
}
