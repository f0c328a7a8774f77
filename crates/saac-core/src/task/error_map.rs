//! The force error over the part: a fixed grid over the path's area, each cell holding
//! the mean and the largest |e_f| of the periods the tool pressed there. Fixed size
//! whatever the run's length, so a live view can keep it for a whole task.

use super::plan::Plan;
use crate::cycle::{Cycle, Mode, Phase, TaskState};

/// A map cell is about this wide…
const CELL_M: f64 = 1e-3;
/// …but the long side has at most this many cells, so a large part stays a small map.
const MAX_CELLS: usize = 120;

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cell {
    pub sum_abs_n: f64,
    pub max_abs_n: f64,
    pub count: u32,
}

impl Cell {
    pub fn mean_abs_n(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum_abs_n / f64::from(self.count))
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ErrorMap {
    lo_m: [f64; 2],
    hi_m: [f64; 2],
    nx: usize,
    ny: usize,
    cells: Vec<Cell>,
}

/// The grid over `lo..hi`: cells of about `CELL_M` (at most `MAX_CELLS` on the long
/// side), half a cell beyond the bounds so that the path's edges are cell centres (the
/// map draws a cell at its centre: on the stroke, not beside it).
fn grid(lo: [f64; 2], hi: [f64; 2]) -> ([f64; 2], [f64; 2], usize, usize) {
    let side = |i: usize| (hi[i] - lo[i]).max(0.0);
    let long = side(0).max(side(1));
    // The slack keeps 60 mm / 1 mm at 60 cells despite rounding.
    let n_long = ((long / CELL_M - 1e-6).ceil() as usize).clamp(1, MAX_CELLS - 1);
    let cell = long / n_long as f64;
    let cell = if cell > 0.0 && cell.is_finite() {
        cell
    } else {
        CELL_M
    };
    let mut out = (lo, hi, [1usize; 2]);
    for i in 0..2 {
        let n = ((side(i) / cell).round() as usize + 1).clamp(1, MAX_CELLS);
        let pad = 0.5 * (n as f64 * cell - side(i));
        out.0[i] = lo[i] - pad;
        out.1[i] = hi[i] + pad;
        out.2[i] = n;
    }
    (out.0, out.1, out.2[0], out.2[1])
}

/// Whether a period's force error belongs on the map: the force loop pressing the tool on
/// the path (not a hold, nor the first periods of a retract, still in contact).
pub fn on_path(c: &Cycle) -> bool {
    matches!(c.task, TaskState::Running | TaskState::Paused | TaskState::Dwell)
        && c.phase != Phase::Free
        && c.mode == Mode::Run
}

impl ErrorMap {
    /// A grid of `nx × ny` cells over `lo_m..hi_m`; a flat side (a line along x) gets a
    /// width so that every point of it lands in a cell.
    pub fn new(lo_m: [f64; 2], hi_m: [f64; 2], nx: usize, ny: usize) -> Self {
        let (nx, ny) = (nx.max(1), ny.max(1));
        let mut lo = lo_m;
        let mut hi = hi_m;
        for i in 0..2 {
            if !(lo[i].is_finite() && hi[i].is_finite() && hi[i] >= lo[i]) {
                (lo[i], hi[i]) = (0.0, 0.0);
            }
            if hi[i] - lo[i] < 1e-6 {
                lo[i] -= 0.5e-3;
                hi[i] += 0.5e-3;
            }
        }
        ErrorMap {
            lo_m: lo,
            hi_m: hi,
            nx,
            ny,
            cells: vec![Cell::default(); nx * ny],
        }
    }

    /// A grid over a task's path, about a millimetre a cell, at most `MAX_CELLS` a side.
    pub fn for_plan(plan: &Plan) -> Self {
        let (lo, hi) = plan.bounds_m().unwrap_or(([0.0; 2], [0.0; 2]));
        Self::covering(lo, hi)
    }

    /// A grid over `lo_m..hi_m`: see `grid`.
    pub fn covering(lo_m: [f64; 2], hi_m: [f64; 2]) -> Self {
        let (lo, hi, nx, ny) = grid(lo_m, hi_m);
        Self::new(lo, hi, nx, ny)
    }

    pub fn lo_m(&self) -> [f64; 2] {
        self.lo_m
    }

    pub fn hi_m(&self) -> [f64; 2] {
        self.hi_m
    }

