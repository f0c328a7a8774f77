//! Transits: straight-line, time-optimal, jerk-limited moves of the tool tip between poses in free
//! space (before and after a task), which an operator hold can stop within the limits.
//!
//! Each leg is a 1-DOF Ruckig profile s(t) along the leg's line, so the path stays on the segment by
//! construction. Single DOF on purpose: rsruckig 3.0.1's multi-DOF stops with Time/Phase
//! synchronisation can exceed the jerk limit. The module knows nothing about robots: points are in
//! metres, in whatever frame the caller uses.
//!
//! All storage (Ruckig's calculators and trajectories for MAX_LEGS legs) is allocated in `empty` (or
//! `plan`); after that, `replan`, `step`, `stop` and the queries allocate nothing, so that the control
//! loop can plan a new transit at any point of a run (e.g. home from wherever an aborted task left the
//! tip).

use std::cell::RefCell;

use rsruckig::prelude::*;

#[cfg(test)]
mod tests;

/// Most legs in one transit (up to a clearance height, across, down).
pub const MAX_LEGS: usize = 3;

/// Relative slack on Ruckig's own rounding when a new profile is checked against the limits.
const LIMIT_SLACK: f64 = 1e-9;

type Otg = Ruckig<1, ThrowErrorHandler>;

/// Limits of the tool tip's motion along a straight leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub speed_m_per_s: f64,
    pub accel_m_per_s2: f64,
    pub jerk_m_per_s3: f64,
}

impl Limits {
    /// Ruckig takes zero limits as "conflict" and infinite ones as "no limit": neither is a limit here.
    fn check(&self) -> Result<(), TransitError> {
        let named = [
            ("speed_m_per_s", self.speed_m_per_s),
            ("accel_m_per_s2", self.accel_m_per_s2),
            ("jerk_m_per_s3", self.jerk_m_per_s3),
        ];
        for (name, value) in named {
            if !(value > 0.0 && value.is_finite()) {
                return Err(TransitError::Limit { name, value });
            }
        }
        Ok(())
    }
}

/// Why a transit could not be planned. `Copy`, no heap data: `replan` returns it on the control thread.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TransitError {
    #[error("a transit needs at least 2 points, got {0}")]
    TooFewPoints(usize),
    #[error("{points} points make {} legs; a transit has at most {MAX_LEGS}", points - 1)]
    TooManyLegs { points: usize },
    #[error("point {index} is not finite: {point:?}")]
    Point { index: usize, point: [f64; 3] },
    #[error("limit {name} must be > 0 and finite, got {value:?}")]
    Limit { name: &'static str, value: f64 },
    #[error("period_s must be > 0 and finite, got {0:?}")]
    Period(f64),
    #[error("leg {leg} is {length_m:?} m long: its length is not finite")]
    Length { leg: usize, length_m: f64 },
    #[error("leg {leg} ({length_m:?} m): Ruckig could not plan it: {reason}")]
    Planner {
        leg: usize,
        length_m: f64,
        reason: &'static str,
    },
    #[error(
        "leg {leg} ({length_m:?} m): Ruckig could not plan it: its profile ends at {end_m:?} m after \
         {duration_s:?} s"
    )]
    Ends {
        leg: usize,
        length_m: f64,
        end_m: f64,
        duration_s: f64,
    },
}

/// The commanded state of the tip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Where the tip is commanded to be.
    pub p_m: [f64; 3],
    /// Its velocity vector.
    pub v_m_per_s: [f64; 3],
    /// Velocity along the leg's direction, signed (≥ 0 in practice: a leg never reverses).
    pub speed_m_per_s: f64,
    /// Acceleration along the leg's direction, signed.
    pub accel_m_per_s2: f64,
    /// Jerk along the leg's direction, signed.
    pub jerk_m_per_s3: f64,
    /// The leg, by its first point: it runs from `points[leg]` to `points[leg + 1]` of the points given
    /// to `plan` or `replan` (0 for a zero-length plan).
    pub leg: usize,
    /// At rest for good: the end of the plan, or the rest point of a stop.
    pub done: bool,
}

