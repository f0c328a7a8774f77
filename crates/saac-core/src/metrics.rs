//! Run metrics, computed in one pass over the cycles: the live run and `saac report`
//! on its log feed the same accumulator, so the two reports cannot disagree.

pub mod histogram;
pub mod passes;
pub mod segments;
pub mod settling;
pub mod steady;

use serde::{Deserialize, Serialize};

use crate::cycle::{ControllerKind, Cycle, Faults, Mode, TaskState};
use crate::task::error_map::on_path;
use histogram::Histogram;

/// Loop timing of a run, from the cycles' own timing fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wake-up minus deadline (0 at fast pace).
    pub period_error_p50_us: f64,
    pub period_error_p99_us: f64,
    pub period_error_max_us: f64,
    /// Feedback read to command written.
    pub compute_p50_us: f64,
    pub compute_p99_us: f64,
    pub compute_max_us: f64,
    /// p99 of each stage of the compute time (see `Cycle::read_us`); 0 in reports
    /// written before they were added.
    #[serde(default)]
    pub read_p99_us: f64,
    #[serde(default)]
    pub step_p99_us: f64,
    #[serde(default)]
    pub write_p99_us: f64,
    /// Periods that started more than one period after their deadline.
    pub missed_deadlines: u64,
    /// Periods the log ring dropped.
    pub dropped: u64,
    /// Records the viewer rings dropped.
    pub viewer_dropped: u64,
}

/// A fault and when it was first raised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultRecord {
    pub fault: String,
    pub t_s: f64,
}

/// A controller switch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SwitchRecord {
    pub t_s: f64,
    pub from: ControllerKind,
    pub to: ControllerKind,
}

/// Force-tracking figures of a run (or of a slice of one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub controller: ControllerKind,
    pub duration_s: f64,
    pub cycles: u64,
    /// First contact, from the run's start.
    pub t_contact_s: Option<f64>,
    /// Settling time measured from contact: from then on `|e_f| ≤ band · f_d`.
    pub t_settle_s: Option<f64>,
    /// The same instant measured from the run's start.
    pub t_settle_from_start_s: Option<f64>,
    /// Largest `f_e − f_d` after contact (0 if the force never exceeded the set-point).
    pub overshoot_n: f64,
    pub window_s: [f64; 2],
    /// The run's first period was not the force loop's (the console waits for Start): a
    /// window fixed from t = 0 would catch the wait, so the run has no window figures;
    /// its segments (`metrics::segments`) are its figures.
    #[serde(default)]
    pub waited_for_start: bool,
    /// A polishing task's run: the window is its path (the periods the tool pressed on
    /// it), not `window_s`, which would catch the approach or the lift-off.
    #[serde(default)]
    pub window_on_path: bool,
    /// Periods inside the window.
    pub window_cycles: u64,
    /// Mean of `e_f²` over the window.
    pub mse_n2: Option<f64>,
    pub mean_abs_error_n: Option<f64>,
    pub max_abs_error_n: Option<f64>,
    /// Mean of `e_f = f_d − f_e` with its sign: a steady offset (AC, frozen estimates).
    #[serde(default)]
    pub mean_error_n: Option<f64>,
    /// The same window against the simulator's true contact force (`Cycle::true_f_n`):
    /// what the part felt. `None` on a real cell, and in reports from before it was added.
    #[serde(default)]
    pub true_force: Option<TrueForce>,
    pub k_hat_final: f64,
    pub x_hat_final: f64,
    pub faults: Vec<FaultRecord>,
    pub switches: Vec<SwitchRecord>,
    pub timing: Timing,
    /// One entry per pass of a polishing task (empty without a task).
    #[serde(default)]
    pub passes: Vec<passes::PassMetrics>,
    /// Where the task was at the run's end (`done` when it finished; null without one).
    #[serde(default)]
    pub task_final: Option<TaskState>,
}

impl Metrics {
    /// `10–20 s`, `the path` for a task's run, `none` for a run that waited for Start.
    pub fn window_text(&self) -> String {
        if self.window_on_path {
            "the path".into()
        } else if self.waited_for_start {
            "none (the run waited for Start: see its segments)".into()
        } else {
            format!("{}–{} s", self.window_s[0], self.window_s[1])
        }
    }

    /// `force_limit at 6.000 s, …`, or `none`.
    pub fn faults_text(&self) -> String {
        if self.faults.is_empty() {
            return "none".into();
        }
        let parts: Vec<_> = self
            .faults
            .iter()
            .map(|f| format!("{} at {:.3} s", f.fault, f.t_s))
            .collect();
        parts.join(", ")
    }
}

