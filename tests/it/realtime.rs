//! Slots for real-time cells (a console and its emulators at wall-clock pace) in this
//! binary. One cell takes about a quarter of a core (measured: two `saac` processes at
//! 13 % each), but two at once beside the other tests made an RDT stream stall past its
//! stale limit in a fresh clone's CI (2 of 430 tests, a stale_feedback fault each): one
//! at a time, as the cell PC runs one console.

use std::sync::{Condvar, Mutex};

/// Real-time cells at once.
const CELLS: usize = 1;

static TAKEN: Mutex<usize> = Mutex::new(0);
static FREED: Condvar = Condvar::new();

/// Held slots; dropping them frees them.
pub struct Slot(usize);

/// Wait for `n` free slots and take them at once (never one by one: two takers of
/// several would each hold some and wait for the other's).
fn take(n: usize) -> Slot {
    let mut taken = TAKEN.lock().unwrap_or_else(|e| e.into_inner());
    while *taken + n > CELLS {
        taken = FREED.wait(taken).unwrap_or_else(|e| e.into_inner());
    }
    *taken += n;
    Slot(n)
}

/// Wait for a free slot.
pub fn slot() -> Slot {
    take(1)
}

/// Every slot: the machine's real-time share to one cell, for a test that compares its
/// records' timing to the bit.
pub fn all_slots() -> Slot {
    take(CELLS)
}

impl Drop for Slot {
    fn drop(&mut self) {
        let mut taken = TAKEN.lock().unwrap_or_else(|e| e.into_inner());
        *taken -= self.0;
        FREED.notify_all();
    }
}

#[test]
fn cargo_runs_this_binary_with_more_threads_than_cores() {
    // .cargo/config.toml's [env]: the waiting tests overlap.
    assert_eq!(std::env::var("RUST_TEST_THREADS").as_deref(), Ok("4"));
}