/// The 1-DOF state along a leg: s from the leg's start.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Along {
    s_m: f64,
    v_m_per_s: f64,
    a_m_per_s2: f64,
    j_m_per_s3: f64,
}

impl Along {
    fn at_rest(s_m: f64) -> Along {
        Along {
            s_m,
            ..Along::default()
        }
    }
}

/// One straight leg from `from_m` to `to_m`, rest to rest: the position is from + dir·s(t), with s(t) a
/// 1-DOF time-optimal jerk-limited profile (Ruckig) from 0 to the leg's length.
#[derive(Debug, Clone)]
pub struct Leg {
    /// Its first point's index in the points given to `plan` or `replan`.
    index: usize,
    from_m: [f64; 3],
    to_m: [f64; 3],
    dir: [f64; 3],
    length_m: f64,
    start_s: f64,
    traj: Trajectory<1>,
}

impl Leg {
    /// A slot for `replan` to plan into: the trajectory's storage is what `empty` allocates.
    fn unplanned() -> Leg {
        Leg {
            index: 0,
            from_m: [0.0; 3],
            to_m: [0.0; 3],
            dir: [0.0; 3],
            length_m: 0.0,
            start_s: 0.0,
            traj: Trajectory::new(None),
        }
    }

    /// It runs from `points[index]` to `points[index + 1]` of the points given to `plan` or `replan`.
    pub fn index(&self) -> usize {
        self.index
    }
    pub fn from_m(&self) -> [f64; 3] {
        self.from_m
    }
    pub fn to_m(&self) -> [f64; 3] {
        self.to_m
    }
    pub fn length_m(&self) -> f64 {
        self.length_m
    }
    /// Time from the transit's start at which this leg starts.
    pub fn start_s(&self) -> f64 {
        self.start_s
    }
    pub fn duration_s(&self) -> f64 {
        self.traj.get_duration()
    }

    /// The point at `s_m` along the leg, as a lerp: exactly `from_m` at 0 and exactly `to_m` at the length
    /// (from + dir·s would miss `to_m` by rounding).
    fn point(&self, s_m: f64) -> [f64; 3] {
        let u = (s_m / self.length_m).clamp(0.0, 1.0);
        std::array::from_fn(|i| self.from_m[i] * (1.0 - u) + self.to_m[i] * u)
    }

    /// The planned state `tau_s` after the leg's start; exactly at the end (at rest) from its duration on.
    fn along(&self, tau_s: f64) -> Along {
        if tau_s >= self.duration_s() {
            return Along::at_rest(self.length_m);
        }
        eval(&self.traj, tau_s)
    }

    fn sample(&self, st: Along, done: bool) -> Sample {
        Sample {
            p_m: self.point(st.s_m),
            v_m_per_s: self.dir.map(|d| d * st.v_m_per_s),
            speed_m_per_s: st.v_m_per_s,
            accel_m_per_s2: st.a_m_per_s2,
            jerk_m_per_s3: st.j_m_per_s3,
            leg: self.index,
            done,
        }
    }
}

/// What `step` is doing (`leg`s are slots in `Transit::legs`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    /// Following the plan.
    Plan,
    /// Playing the stop profile, started at period `k0` from `s0_m` on `leg`.
    Stopping { leg: usize, k0: u64, s0_m: f64 },
    /// A stop whose profile Ruckig refused (never seen): finish the current leg instead, which is also
    /// rest to rest on its line within the limits, only later.
    ToLegEnd { leg: usize },
    /// At rest for good at `s_m` on `leg` (the plan's end or a stop's rest point).
    Rest { leg: usize, s_m: f64 },
}

/// Ruckig's velocity interface set up for stops: its own instance and input, so that computing a stop
/// never disturbs the plan, and nothing is allocated after construction.
#[derive(Debug, Clone)]
struct StopCalc {
    otg: Otg,
    input: InputParameter<1>,
}

