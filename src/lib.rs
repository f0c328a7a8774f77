//! saac-console: force-tracking admittance control (AC, AAC, SAAC) for an AUBO-i5
//! polishing cell, after Liu and Li, Robotica 41 (2023) 1991–2011.

// The pure core, under the paths it had before it became its own crate.
pub use saac_core::{can_frame, control, cycle, event, json_f64, sim, task, transit, validate};
/// The control loop and what it stands on, a crate of its own, under the old paths.
pub use saac_engine::{backend, device, engine, io, log_store, pacer, panic_message, rt, timefmt};
/// The MCAP log, a crate of its own under its old path.
pub use saac_log as log;

pub mod app;
pub mod arcs;
pub mod arm;
pub mod can;
pub mod canopen;
pub mod cell;
pub mod cli;
pub mod emulate;
pub mod figures;
pub mod headless;
pub mod live;
pub mod metrics;
pub mod netft;
pub mod plot;
pub mod profile;
pub mod report;
pub mod review;
pub mod run_setup;
pub mod setup;
pub mod sweep;
pub mod timing;
pub mod ui;
