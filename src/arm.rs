//! The AUBO-i5 as the real cells see it, with no link in it: its kinematics (from the
//! core), the wrench compensation of the tool, and the start-pose check. Every arm link (CAN joints, the
//! ARCS interface) and the emulators use these.

pub mod frame;
// Pure, so in the core crate; here under its old path `arm::kinematics`.
pub use saac_core::kinematics;
pub mod period_wrench;
pub mod plant;
pub use saac_core::probe;
pub mod start_pose;
pub mod trace;
pub mod wrench;