impl StopCalc {
    fn new(limits: &Limits, period_s: f64) -> StopCalc {
        let mut input = limited_input(limits);
        input.control_interface = ControlInterface::Velocity;
        StopCalc {
            otg: Otg::new(None, period_s),
            input,
        }
    }

    /// The time-optimal stop from `v`, `a` (at s = 0) into `traj`: false if Ruckig fails (on either of
    /// its two channels) or its profile breaks the limits.
    fn plan(&mut self, v_m_per_s: f64, a_m_per_s2: f64, limits: &Limits, traj: &mut Trajectory<1>) -> bool {
        // Ruckig does not check the current state on the velocity interface: NaN would come back as NaN.
        if !(v_m_per_s.is_finite() && a_m_per_s2.is_finite()) {
            return false;
        }
        self.input.current_position[0] = 0.0;
        self.input.current_velocity[0] = v_m_per_s;
        self.input.current_acceleration[0] = a_m_per_s2;
        let ok = matches!(
            self.otg.calculate(&self.input, traj),
            Ok(RuckigResult::Working | RuckigResult::Finished)
        );
        ok && within_limits(traj, limits, false) && eval_end(traj).s_m.is_finite()
    }
}

/// A stop calculator and the trajectory it writes for `stopping_distance_m`, which takes `&self`.
#[derive(Debug, Clone)]
struct Probe {
    calc: StopCalc,
    traj: Trajectory<1>,
}

/// Ruckig's position interface set up for legs, rest to rest from s = 0: kept in the transit so that
/// `replan` reuses it.
#[derive(Debug, Clone)]
struct LegCalc {
    otg: Otg,
    input: InputParameter<1>,
}

/// A transit: up to MAX_LEGS legs played one after the other (e.g. up to a clearance height, across,
/// down), fixed-size storage, no allocation after `empty` or `plan`.
#[derive(Debug, Clone)]
pub struct Transit {
    limits: Limits,
    period_s: f64,
    /// Slots for MAX_LEGS legs, allocated once; the first `n_legs` are the plan.
    legs: [Leg; MAX_LEGS],
    n_legs: usize,
    /// Where the tip rests when there are no legs (all points equal, `empty`, a failed `replan`).
    start_m: [f64; 3],
    total_length_m: f64,
    duration_s: f64,
    /// Periods stepped so far; time is k·period (no drift from summing).
    k: u64,
    mode: Mode,
    /// `stop` has taken effect (sticky, for `is_stopped`).
    stopped: bool,
    /// The leg and state of the last commanded sample: what a stop starts from.
    leg: usize,
    now: Along,
    /// While stopping: the last sample's position along the stop profile (from its start).
    stop_s_m: f64,
    leg_calc: LegCalc,
    stop_calc: StopCalc,
    stop_traj: Trajectory<1>,
    /// Behind a RefCell so that `stopping_distance_m` can take `&self`; borrowed only inside that
    /// method, never across a call out.
    probe: RefCell<Probe>,
}

impl Transit {
    /// A transit with no legs, done at once and resting at the origin [0, 0, 0], with the storage for
    /// MAX_LEGS legs: everything `replan` needs. Refuses limits that are zero, negative or not finite, and
    /// a period that is not > 0 and finite. Allocates (call it before a run).
    pub fn empty(limits: Limits, period_s: f64) -> Result<Transit, TransitError> {
        limits.check()?;
        if !(period_s > 0.0 && period_s.is_finite()) {
            return Err(TransitError::Period(period_s));
        }
        let probe = Probe {
            calc: StopCalc::new(&limits, period_s),
            traj: Trajectory::new(None),
        };
        Ok(Transit {
            limits,
            period_s,
            legs: std::array::from_fn(|_| Leg::unplanned()),
            n_legs: 0,
            start_m: [0.0; 3],
            total_length_m: 0.0,
            duration_s: 0.0,
            k: 0,
            mode: Mode::Rest { leg: 0, s_m: 0.0 },
            stopped: false,
            leg: 0,
            now: Along::default(),
            stop_s_m: 0.0,
            leg_calc: LegCalc {
                otg: Otg::new(None, period_s),
                input: limited_input(&limits),
            },
            stop_calc: StopCalc::new(&limits, period_s),
            stop_traj: Trajectory::new(None),
            probe: RefCell::new(probe),
        })
    }

