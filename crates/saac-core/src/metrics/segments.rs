//! A run cut into segments, fed period by period: the one definition that the console's
//! live panel, its report at quit, the headless report and the review all use.
//!
//! A segment is a stretch of the force loop under one law and one operator force target:
//! it starts at the first period in `Mode::Run` after a period that was not (Start or a
//! resume; a headless run's first period), at a controller switch, and at the first period
//! after an applied `fd` command that changed the target. It ends at the last Run period
//! before the next cut, or before a period out of Run (idle, hold, retract): those periods
//! belong to no segment, since the loop did not drive the arm in them. Neither the
//! set-point ramp nor a task's force schedule cuts: both move `Cycle::f_d_n` period by
//! period, while the operator's command is an event the log keeps (`command fd=V`).
//!
//! Each segment has its own figures, timed from its own start: contact, settling and
//! overshoot (`settling`), and the error over its steady part, the second half of the time
//! it spent settled (`steady`), as the paper's 10–20 s is the second half of its runs (from
//! the settling instant itself the window would still hold the end of the transient). A
//! task's segment takes its error on the path instead.

use serde::{Deserialize, Serialize};

use super::settling::Settling;
use super::steady::SteadyErrors;
use crate::cycle::{ControllerKind, Cycle, Mode, TaskState};
use crate::task::error_map::on_path;

/// What started a segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Cause {
    /// The loop started or resumed (a headless run: its first period).
    Start,
    /// A switch to this controller.
    Switch(ControllerKind),
    /// The operator's new force target, N.
    SetPoint(f64),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub cause: Cause,
    pub controller: ControllerKind,
    /// Range of the periods fed to the segmenter (the run's cycles), `[start, end)`.
    pub start: usize,
    pub end: usize,
    pub t0_s: f64,
    pub t1_s: f64,
    /// Contact time from the segment's start (0 if it began in contact).
    pub t_contact_s: Option<f64>,
    /// Settling time from the segment's first contact.
    pub t_settle_s: Option<f64>,
    pub overshoot_n: f64,
    /// Steady window: the second half of `[settled, end]`; absent if it never settled.
    pub steady_s: Option<[f64; 2]>,
    /// A polishing task's segment: its error figures are over the periods on the path.
    pub on_path: bool,
    pub mse_n2: Option<f64>,
    pub max_abs_error_n: Option<f64>,
}

/// The segment under way.
#[derive(Debug, Clone)]
struct Open {
    cause: Cause,
    controller: ControllerKind,
    start: usize,
    t0_s: f64,
    t1_s: f64,
    settling: Settling,
    steady: SteadyErrors,
    task_seen: bool,
    path_n: u64,
    path_sum_sq: f64,
    path_max: f64,
}

/// The steady window takes a period this close to its start, in periods: just under
/// half, so that a period lying on the window's start counts and one half a period before
/// it does not, whatever the rounding.
const SLACK_PERIODS: f64 = 0.499;

#[derive(Debug, Clone)]
pub struct Segmenter {
    band_frac: f64,
    period_s: f64,
    /// The operator's force target, as the profile set it and the `fd` commands changed it.
    target_n: f64,
    /// The target changed since the last period: the next Run period cuts.
    new_target: bool,
    fed: usize,
    open: Option<Open>,
    done: Vec<Segment>,
}

impl Segmenter {
    /// `f_d_n`: the profile's force target (a command to the same value does not cut).
    pub fn new(band_frac: f64, period_s: f64, f_d_n: f64) -> Self {
        Segmenter {
            band_frac,
            period_s,
            target_n: f_d_n,
            new_target: false,
            fed: 0,
            open: None,
            done: Vec::new(),
        }
    }

    /// An applied `fd` command; it takes effect from the next period fed.
    pub fn set_point(&mut self, f_d_n: f64) {
        // Bitwise, so that a NaN target (unknown) is changed by any command.
        if f_d_n.to_bits() != self.target_n.to_bits() {
            self.target_n = f_d_n;
            self.new_target = true;
        }
    }

