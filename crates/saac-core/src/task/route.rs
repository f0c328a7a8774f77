//! A task's way through free space on an arm: from the start pose to the point above the
//! path's start, and after the lift-off back home at the safe height. The pre-flight finds
//! it (`cell::preflight`, with the transit's limits slowed down until every joint keeps
//! its own); the task runner plays it.

use crate::transit::Limits;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Route {
    /// The start pose in the work frame: lateral x, y and the height.
    pub home_m: [f64; 3],
    /// Above the path's start at the task's start height.
    pub start_m: [f64; 3],
    /// The height the tool lifts off to and goes home at.
    pub safe_x_m: f64,
    /// The tool's limits on a transit.
    pub limits: Limits,
    pub period_s: f64,
}
