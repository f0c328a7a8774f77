//! saac-console: force-tracking admittance control (AC, AAC, SAAC) for an AUBO-i5
//! polishing cell, after Liu and Li, Robotica 41 (2023) 1991–2011.

pub mod control;
pub mod cycle;
pub mod event;
pub mod json_f64;
pub mod log;
pub mod profile;
pub mod sim;
