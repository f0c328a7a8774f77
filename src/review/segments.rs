//! The run cut into segments, as the console and the headless report cut theirs: the one
//! definition is `metrics::segments`; review reads it from the log. `of_log` is here, not
//! in the core's `metrics`, since the log is above the core.

use crate::log::LogContents;
use crate::metrics::segments::{logged_set_point, of_run};
pub use crate::metrics::segments::{Cause, Segment};

/// The segments of a logged run: each `fd` command placed on the period logged at or
/// after it (the loop logs it with the period that applied it).
pub fn of_log(log: &LogContents, band_frac: f64, period_s: f64, f_d_n: f64) -> Vec<Segment> {
    let times = &log.cycle_log_times_ns;
    let mut set_points: Vec<(usize, f64)> = log
        .events
        .iter()
        .filter_map(|e| {
            let f = logged_set_point(&e.name, &e.message)?;
            Some((times.partition_point(|t| *t < e.log_time_ns), f))
        })
        .collect();
    set_points.sort_by_key(|(at, _)| *at);
    of_run(&log.cycles, &set_points, band_frac, period_s, f_d_n)
}