    /// Plan through `points` (2 to MAX_LEGS+1 points; consecutive equal points are skipped as zero-length
    /// legs). Refuses non-finite points, limits that are zero, negative or not finite, more legs than
    /// MAX_LEGS, a period that is not > 0 and finite. Allocates (call it before a run): it is `empty`
    /// then `replan`.
    pub fn plan(points: &[[f64; 3]], limits: Limits, period_s: f64) -> Result<Transit, TransitError> {
        // Points first: bad points and bad limits together report the points, as they always have.
        check_points(points)?;
        let mut transit = Transit::empty(limits, period_s)?;
        transit.replan(points)?;
        Ok(transit)
    }

    /// Plan through `points` in place, as `plan` would with this transit's limits and period (the same
    /// checks, the same legs bit for bit), and start it afresh: period 0, not stopping, not stopped.
    /// No allocation, on success or failure, whatever the state (but see Ruckig's refusal below).
    ///
    /// The new plan replaces the old one at once and starts at `points[0]` at rest: continuity is the
    /// caller's. Start from `position_m()` once `is_done()` (`replan_is_continuous` says so), e.g. after a
    /// stop; called while the tip moves, the commanded velocity drops to 0 in one period.
    ///
    /// On failure the transit rests (done, no legs, not stopped) at the position it last commanded,
    /// whatever the points: it never keeps half a plan, nor the old one (so, called while the tip moves, a
    /// failure too drops the commanded velocity to 0 in one period). Ruckig refuses legs that pass the
    /// checks only far from any tool's scale (e.g. legs of 2e8 or 1e12 m at 0.25 m/s, 1 m/s², 5 m/s³;
    /// none of 3e6 random legs of 1e-12 to 100 m at 1e-6 to 100 m/s, 1e-6 to 1e4 m/s², 1e-6 to 1e6
    /// m/s³), and that refusal allocates inside rsruckig, which formats its message (dropped here)
    /// before it returns.
    pub fn replan(&mut self, points: &[[f64; 3]]) -> Result<(), TransitError> {
        let here_m = self.position_m();
        let planned = self.plan_legs(points);
        if planned.is_err() {
            self.rest_here(here_m);
        }
        planned
    }

    /// Plan the legs into the slots and restart; on Err the slots are left half-written (`replan` rests).
    fn plan_legs(&mut self, points: &[[f64; 3]]) -> Result<(), TransitError> {
        check_points(points)?;
        let (mut n_legs, mut start_s, mut total_length_m) = (0, 0.0, 0.0);
        for (i, w) in points.windows(2).enumerate() {
            if w[0] == w[1] {
                continue;
            }
            // Always a slot: check_points lets through at most MAX_LEGS legs.
            let Some(leg) = self.legs.get_mut(n_legs) else {
                return Err(TransitError::TooManyLegs { points: points.len() });
            };
            self.leg_calc.plan(leg, &self.limits, i, [w[0], w[1]], start_s)?;
            start_s += leg.duration_s();
            total_length_m += leg.length_m;
            n_legs += 1;
        }
        self.start_m = points[0];
        self.total_length_m = total_length_m;
        self.duration_s = start_s;
        self.restart(n_legs);
        Ok(())
    }

    /// The position last commanded (by `step`; the plan's start before the first step): where a new plan
    /// should start.
    pub fn position_m(&self) -> [f64; 3] {
        self.sample(self.leg, self.now, false).p_m
    }