/// The window's figures against the true force, beside the sensed ones.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrueForce {
    /// Periods of the window with a true force.
    pub periods: u64,
    /// Mean of `(f_d − f_true)²`.
    pub mse_n2: f64,
    pub mean_abs_error_n: f64,
    pub max_abs_error_n: f64,
    /// Mean of `(f_e − f_true)²`: what the sensor added (noise, filter lag, bias), the
    /// floor under the sensed MSE of a law that tracked the true force exactly.
    pub sensor_mse_n2: f64,
}

/// Sums of the force error over a set of periods.
#[derive(Debug, Clone, Copy, Default)]
struct ErrorSums {
    n: u64,
    sum_sq: f64,
    sum_abs: f64,
    sum: f64,
    max_abs: f64,
}

/// The true-force sums of a set of periods: the error, and the sensor's own error.
#[derive(Debug, Clone, Copy, Default)]
struct TrueSums {
    err: ErrorSums,
    sensor: ErrorSums,
}

impl TrueSums {
    fn push(&mut self, c: &Cycle) {
        if c.true_f_n.is_finite() {
            self.err.push(c.f_d_n - c.true_f_n);
            self.sensor.push(c.f_e_n - c.true_f_n);
        }
    }

    fn figures(&self) -> Option<TrueForce> {
        let (e, s) = (&self.err, &self.sensor);
        (e.n > 0).then(|| TrueForce {
            periods: e.n,
            mse_n2: e.sum_sq / e.n as f64,
            mean_abs_error_n: e.sum_abs / e.n as f64,
            max_abs_error_n: e.max_abs,
            sensor_mse_n2: s.sum_sq / s.n.max(1) as f64,
        })
    }
}

impl ErrorSums {
    fn push(&mut self, err_n: f64) {
        // Bad samples (NaN, inf) are faults of their own; they do not poison the statistics.
        if err_n.is_finite() {
            self.n += 1;
            self.sum_sq += err_n * err_n;
            self.sum_abs += err_n.abs();
            self.sum += err_n;
            self.max_abs = self.max_abs.max(err_n.abs());
        }
    }
}

#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    window_s: [f64; 2],
    period_s: f64,
    first: Option<Cycle>,
    last: Option<Cycle>,
    cycles: u64,
    settling: settling::Settling,
    /// |e_f| in the time window, and on a task's path.
    win: ErrorSums,
    path: ErrorSums,
    true_win: TrueSums,
    true_path: TrueSums,
    task_seen: bool,
    faults: Vec<FaultRecord>,
    switches: Vec<SwitchRecord>,
    period_error: Histogram,
    compute: Histogram,
    /// read, step, write (see `Cycle::read_us`).
    stages: [Histogram; 3],
    missed: u64,
    dropped: u64,
    viewer_dropped: u64,
    passes: passes::PassAccumulator,
}

impl MetricsAccumulator {
    pub fn new(window_s: [f64; 2], band_frac: f64, period_s: f64) -> Self {
        MetricsAccumulator {
            window_s,
            period_s,
            first: None,
            last: None,
            cycles: 0,
            settling: settling::Settling::new(band_frac),
            win: ErrorSums::default(),
            path: ErrorSums::default(),
            true_win: TrueSums::default(),
            true_path: TrueSums::default(),
            task_seen: false,
            faults: Vec::new(),
            switches: Vec::new(),
            period_error: Histogram::new(),
            compute: Histogram::new(),
            stages: [Histogram::new(), Histogram::new(), Histogram::new()],
            missed: 0,
            dropped: 0,
            viewer_dropped: 0,
            passes: passes::PassAccumulator::default(),
        }
    }

    pub fn push(&mut self, c: &Cycle) {
        let prev_faults = self.last.map_or(Faults::NONE, |l| l.faults);
        if let Some(l) = self.last {
            if l.controller != c.controller {
                self.switches.push(SwitchRecord {
                    t_s: c.t_s,
                    from: l.controller,
                    to: c.controller,
                });
            }
        }
        for name in c.faults.newly_set(prev_faults).names() {
            if !self.faults.iter().any(|f| f.fault == name) {
                self.faults.push(FaultRecord {
                    fault: name.to_string(),
                    t_s: c.t_s,
                });
            }
        }
        if self.first.is_none() {
            self.first = Some(*c);
        }
        self.last = Some(*c);
        self.cycles += 1;
        self.period_error.push(c.period_error_us);
        self.compute.push(c.compute_us);
        for (h, v) in self.stages.iter_mut().zip([c.read_us, c.step_us, c.write_us]) {
            h.push(v);
        }
        if c.period_error_us > self.period_s * 1e6 {
            self.missed += 1;
        }
        self.dropped = self.dropped.max(c.dropped);
        self.viewer_dropped = self.viewer_dropped.max(c.viewer_dropped);
        self.passes.push(c, self.period_s);

        self.settling.push(c);
        let err_n = c.f_d_n - c.f_e_n;
        // Half a period of slack so that [10, 20] holds both ends of a 5 ms grid.
        let tol = 0.5 * self.period_s;
        if !self.waited_for_start() && c.t_s >= self.window_s[0] - tol && c.t_s <= self.window_s[1] + tol {
            self.win.push(err_n);
            self.true_win.push(c);
        }
        self.task_seen |= c.task != TaskState::None;
        if on_path(c) {
            self.path.push(err_n);
            self.true_path.push(c);
        }
    }

