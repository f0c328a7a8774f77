//! Looking back at logged runs: the list of logs, a run cut into segments, exports.

pub mod catalog;
pub mod compare;
pub mod export;
pub mod loader;
pub mod overview;
pub mod run;
pub mod segments;
pub mod task;
