//! The run cut into segments, as the console and the headless report cut theirs: the one
//! definition is `metrics::segments`; review reads it from the log.

pub use crate::metrics::segments::{of_log, Cause, Segment};
