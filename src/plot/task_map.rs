//! A task run's force-error map: where the tool pressed on the part (lateral x, y), each
//! cell coloured by the mean |e_f| of the periods pressed there. The map is the review's
//! (`review::task`, the task's `ErrorMap`), over the plotted window's periods.

use super::chart::{Map, MapCell};
use crate::cycle::Cycle;
use crate::review::task::TaskReview;

/// The map of `cycles` (the window's), or `None` for a run without a task.
pub fn of(task_toml: Option<&str>, cycles: &[Cycle], band_frac: f64) -> Option<(String, Map)> {
    let tr = TaskReview::of(task_toml, cycles, &[], band_frac)?;
    let (lo, hi) = (tr.map.lo_m(), tr.map.hi_m());
    let (nx, ny) = tr.map.size();
    let dx = (hi[0] - lo[0]) / nx.max(1) as f64;
    let dy = (hi[1] - lo[1]) / ny.max(1) as f64;
    let cells: Vec<MapCell> = tr
        .map
        .filled()
        .filter_map(|(ix, iy, cell)| {
            Some(MapCell {
                x: [lo[0] + ix as f64 * dx, lo[0] + (ix + 1) as f64 * dx],
                y: [lo[1] + iy as f64 * dy, lo[1] + (iy + 1) as f64 * dy],
                value: cell.mean_abs_n()?,
            })
        })
        .collect();
    let value_max = cells
        .iter()
        .map(|c| c.value)
        .fold(0.0, f64::max)
        .max(tr.band_n)
        .max(1e-6);
    let mut path = Vec::new();
    for s in tr.plan.iter().flat_map(|p| &p.strokes) {
        path.extend([
            (s.from_m[0], s.from_m[1]),
            (s.to_m[0], s.to_m[1]),
            (f64::NAN, f64::NAN),
        ]);
    }
    let title = tr.title().trim().to_string();
    Some((
        title,
        Map {
            x_label: "lateral x, m".into(),
            value_label: "mean |e_f|, N".into(),
            x_range: [lo[0], hi[0]],
            y_range: [lo[1], hi[1]],
            cells,
            value_max,
            path,
        },
    ))
}
