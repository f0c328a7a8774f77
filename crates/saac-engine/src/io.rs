//! The I/O side of a run: a tokio runtime on its own threads for the sockets of the
//! backends and emulators, and the lock-free hand-off between those tasks and the
//! control thread (a newest-value cell, rtrb rings, a doorbell).

pub mod doorbell;
pub mod latest;
pub mod runtime;
