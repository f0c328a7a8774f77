//! The core's segments (`saac_core::metrics::segments`), and the segments of a logged run,
//! which needs the log's contents.

pub use saac_core::metrics::segments::*;

use crate::log::LogContents;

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
