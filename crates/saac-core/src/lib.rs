//! saac-core: the pure control core of saac-console. The SAAC control law and its
//! parameters, the cycle record, tasks, the simulated cell, transits, metrics and the
//! AUBO-i5's kinematics, with no I/O: the console (the `saac-console` package) feeds it
//! readings one period at a time and carries its commands to the arm.

pub mod can_frame;
pub mod control;
pub mod cycle;
pub mod device_status;
pub mod event;
pub mod json_f64;
pub mod kinematics;
pub mod metrics;
pub mod probe;
pub mod sim;
pub mod state402;
pub mod task;
pub mod transit;
pub mod validate;