    pub fn push(&mut self, c: &Cycle) {
        let index = self.fed;
        self.fed += 1;
        let new_target = std::mem::take(&mut self.new_target);
        if c.mode != Mode::Run {
            self.close();
            return;
        }
        let cause = match &self.open {
            None => Some(Cause::Start),
            Some(o) if o.controller != c.controller => Some(Cause::Switch(c.controller)),
            Some(_) if new_target => Some(Cause::SetPoint(self.target_n)),
            Some(_) => None,
        };
        if let Some(cause) = cause {
            self.close();
            self.open = Some(Open {
                cause,
                controller: c.controller,
                start: index,
                t0_s: c.t_s,
                t1_s: c.t_s,
                settling: Settling::new(self.band_frac),
                steady: SteadyErrors::default(),
                task_seen: false,
                path_n: 0,
                path_sum_sq: 0.0,
                path_max: 0.0,
            });
        }
        let slack_s = SLACK_PERIODS * self.period_s;
        if let Some(o) = self.open.as_mut() {
            o.push(c, slack_s);
        }
    }

    fn close(&mut self) {
        if let Some(o) = self.open.take() {
            self.done
                .push(o.segment(self.fed - 1, SLACK_PERIODS * self.period_s));
        }
    }

    /// The segment under way, with its figures so far (`None` outside the loop).
    pub fn current(&self) -> Option<Segment> {
        let o = self.open.as_ref()?;
        Some(o.segment(self.fed, SLACK_PERIODS * self.period_s))
    }

    /// Contact, settling and overshoot of the segment under way, without the steady
    /// window's pass over its periods (for a live view, many times a second).
    pub fn open_settling(&self) -> Option<(Cause, f64, Settling)> {
        let o = self.open.as_ref()?;
        Some((o.cause, o.t0_s, o.settling))
    }

    /// The segments closed so far.
    pub fn closed(&self) -> &[Segment] {
        &self.done
    }

    /// Every segment, the one under way ending at the last period fed.
    pub fn finish(&self) -> Vec<Segment> {
        let mut all = self.done.clone();
        all.extend(self.current());
        all
    }
}

impl Open {
    fn push(&mut self, c: &Cycle, slack_s: f64) {
        let before = self.settling.settled_since_s;
        self.settling.push(c);
        let err_n = c.f_d_n - c.f_e_n;
        match self.settling.settled_since_s {
            Some(s) if before != Some(s) => {
                self.steady.restart(s);
                self.steady.push(c.t_s, err_n, slack_s);
            }
            Some(_) => self.steady.push(c.t_s, err_n, slack_s),
            None => self.steady.clear(),
        }
        self.task_seen |= c.task != TaskState::None;
        if on_path(c) && err_n.is_finite() {
            self.path_n += 1;
            self.path_sum_sq += err_n * err_n;
            self.path_max = self.path_max.max(err_n.abs());
        }
        self.t1_s = c.t_s;
    }

    /// The segment's figures; `end` is one past its last period.
    fn segment(&self, end: usize, slack_s: f64) -> Segment {
        let st = &self.settling;
        let (steady_s, mse_n2, max_abs_error_n) = if self.task_seen {
            let n = self.path_n;
            (
                None,
                (n > 0).then(|| self.path_sum_sq / n as f64),
                (n > 0).then_some(self.path_max),
            )
        } else if st.settled_since_s.is_some() {
            let w = self.steady.figures(self.t1_s, slack_s);
            (Some(w.window_s), w.mse_n2, w.max_abs_error_n)
        } else {
            (None, None, None)
        };
        Segment {
            cause: self.cause,
            controller: self.controller,
            start: self.start,
            end,
            t0_s: self.t0_s,
            t1_s: self.t1_s,
            t_contact_s: st.t_contact_s.map(|t| t - self.t0_s),
            t_settle_s: st.t_settle_s(),
            overshoot_n: st.overshoot_n,
            steady_s,
            on_path: self.task_seen,
            mse_n2,
            max_abs_error_n,
        }
    }
}

/// The force target of a logged event, if it is an applied `fd` command
/// (`EventKind::Command { name: "fd", .. }`, written as `command fd=V`).
pub fn logged_set_point(name: &str, message: &str) -> Option<f64> {
    if name != "command" {
        return None;
    }
    message.strip_prefix("command fd=")?.parse().ok()
}

/// The segments of a whole run: its cycles, and the applied `fd` commands as
/// `(index of the period they took effect in, target N)`, in order.
pub fn of_run(
    cycles: &[Cycle],
    set_points: &[(usize, f64)],
    band_frac: f64,
    period_s: f64,
    f_d_n: f64,
) -> Vec<Segment> {
    let mut seg = Segmenter::new(band_frac, period_s, f_d_n);
    let mut next = set_points.iter().peekable();
    for (i, c) in cycles.iter().enumerate() {
        while let Some((_, f)) = next.next_if(|(at, _)| *at <= i) {
            seg.set_point(*f);
        }
        seg.push(c);
    }
    seg.finish()
}

#[cfg(test)]
mod tests;