    /// Whether `replan` through points starting at `first_m` keeps the commanded p, v and a continuous:
    /// the tip is at rest for good and `first_m` is exactly the position it last commanded.
    pub fn replan_is_continuous(&self, first_m: [f64; 3]) -> bool {
        self.is_done() && self.position_m() == first_m
    }

    /// Drop the plan and rest at `p_m` at once (done, no legs, period 0, not stopped), as a failed
    /// `replan` does at the last commanded position. Refuses a point that is not finite, changing nothing.
    /// No allocation.
    pub fn rest_at(&mut self, p_m: [f64; 3]) -> Result<(), TransitError> {
        if !p_m.iter().all(|x| x.is_finite()) {
            return Err(TransitError::Point { index: 0, point: p_m });
        }
        self.rest_here(p_m);
        Ok(())
    }

    fn rest_here(&mut self, p_m: [f64; 3]) {
        self.start_m = p_m;
        self.total_length_m = 0.0;
        self.duration_s = 0.0;
        self.restart(0);
    }

    /// Play the first `n_legs` slots from period 0 (at rest for good at `start_m` if there are none).
    fn restart(&mut self, n_legs: usize) {
        self.n_legs = n_legs;
        self.k = 0;
        self.mode = if n_legs == 0 {
            Mode::Rest { leg: 0, s_m: 0.0 }
        } else {
            Mode::Plan
        };
        self.stopped = false;
        self.leg = 0;
        self.now = Along::default();
        self.stop_s_m = 0.0;
    }