    fn waited_for_start(&self) -> bool {
        self.first.is_some_and(|c| c.mode == Mode::Idle)
    }

    pub fn finish(&self) -> Metrics {
        let st = &self.settling;
        let (w, tw) = if self.task_seen {
            (&self.path, &self.true_path)
        } else {
            (&self.win, &self.true_win)
        };
        let win = |v: f64| (w.n > 0).then_some(v);
        Metrics {
            controller: self.first.map_or(ControllerKind::default(), |c| c.controller),
            duration_s: self.cycles as f64 * self.period_s,
            cycles: self.cycles,
            t_contact_s: st.t_contact_s,
            t_settle_s: st.t_settle_s(),
            t_settle_from_start_s: st.settled_since_s,
            overshoot_n: st.overshoot_n,
            window_s: self.window_s,
            waited_for_start: self.waited_for_start(),
            window_on_path: self.task_seen,
            window_cycles: w.n,
            mse_n2: win(w.sum_sq / w.n.max(1) as f64),
            mean_abs_error_n: win(w.sum_abs / w.n.max(1) as f64),
            max_abs_error_n: win(w.max_abs),
            mean_error_n: win(w.sum / w.n.max(1) as f64),
            true_force: tw.figures(),
            k_hat_final: self.last.map_or(f64::NAN, |c| c.k_hat_n_per_m),
            x_hat_final: self.last.map_or(f64::NAN, |c| c.x_hat_m),
            faults: self.faults.clone(),
            switches: self.switches.clone(),
            timing: Timing {
                period_error_p50_us: self.period_error.quantile_us(0.5),
                period_error_p99_us: self.period_error.quantile_us(0.99),
                period_error_max_us: self.period_error.max_us(),
                compute_p50_us: self.compute.quantile_us(0.5),
                compute_p99_us: self.compute.quantile_us(0.99),
                compute_max_us: self.compute.max_us(),
                read_p99_us: self.stages[0].quantile_us(0.99),
                step_p99_us: self.stages[1].quantile_us(0.99),
                write_p99_us: self.stages[2].quantile_us(0.99),
                missed_deadlines: self.missed,
                dropped: self.dropped,
                viewer_dropped: self.viewer_dropped,
            },
            passes: self.passes.finish(),
            task_final: self.last.filter(|_| self.task_seen).map(|c| c.task),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Phase;

    fn cyc(n: u64, f_e: f64, phase: Phase) -> Cycle {
        Cycle {
            n,
            t_s: n as f64 * 0.5,
            f_d_n: 10.0,
            f_e_n: f_e,
            phase,
            ..Cycle::default()
        }
    }

    #[test]
    fn figures_by_hand() {
        // t:    0    0.5   1.0   1.5   2.0   2.5   3.0
        // f_e:  0    4     11    9.4   10.2  9.8   10.1
        let seq = [
            (0.0, Phase::Free),
            (4.0, Phase::Contact),
            (11.0, Phase::Contact),
            (9.4, Phase::Contact),
            (10.2, Phase::Contact),
            (9.8, Phase::Tracking),
            (10.1, Phase::Tracking),
        ];
        let mut m = MetricsAccumulator::new([2.0, 3.0], 0.05, 0.5);
        for (i, (f, p)) in seq.iter().enumerate() {
            m.push(&cyc(i as u64, *f, *p));
        }
        let r = m.finish();
        assert_eq!(r.cycles, 7);
        assert_eq!(r.duration_s, 3.5);
        assert_eq!(r.t_contact_s, Some(0.5));
        // Last out-of-band sample is 9.4 at 1.5 s; settled from 2.0 s, i.e. 1.5 s after contact.
        assert_eq!(r.t_settle_from_start_s, Some(2.0));
        assert_eq!(r.t_settle_s, Some(1.5));
        assert!((r.overshoot_n - 1.0).abs() < 1e-12);
        // Window [2, 3]: errors −0.2, 0.2, −0.1 → MSE = (0.04 + 0.04 + 0.01)/3 = 0.03.
        assert_eq!(r.window_cycles, 3);
        assert!((r.mse_n2.unwrap() - 0.03).abs() < 1e-12);
        assert!((r.mean_abs_error_n.unwrap() - 0.5 / 3.0).abs() < 1e-12);
        assert!((r.max_abs_error_n.unwrap() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn a_task_run_takes_its_figures_on_the_path_and_not_in_the_lift() {
        use crate::cycle::Mode;
        // (f_e, phase, task): approach, three periods on the path, then the lift-off.
        let seq = [
            (0.0, Phase::Free, TaskState::Approach),
            (9.0, Phase::Tracking, TaskState::Approach),
            (10.4, Phase::Tracking, TaskState::Running),
            (9.9, Phase::Tracking, TaskState::Running),
            (10.2, Phase::Tracking, TaskState::Dwell),
            (3.0, Phase::Contact, TaskState::Lift),
            (0.0, Phase::Free, TaskState::Done),
        ];
        // A time window over the whole run would take the approach and the lift.
        let mut m = MetricsAccumulator::new([0.0, 3.0], 0.05, 0.5);
        for (i, (f, p, t)) in seq.iter().enumerate() {
            m.push(&Cycle {
                task: *t,
                mode: Mode::Run,
                ..cyc(i as u64, *f, *p)
            });
        }
        let r = m.finish();
        assert!(r.window_on_path);
        // On the path: errors −0.4, 0.1, −0.2 → MSE (0.16 + 0.01 + 0.04)/3 = 0.07.
        assert_eq!(r.window_cycles, 3);
        assert!((r.mse_n2.unwrap() - 0.07).abs() < 1e-12);
        assert!((r.max_abs_error_n.unwrap() - 0.4).abs() < 1e-12);
        // In band from 1.0 s (10.4 N: |e_f| 0.4 ≤ 0.5) on; the lift's 3 N and 0 N do not
        // unsettle it.
        assert_eq!(r.t_settle_from_start_s, Some(1.0));
        assert_eq!(r.window_text(), "the path");
        assert_eq!(r.task_final, Some(TaskState::Done));
    }

    #[test]
    fn never_settles_when_the_run_ends_out_of_band() {
        let mut m = MetricsAccumulator::new([0.0, 1.0], 0.05, 0.5);
        m.push(&cyc(0, 0.0, Phase::Free));
        m.push(&cyc(1, 10.0, Phase::Contact));
        m.push(&cyc(2, 12.0, Phase::Contact));
        let r = m.finish();
        assert_eq!(r.t_settle_s, None);
        assert_eq!(m.finish().t_contact_s, Some(0.5));
    }

    #[test]
    fn timing_by_hand() {
        // Period 0.5 s = 500,000 µs: one period 600,000 µs late is a missed deadline.
        let mut m = MetricsAccumulator::new([0.0, 1.0], 0.05, 0.5);
        for (i, (late, comp, dropped)) in [(10.5, 3.5, 0), (20.5, 4.5, 0), (600_000.0, 5.5, 2)]
            .iter()
            .enumerate()
        {
            let mut c = cyc(i as u64, 0.0, Phase::Free);
            c.period_error_us = *late;
            c.compute_us = *comp;
            c.read_us = 0.5 * comp;
            c.step_us = 0.25 * comp;
            c.write_us = 0.125 * comp;
            c.dropped = *dropped;
            m.push(&c);
        }
        let t = m.finish().timing;
        assert_eq!(t.period_error_p50_us, 21.0);
        assert_eq!(t.period_error_max_us, 600_000.0);
        assert_eq!(t.compute_p50_us, 5.0);
        assert_eq!(t.compute_max_us, 5.5);
        // p99 of three values is the largest, as the histogram resolves it.
        assert_eq!(t.read_p99_us, 2.75);
        assert_eq!(t.step_p99_us, 1.375);
        assert_eq!(t.write_p99_us, 0.6875);
        assert_eq!(t.missed_deadlines, 1);
        assert_eq!(t.dropped, 2);
    }

    #[test]
    fn records_faults_and_switches_once() {
        let mut m = MetricsAccumulator::new([0.0, 1.0], 0.05, 0.5);
        let mut c = cyc(0, 0.0, Phase::Free);
        m.push(&c);
        c.n = 1;
        c.t_s = 0.5;
        c.faults = Faults::FORCE_LIMIT;
        c.controller = ControllerKind::Aac;
        m.push(&c);
        c.n = 2;
        c.t_s = 1.0;
        m.push(&c);
        let r = m.finish();
        assert_eq!(
            r.faults,
            vec![FaultRecord {
                fault: "force_limit".into(),
                t_s: 0.5
            }]
        );
        assert_eq!(r.switches.len(), 1);
        assert_eq!(r.controller, ControllerKind::Saac);
    }
}
