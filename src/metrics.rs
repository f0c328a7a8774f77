//! The core's metrics (`saac_core::metrics`) under their old path, and the one part that
//! reads a log: the segments of a logged run. The log is above the core, so that part is
//! here.

pub use saac_core::metrics::*;

pub mod segments;