    pub fn size(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    fn index(&self, xy_m: [f64; 2]) -> Option<(usize, usize)> {
        let frac = |i: usize| (xy_m[i] - self.lo_m[i]) / (self.hi_m[i] - self.lo_m[i]);
        let (u, v) = (frac(0), frac(1));
        // A hair of slack so the far edge of the path is in, not out.
        let inside = |w: f64| (-1e-9..=1.0 + 1e-9).contains(&w);
        if !(inside(u) && inside(v)) {
            return None;
        }
        let ix = ((u * self.nx as f64) as usize).min(self.nx - 1);
        let iy = ((v * self.ny as f64) as usize).min(self.ny - 1);
        Some((ix, iy))
    }

    /// One sample; non-finite positions or errors, and points off the grid, are left out.
    pub fn push(&mut self, xy_m: [f64; 2], abs_err_n: f64) {
        if !abs_err_n.is_finite() {
            return;
        }
        if let Some((ix, iy)) = self.index(xy_m) {
            let c = &mut self.cells[iy * self.nx + ix];
            c.sum_abs_n += abs_err_n;
            c.max_abs_n = c.max_abs_n.max(abs_err_n);
            c.count = c.count.saturating_add(1);
        }
    }

    /// A period of a run, if it is on the path.
    pub fn push_cycle(&mut self, c: &Cycle) {
        if on_path(c) {
            self.push(c.tool_xy_m(), (c.f_d_n - c.f_e_n).abs());
        }
    }

    /// Cell `(ix, iy)`, `iy` from the low-y side.
    pub fn cell(&self, ix: usize, iy: usize) -> Option<Cell> {
        (ix < self.nx && iy < self.ny).then(|| self.cells[iy * self.nx + ix])
    }

    /// Centre of cell `(ix, iy)`, m.
    pub fn centre_m(&self, ix: usize, iy: usize) -> [f64; 2] {
        let w = |i: usize, k: usize, n: usize| {
            self.lo_m[i] + (k as f64 + 0.5) / n as f64 * (self.hi_m[i] - self.lo_m[i])
        };
        [w(0, ix, self.nx), w(1, iy, self.ny)]
    }

    /// Cells with samples, with their indices.
    pub fn filled(&self) -> impl Iterator<Item = (usize, usize, Cell)> + '_ {
        self.cells
            .iter()
            .enumerate()
            .filter(|(_, c)| c.count > 0)
            .map(|(i, c)| (i % self.nx, i / self.nx, *c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn near(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12
    }

    #[test]
    fn the_grid_is_a_millimetre_or_120_cells_on_the_long_side() {
        // 60 × 20 mm: 1 mm cells centred on the edges, so 61 × 21 over -0.5..60.5 mm.
        let (lo, hi, nx, ny) = grid([0.0, 0.0], [0.06, 0.02]);
        assert_eq!((nx, ny), (61, 21));
        assert!(
            near(lo, [-0.0005, -0.0005]) && near(hi, [0.0605, 0.0205]),
            "{lo:?} {hi:?}"
        );
        // A 0.5 m line: 119 cells of 4.2 mm and a half one at each end, one across.
        let (lo, hi, nx, ny) = grid([0.0, 0.0], [0.5, 0.0]);
        assert_eq!((nx, ny), (120, 1));
        let cell = 0.5 / 119.0;
        assert!(near(lo, [-cell / 2.0; 2]) && near(hi, [0.5 + cell / 2.0, cell / 2.0]));
        assert_eq!(grid([0.0, 0.0], [0.0, 0.0]).2, 1);
    }

    #[test]
    fn samples_land_in_their_cells_by_hand() {
        // 10 × 2 cells over 0..0.1 × 0..0.02 m: a cell is 10 × 10 mm.
        let mut m = ErrorMap::new([0.0, 0.0], [0.1, 0.02], 10, 2);
        m.push([0.005, 0.005], 1.0);
        m.push([0.009, 0.001], 3.0);
        m.push([0.1, 0.02], 0.5); // the far corner is in the last cell
        m.push([0.2, 0.0], 9.0); // off the grid
        m.push([f64::NAN, 0.0], 9.0);
        m.push([0.05, 0.015], f64::INFINITY);
        let c = m.cell(0, 0).unwrap();
        assert_eq!((c.count, c.max_abs_n, c.mean_abs_n()), (2, 3.0, Some(2.0)));
        assert_eq!(m.cell(9, 1).unwrap().count, 1);
        assert_eq!(m.filled().count(), 2);
        assert_eq!(m.cell(10, 0), None);
        let centre = m.centre_m(9, 1);
        assert!((centre[0] - 0.095).abs() < 1e-12 && (centre[1] - 0.015).abs() < 1e-12);
    }

    #[test]
    fn a_line_gets_a_width() {
        let mut m = ErrorMap::new([0.0, 0.0], [0.08, 0.0], 8, 3);
        m.push([0.04, 0.0], 1.0);
        assert_eq!(m.cell(4, 1).unwrap().count, 1);
        // Nonsense bounds give a small grid round the origin, not a panic.
        let m = ErrorMap::new([f64::NAN, 1.0], [0.0, -1.0], 0, 0);
        assert_eq!(m.size(), (1, 1));
    }

    #[test]
    fn only_pressing_on_the_path_counts() {
        let mut c = Cycle {
            task: TaskState::Running,
            phase: Phase::Tracking,
            f_d_n: 10.0,
            f_e_n: 9.5,
            mode: Mode::Run,
            ..Cycle::default()
        };
        let mut m = ErrorMap::new([0.0, 0.0], [0.01, 0.01], 1, 1);
        m.push_cycle(&c);
        c.task = TaskState::Approach;
        m.push_cycle(&c);
        c.task = TaskState::Running;
        c.phase = Phase::Free;
        m.push_cycle(&c);
        c.phase = Phase::Contact;
        c.mode = Mode::Retract;
        m.push_cycle(&c);
        let cell = m.cell(0, 0).unwrap();
        assert_eq!((cell.count, cell.max_abs_n), (1, 0.5));
    }
}
