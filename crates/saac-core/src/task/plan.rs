//! What a viewer needs to know of a task before it runs: its strokes (to draw the path),
//! its whole length and its number of passes (to show progress).

use super::path::{strokes, Stroke};
use super::spec::{Invalid, Task};

#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub name: String,
    /// One run through the path (a repeat goes over the same strokes).
    pub strokes: Vec<Stroke>,
    /// Path length of the whole task, repeats included, m.
    pub total_m: f64,
    /// Passes of the whole task, repeats included.
    pub passes: u32,
}

impl Plan {
    pub fn of(task: &Task) -> Result<Plan, Invalid> {
        let strokes = strokes(&task.path.geometry()?);
        let repeat = task.finish.repeat.max(1);
        let per_round = strokes.iter().filter_map(|s| s.pass).max().map_or(0, |m| m + 1);
        let length_m: f64 = strokes.iter().map(Stroke::length_m).sum();
        Ok(Plan {
            name: task.name.clone(),
            total_m: length_m * f64::from(repeat),
            passes: u32::try_from(per_round)
                .unwrap_or(u32::MAX)
                .saturating_mul(repeat),
            strokes,
        })
    }

    /// A task's plan from its TOML (as a log stores it); `None` if it does not parse.
    pub fn from_toml(text: &str) -> Option<Plan> {
        let task: Task = toml::from_str(text).ok()?;
        task.validate().ok()?;
        Plan::of(&task).ok()
    }

    /// The rectangle the strokes cover: `[x_min, y_min]`, `[x_max, y_max]`.
    pub fn bounds_m(&self) -> Option<([f64; 2], [f64; 2])> {
        bounds(self.strokes.iter().flat_map(|s| [s.from_m, s.to_m]))
    }
}

/// The bounding box of some points; `None` without a finite one.
pub fn bounds(points: impl Iterator<Item = [f64; 2]>) -> Option<([f64; 2], [f64; 2])> {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in points.filter(|p| p[0].is_finite() && p[1].is_finite()) {
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (lo[0] <= hi[0]).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> Task {
        // The shipped tasks are the workspace's, two levels up.
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../profiles/tasks")
            .join(name);
        crate::task::load(&p).unwrap()
    }

    #[test]
    fn the_soft_patch_raster_by_hand() {
        // 60 × 20 mm at a 10 mm pitch: lines at y = 0, 10, 20 mm (3 passes) and two 10 mm
        // step-overs: 3·60 + 2·10 = 200 mm.
        let plan = Plan::of(&shipped("raster-soft-patch.toml")).unwrap();
        assert_eq!(plan.passes, 3);
        assert!((plan.total_m - 0.200).abs() < 1e-12, "{}", plan.total_m);
        assert_eq!(plan.bounds_m(), Some(([0.0, 0.0], [0.06, 0.02])));
    }

    #[test]
    fn a_task_survives_the_trip_through_the_log_as_toml() {
        for name in ["raster-soft-patch.toml", "line-wavy.toml"] {
            let t = shipped(name);
            let text = toml::to_string(&t).unwrap();
            let back: Task = toml::from_str(&text).unwrap();
            assert_eq!(back, t, "{name}");
            assert_eq!(Plan::from_toml(&text), Some(Plan::of(&t).unwrap()));
        }
        assert_eq!(Plan::from_toml("name = 3"), None);
    }

    #[test]
    fn bounds_skip_non_finite_points() {
        let b = bounds([[1.0, f64::NAN], [0.0, 2.0], [3.0, -1.0]].into_iter());
        assert_eq!(b, Some(([0.0, -1.0], [3.0, 2.0])));
        assert_eq!(bounds(std::iter::empty()), None);
    }
}
