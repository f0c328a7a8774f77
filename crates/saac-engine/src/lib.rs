//! saac-engine: the control loop and what it stands on. The control thread (`engine`: the
//! loop, its commands, the task runner, the sinks and the one run builder), the cell's
//! interface as the loop sees it (`backend`, `device`), real-time settings (`rt`), the
//! pacer, the lock-free hand-offs and the I/O runtime (`io`), and the log as the loop's
//! store (`log_store`). It knows the core and the log, and no link, profile or screen.

pub mod backend;
pub mod device;
pub mod engine;
pub mod io;
pub mod log_store;
pub mod pacer;
pub mod panic_message;
pub mod rt;
pub mod timefmt;
