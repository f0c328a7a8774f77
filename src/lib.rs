//! saac-console: force-tracking admittance control (AC, AAC, SAAC) for an AUBO-i5
//! polishing cell, after Liu and Li, Robotica 41 (2023) 1991–2011.

pub mod app;
pub mod arcs;
pub mod backend;
pub mod can;
pub mod canopen;
pub mod cell;
pub mod cli;
pub mod control;
pub mod cycle;
pub mod emulate;
pub mod engine;
pub mod event;
pub mod headless;
pub mod io;
pub mod json_f64;
pub mod log;
pub mod log_store;
pub mod metrics;
pub mod netft;
pub mod profile;
pub mod report;
pub mod review;
pub mod run_setup;
pub mod sim;
pub mod sweep;
pub mod task;
pub mod timefmt;
pub mod timing;
pub mod ui;
