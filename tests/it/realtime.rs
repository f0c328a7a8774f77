//! Slots for real-time cells (a console and its emulators at wall-clock pace): a few at a
//! time in this binary. One cell takes about a quarter of a core (measured: two `saac`
//! processes at 13 % each), so two fit on a 2-core machine beside the other tests; more
//! would let a late wake-up pick another sensor sample and a comparison to the bit fail.

use std::sync::{Condvar, Mutex};

/// Real-time cells at once.
const CELLS: usize = 2;

static TAKEN: Mutex<usize> = Mutex::new(0);
static FREED: Condvar = Condvar::new();

/// A held slot; dropping it frees it.
pub struct Slot(());

/// Wait for a free slot.
pub fn slot() -> Slot {
    let mut taken = TAKEN.lock().unwrap_or_else(|e| e.into_inner());
    while *taken >= CELLS {
        taken = FREED.wait(taken).unwrap_or_else(|e| e.into_inner());
    }
    *taken += 1;
    Slot(())
}

impl Drop for Slot {
    fn drop(&mut self) {
        let mut taken = TAKEN.lock().unwrap_or_else(|e| e.into_inner());
        *taken -= 1;
        FREED.notify_one();
    }
}

#[test]
fn cargo_runs_this_binary_with_more_threads_than_cores() {
    // .cargo/config.toml's [env]: the waiting tests overlap.
    assert_eq!(std::env::var("RUST_TEST_THREADS").as_deref(), Ok("6"));
}