    /// Of the whole plan, as planned (a stop does not change it).
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }
    pub fn limits(&self) -> Limits {
        self.limits
    }
    pub fn period_s(&self) -> f64 {
        self.period_s
    }
    /// The planned legs, zero-length ones left out.
    pub fn legs(&self) -> impl Iterator<Item = &Leg> {
        self.legs.iter().take(self.n_legs)
    }

    /// The planned state at time `t_s` from the start (for pre-flight checks, plots), whatever `step` and
    /// `stop` have done: clamps t to [0, duration] (NaN counts as 0).
    pub fn at(&self, t_s: f64) -> Sample {
        let t_s = if t_s.is_nan() {
            0.0
        } else {
            t_s.clamp(0.0, self.duration_s)
        };
        let (leg, st) = self.planned(t_s);
        self.sample(leg, st, t_s >= self.duration_s)
    }

    /// Advance one period and return the new commanded state. No allocation, no panic, whatever the state.
    pub fn step(&mut self) -> Sample {
        if let Mode::Rest { leg, s_m } = self.mode {
            return self.sample(leg, Along::at_rest(s_m), true);
        }
        self.k = self.k.saturating_add(1);
        let (leg, st, done) = self.advance();
        // At rest exactly: no leftover rounding in v, a, j.
        let st = if done { Along::at_rest(st.s_m) } else { st };
        if done {
            self.mode = Mode::Rest { leg, s_m: st.s_m };
        }
        self.leg = leg;
        self.now = st;
        self.sample(leg, st, done)
    }

    /// The leg and state at the current period, and whether it is at rest for good.
    fn advance(&mut self) -> (usize, Along, bool) {
        let t_s = self.elapsed_s();
        match self.mode {
            Mode::Plan => {
                let (leg, st) = self.planned(t_s);
                (leg, st, t_s >= self.duration_s)
            }
            Mode::Stopping { leg, k0, s0_m } => {
                let tau_s = self.k.saturating_sub(k0) as f64 * self.period_s;
                let done = tau_s >= self.stop_traj.get_duration();
                let st = if done {
                    eval_end(&self.stop_traj)
                } else {
                    eval(&self.stop_traj, tau_s)
                };
                self.stop_s_m = st.s_m;
                (
                    leg,
                    Along {
                        s_m: s0_m + st.s_m,
                        ..st
                    },
                    done,
                )
            }
            Mode::ToLegEnd { leg } => match self.leg_ref(leg) {
                Some(l) => {
                    let tau_s = t_s - l.start_s;
                    (leg, l.along(tau_s), tau_s >= l.duration_s())
                }
                None => (leg, self.now, true),
            },
            Mode::Rest { leg, s_m } => (leg, Along::at_rest(s_m), true),
        }
    }

    /// From now on, bring the tip to rest on the current leg (on its straight line) as fast as the accel
    /// and jerk limits allow: Ruckig's velocity interface, target velocity and acceleration 0, from the
    /// last commanded state, so no jump in position, and continuous velocity and acceleration.
    /// Idempotent, and a no-op once done. No allocation.
    pub fn stop(&mut self) {
        if self.mode != Mode::Plan {
            return;
        }
        let (v, a) = (self.now.v_m_per_s, self.now.a_m_per_s2);
        let planned = self.stop_calc.plan(v, a, &self.limits, &mut self.stop_traj);
        self.stop_s_m = 0.0;
        self.mode = if planned {
            Mode::Stopping {
                leg: self.leg,
                k0: self.k,
                s0_m: self.now.s_m,
            }
        } else {
            Mode::ToLegEnd { leg: self.leg }
        };
        self.stopped = true;
    }

    /// The distance (m, ≥ 0) the tip will still travel if `stop` were called now (or, once stopping,
    /// until it rests), from the same stop profile `stop` plays. No allocation.
    pub fn stopping_distance_m(&self) -> f64 {
        match self.mode {
            Mode::Rest { .. } => 0.0,
            Mode::Stopping { .. } => (eval_end(&self.stop_traj).s_m - self.stop_s_m).abs(),
            Mode::ToLegEnd { .. } => self.left_on_leg_m(),
            Mode::Plan => {
                // Err is unreachable (no borrow outlives this method); if it were not: unknown, so "far".
                let Ok(mut probe) = self.probe.try_borrow_mut() else {
                    return f64::INFINITY;
                };
                let Probe { calc, traj } = &mut *probe;
                if calc.plan(self.now.v_m_per_s, self.now.a_m_per_s2, &self.limits, traj) {
                    eval_end(traj).s_m.abs()
                } else {
                    self.left_on_leg_m()
                }
            }
        }
    }

    /// At rest for good: the plan's end reached, or a stop's rest point.
    pub fn is_done(&self) -> bool {
        matches!(self.mode, Mode::Rest { .. })
    }
    /// A stop is under way: `stop` took effect and the tip is not yet at rest.
    pub fn is_stopping(&self) -> bool {
        matches!(self.mode, Mode::Stopping { .. } | Mode::ToLegEnd { .. })
    }
    /// Brought to rest by `stop` rather than by the plan's end (the tip may still be at the end point
    /// if stopped in the plan's last moments: see `progress`).
    pub fn is_stopped(&self) -> bool {
        self.stopped && self.is_done()
    }

    /// 0 at the start, 1 at the end, by path length done (for a progress bar); 1 for a zero-length plan.
    pub fn progress(&self) -> f64 {
        if self.total_length_m <= 0.0 {
            return 1.0;
        }
        let before_m: f64 = self.legs().take(self.leg).map(|l| l.length_m).sum();
        ((before_m + self.now.s_m) / self.total_length_m).clamp(0.0, 1.0)
    }

    /// Time since the start: periods stepped × period (it stops counting once done).
    pub fn elapsed_s(&self) -> f64 {
        self.k as f64 * self.period_s
    }

    fn leg_ref(&self, leg: usize) -> Option<&Leg> {
        self.legs.get(..self.n_legs).and_then(|legs| legs.get(leg))
    }

    fn left_on_leg_m(&self) -> f64 {
        self.leg_ref(self.leg)
            .map_or(0.0, |l| (l.length_m - self.now.s_m).max(0.0))
    }

    /// The planned leg and state at `t_s` (in [0, duration]); the last leg's end from its end on.
    fn planned(&self, t_s: f64) -> (usize, Along) {
        let mut end = (0, Along::default());
        for (i, leg) in self.legs().enumerate() {
            let tau_s = t_s - leg.start_s;
            if tau_s < leg.duration_s() {
                return (i, leg.along(tau_s.max(0.0)));
            }
            end = (i, Along::at_rest(leg.length_m));
        }
        end
    }

    fn sample(&self, leg: usize, st: Along, done: bool) -> Sample {
        match self.leg_ref(leg) {
            Some(l) => l.sample(st, done),
            None => Sample {
                p_m: self.start_m,
                v_m_per_s: [0.0; 3],
                speed_m_per_s: 0.0,
                accel_m_per_s2: 0.0,
                jerk_m_per_s3: 0.0,
                leg: 0,
                done,
            },
        }
    }
}

