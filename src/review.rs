//! Looking back at logged runs: the list of logs, a run cut into segments, exports.

pub mod catalog;
pub mod export;
pub mod segments;
