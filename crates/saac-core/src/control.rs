//! The pure control core: admittance model, estimator, laws, limits and phase detector.

pub mod admittance;
pub mod core;
pub mod derivative;
pub mod estimator;
pub mod limits;
pub mod params;
pub mod phase;
pub mod ramp;
pub mod robustness;

pub use self::core::{ControlCore, CoreCommand, Feedback, Refused};
pub mod schedule;