fn check_points(points: &[[f64; 3]]) -> Result<(), TransitError> {
    if points.len() < 2 {
        return Err(TransitError::TooFewPoints(points.len()));
    }
    if points.len() > MAX_LEGS + 1 {
        return Err(TransitError::TooManyLegs { points: points.len() });
    }
    match points.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        Some(index) => Err(TransitError::Point {
            index,
            point: points[index],
        }),
        None => Ok(()),
    }
}

/// Ruckig's input for one DOF with these limits. `Synchronization::None`: with one DOF there is nothing
/// to synchronise, and it keeps clear of rsruckig 3.0.1's synchronised-stop bug.
fn limited_input(limits: &Limits) -> InputParameter<1> {
    let mut input = InputParameter::<1>::new(None);
    input.synchronization = Synchronization::None;
    input.max_velocity[0] = limits.speed_m_per_s;
    input.max_acceleration[0] = limits.accel_m_per_s2;
    input.max_jerk[0] = limits.jerk_m_per_s3;
    input
}

impl LegCalc {
    /// Plan leg `index` (its index among the points, for messages) from `ends[0]` to `ends[1]`, rest to
    /// rest, into `leg`'s storage (left half-written on Err).
    fn plan(
        &mut self,
        leg: &mut Leg,
        limits: &Limits,
        index: usize,
        ends: [[f64; 3]; 2],
        start_s: f64,
    ) -> Result<(), TransitError> {
        let [from_m, to_m] = ends;
        let d: [f64; 3] = std::array::from_fn(|i| to_m[i] - from_m[i]);
        // hypot: no overflow or underflow of the squares for far or very close points.
        let length_m = d[0].hypot(d[1]).hypot(d[2]);
        if !(length_m.is_finite() && length_m > 0.0) {
            return Err(TransitError::Length { leg: index, length_m });
        }
        let fail = |reason: &'static str| TransitError::Planner {
            leg: index,
            length_m,
            reason,
        };
        self.input.current_position[0] = 0.0;
        self.input.target_position[0] = length_m;
        match self.otg.calculate(&self.input, &mut leg.traj) {
            Ok(RuckigResult::Working | RuckigResult::Finished) => {}
            Ok(code) => return Err(fail(result_reason(&code))),
            Err(e) => return Err(fail(ruckig_reason(&e))),
        }
        let duration_s = leg.traj.get_duration();
        let end_m = eval_end(&leg.traj).s_m;
        if !(duration_s.is_finite() && (end_m - length_m).abs() <= 1e-9 * length_m.max(1.0)) {
            return Err(TransitError::Ends {
                leg: index,
                length_m,
                end_m,
                duration_s,
            });
        }
        if !within_limits(&leg.traj, limits, true) {
            return Err(fail("its profile exceeds the limits"));
        }
        leg.index = index;
        leg.from_m = from_m;
        leg.to_m = to_m;
        leg.dir = d.map(|x| x / length_m);
        leg.length_m = length_m;
        leg.start_s = start_s;
        Ok(())
    }
}

/// `plan`'s message for a negative result, as `{code:?}` shows it, without formatting (with
/// ThrowErrorHandler a 1-DOF calculation reports its errors as Err: this is a safety net).
fn result_reason(code: &RuckigResult) -> &'static str {
    match code {
        RuckigResult::Working => "result Working",
        RuckigResult::Finished => "result Finished",
        RuckigResult::Error => "result Error",
        RuckigResult::ErrorInvalidInput => "result ErrorInvalidInput",
        RuckigResult::ErrorTrajectoryDuration => "result ErrorTrajectoryDuration",
        RuckigResult::ErrorPositionalLimits => "result ErrorPositionalLimits",
        RuckigResult::ErrorZeroLimits => "result ErrorZeroLimits",
        RuckigResult::ErrorExecutionTimeCalculation => "result ErrorExecutionTimeCalculation",
        RuckigResult::ErrorSynchronizationCalculation => "result ErrorSynchronizationCalculation",
    }
}

/// Ruckig's message cut before the dump of its input, as a static string: the error must carry no heap
/// data, and reading its String does not allocate. "error in step 1" is the only error a 1-DOF
/// rest-to-rest leg with checked limits can reach (no position limits, no zero limits, and one DOF
/// returns before synchronisation and step 2).
fn ruckig_reason(e: &RuckigError) -> &'static str {
    match e {
        RuckigError::CalculatorError(m) if m.starts_with("error in step 1") => {
            "Calculator error: error in step 1, dof: 0"
        }
        RuckigError::CalculatorError(_) => "Calculator error",
        RuckigError::ValidationError(_) => "Validation error",
    }
}

/// Every phase of a new profile is within the limits (checked, not trusted: rsruckig 3.0.1 has let
/// jerk through before). Acceleration is linear within a phase and velocity peaks where it is 0, at a
/// phase boundary for a rest-to-rest leg, so the boundaries suffice. Speed only for legs: the velocity
/// interface ignores it (a stop from v, a > 0 briefly speeds up).
fn within_limits(traj: &Trajectory<1>, limits: &Limits, check_speed: bool) -> bool {
    let slack = 1.0 + LIMIT_SLACK;
    let (v_max, a_max, j_max) = (
        limits.speed_m_per_s * slack,
        limits.accel_m_per_s2 * slack,
        limits.jerk_m_per_s3 * slack,
    );
    let jerk_ok = |j: &[f64], t: &[f64]| j.iter().zip(t).all(|(j, t)| *t == 0.0 || j.abs() <= j_max);
    traj.get_profiles().iter().all(|section| {
        section.get(0).is_some_and(|p| {
            jerk_ok(&p.j, &p.t)
                && jerk_ok(&p.brake.j, &p.brake.t)
                && p.a[1..].iter().all(|a| a.abs() <= a_max)
                && (!check_speed || p.v.iter().all(|v| v.abs() <= v_max))
        })
    })
}

fn first(d: &DataArrayOrVec<f64, 1>) -> f64 {
    d.get(0).copied().unwrap_or(f64::NAN)
}

/// Ruckig's state at `t_s` (clamped to ≥ 0: a NaN time would index past its sections and panic).
fn eval(traj: &Trajectory<1>, t_s: f64) -> Along {
    let t_s = if t_s >= 0.0 { t_s } else { 0.0 };
    let mut p = DataArrayOrVec::<f64, 1>::new(None, 0.0);
    let mut v = DataArrayOrVec::<f64, 1>::new(None, 0.0);
    let mut a = DataArrayOrVec::<f64, 1>::new(None, 0.0);
    let mut j = DataArrayOrVec::<f64, 1>::new(None, 0.0);
    traj.at_time(
        t_s,
        &mut Some(&mut p),
        &mut Some(&mut v),
        &mut Some(&mut a),
        &mut Some(&mut j),
        &mut None,
    );
    Along {
        s_m: first(&p),
        v_m_per_s: first(&v),
        a_m_per_s2: first(&a),
        j_m_per_s3: first(&j),
    }
}

/// Where a profile comes to rest (v, a, j reported as 0: it is at rest).
fn eval_end(traj: &Trajectory<1>) -> Along {
    Along::at_rest(eval(traj, traj.get_duration()).s_m)
}
