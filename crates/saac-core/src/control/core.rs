//! The control core: one period of AC, AAC or SAAC with the safety layer around it, and
//! the safe reactions that need no outside knowledge (docs/faults.md): bad feedback holds
//! then retracts, an overload retracts, repeated limit hits hold, an estimate out of
//! bounds freezes the estimator under AC.
//! Pure: no I/O, no clock, no allocation; time and feedback are passed in.

use super::admittance::Admittance;
use super::derivative::Derivative;
use super::estimator::Estimator;
use super::limits::CommandLimiter;
use super::params::{self, CoreParams, DerivativeInput, Gains, SafetyParams};
use super::phase::PhaseDetector;
use super::ramp::Ramp;
use super::schedule::GainSchedule;
use crate::cycle::{BackendPart, ControllerKind, CorePart, Cycle, Faults, Mode, Phase, TaskPart, TimingPart};

/// What the robot and the sensor said this period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feedback {
    /// Measured tool position.
    pub x_m: f64,
    /// Measured contact force, before tare.
    pub f_n: f64,
}

/// Operator commands the core applies at a period boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoreCommand {
    /// Start (or resume) the force loop: approach, contact, track.
    Start,
    /// Freeze `x_c` where it is.
    Hold,
    /// Move up to the safe height at the retract speed.
    Retract,
    /// Switch law, bumpless. AAC and SAAC are refused while ESTIMATE_BOUND is latched.
    SetController(ControllerKind),
    /// New force target, reached through the rate limit.
    SetForce(f64),
    /// New gains, already validated by `profile::check_gains`.
    SetGains(Gains),
    /// Average the force over this many periods and take it as the zero.
    Tare(u32),
    /// Clear latched faults, thaw a frozen estimator and cancel a pending bad-data retract.
    /// The mode stays as it is until the next Start, and the law until SetController.
    ClearFaults,
}

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Refused {
    /// A fixed reason, so that a refusal allocates nothing on the control thread.
    #[error("{0}")]
    Invalid(&'static str),
    #[error("faults are latched: clear them first")]
    Faulted,
    #[error("tare only in free space or before the first start")]
    NotFree,
    /// A set-point at or above the force ceiling, N (`CoreParams::f_d_max_n`).
    #[error("f_d must be below the force limit {0} N")]
    AboveCeiling(f64),
}

/// Parameters the core keeps from the profile.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Params {
    period_s: f64,
    ac_x_d_m: f64,
    safe_x_m: f64,
    retract_speed_m_per_s: f64,
    force_max_n: Option<f64>,
    /// The highest set-point the core takes (exclusive), N.
    f_d_max_n: f64,
    sensor_range_n: Option<f64>,
    position_range_m: Option<[f64; 2]>,
    safety: SafetyParams,
    v_max_m_per_s: Option<f64>,
    /// `safety.bad_data_hold_s` in whole periods (at least that long).
    bad_data_hold_periods: u64,
    /// `safety.limit_hits_to_hold`, at least 1 (0 would mean holding before any hit).
    limit_hits_to_hold: u32,
}

/// What the law computed besides the command, for the period's record.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Law {
    f_hat_n: f64,
    eps_n: f64,
    de_f: f64,
}

/// Where the bad-data reaction (hold, then retract) stands.
#[derive(Debug, Clone, Copy, PartialEq)]
enum BadData {
    /// No bad feedback since the last ClearFaults.
    Clear,
    /// Bad feedback was seen; the hold turns into a retract at period `retract_at_n`,
    /// whether or not the feedback recovers meanwhile.
    Holding { retract_at_n: u64 },
    /// The retract was ordered. The operator may Hold after it; nothing re-arms until
    /// ClearFaults.
    Retracted,
}

/// Consecutive Run periods in which a command limit acted.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LimitStreak {
    periods: u32,
    /// The limits that acted during the streak.
    acted: Faults,
}

impl LimitStreak {
    const NONE: LimitStreak = LimitStreak {
        periods: 0,
        acted: Faults::NONE,
    };
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Tare {
    remaining: u32,
    count: u32,
    sum_n: f64,
}

#[derive(Debug, Clone)]
pub struct ControlCore {
    params: Params,
    /// The base gains (the profile's, or the operator's); `schedule` blends from them.
    gains: Gains,
    schedule: GainSchedule,
    controller: ControllerKind,
    mode: Mode,
    faults: Faults,
    f_d: Ramp,
    estimator: Estimator,
    admittance: Admittance,
    de_f: Derivative,
    de_f_input: DerivativeInput,
    limiter: CommandLimiter,
    phase: PhaseDetector,
    x_d_m: f64,
    tare_offset_n: f64,
    tare: Option<Tare>,
    /// Last good feedback, for the fields of a period whose feedback is bad.
    last_good: Feedback,
    bad_data: BadData,
    limit_streak: LimitStreak,
    /// A task's approach speed is in force: being held to it is what was asked for, not
    /// the law pushing against the limits, so it does not count towards a hold.
    approach_limit: bool,
    n: u64,
}

impl ControlCore {
    /// A core at the start position, in `mode` (Run for headless runs, Idle for the console).
    pub fn new(p: &CoreParams, mode: Mode) -> Self {
        let c = &p.control;
        let estimator = Estimator::new(
            c.k_hat0_n_per_m,
            c.x_hat0_m,
            c.k_hat_range_n_per_m,
            c.x_hat_range_m,
        );
        let mut core = ControlCore {
            params: Params {
                period_s: c.period_s,
                ac_x_d_m: p.ac_x_d_m(),
                safe_x_m: p.safe_x_m(),
                retract_speed_m_per_s: p.start.retract_speed_m_per_s,
                force_max_n: p.limits.force_max_n,
                f_d_max_n: p.f_d_max_n,
                sensor_range_n: p.limits.sensor_range_n,
                position_range_m: p.limits.position_range_m,
                safety: p.safety,
                v_max_m_per_s: p.limits.v_max_m_per_s,
                bad_data_hold_periods: hold_periods(p.safety.bad_data_hold_s, c.period_s),
                limit_hits_to_hold: p.safety.limit_hits_to_hold.max(1),
            },
            gains: c.gains,
            schedule: GainSchedule::new(c.tracking),
            controller: c.controller,
            mode,
            faults: Faults::NONE,
            f_d: Ramp::new(p.set_point.f_d_n, p.set_point.f_d_rate_n_per_s),
            estimator,
            admittance: Admittance::default(),
            de_f: Derivative::new(c.de_f_cutoff_hz, c.period_s),
            de_f_input: c.de_f_input,
            limiter: CommandLimiter::new(
                p.start.x_m,
                p.limits.box_m,
                p.limits.v_max_m_per_s,
                p.limits.a_max_m_per_s2,
            ),
            phase: PhaseDetector::new(p.phase),
            x_d_m: 0.0,
            tare_offset_n: 0.0,
            tare: None,
            last_good: Feedback {
                x_m: p.start.x_m,
                f_n: 0.0,
            },
            bad_data: BadData::Clear,
            limit_streak: LimitStreak::NONE,
            approach_limit: false,
            n: 0,
        };
        core.x_d_m = core.reference();
        core.rebase();
        core
    }

    pub fn controller(&self) -> ControllerKind {
        self.controller
    }
    pub fn mode(&self) -> Mode {
        self.mode
    }
    pub fn faults(&self) -> Faults {
        self.faults
    }
    /// The base gains: the profile's, or the operator's last `SetGains`.
    pub fn gains(&self) -> Gains {
        self.gains
    }
    /// The gains in force: the base gains blended toward the tracking gains.
    pub fn gains_in_force(&self) -> Gains {
        self.schedule.gains(&self.gains)
    }
    pub fn phase(&self) -> Phase {
        self.phase.phase()
    }
    pub fn time_in_phase_s(&self) -> f64 {
        self.phase.in_phase_s
    }
    pub fn f_d_target_n(&self) -> f64 {
        self.f_d.target
    }
    /// A polishing task runs (`true`) or not: its path uses the base gains, not the
    /// tracking gains (`control::schedule`).
    pub fn suspend_tracking_gains(&mut self, on: bool) {
        self.schedule.suspend(on);
    }

    /// A tighter speed limit on `x_c` while it applies (a task's approach), or the
    /// profile's own with `None`. The tighter of the two always holds.
    pub fn limit_speed(&mut self, v_max_m_per_s: Option<f64>) {
        let base = self.params.v_max_m_per_s;
        let v = match (base, v_max_m_per_s) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self.limiter.set_v_max(v);
        self.approach_limit = v_max_m_per_s.is_some();
    }

    /// The tool is at (or above) the height a retract goes to.
    pub fn at_safe_height(&self) -> bool {
        self.limiter.last_m() >= self.params.safe_x_m - 1e-9
    }

    pub fn x_c_m(&self) -> f64 {
        self.limiter.last_m()
    }

    /// A transit owns the motion: the force loop idles, its command where `place` puts it,
    /// until the next Start. From Run, an operator's Hold or a retract that has arrived: a
    /// hold with faults latched stays a hold, and a retract on its way goes on. False if
    /// refused.
    pub fn idle_for_transit(&mut self) -> bool {
        let arrived = self.mode == Mode::Retract && self.at_safe_height();
        let from = arrived || matches!(self.mode, Mode::Run | Mode::Hold | Mode::Idle);
        if !(from && self.faults.is_empty()) {
            return false;
        }
        self.mode = Mode::Idle;
        true
    }

    /// A transit moves the tool along the normal with the force loop off: the command
    /// follows it, so that the next Start goes on from where the tool is, without a step.
    /// Only in Idle and Hold (in Run and Retract the law or the retract owns the command),
    /// and only to a finite height inside the workspace box; false if refused.
    pub fn in_box(&self, x_m: f64) -> bool {
        x_m.is_finite() && self.limiter.in_box(x_m)
    }

    pub fn place(&mut self, x_m: f64) -> bool {
        let free = matches!(self.mode, Mode::Idle | Mode::Hold);
        if !(free && x_m.is_finite() && self.limiter.in_box(x_m)) {
            return false;
        }
        self.limiter.place(x_m);
        true
    }
    pub fn tare_offset_n(&self) -> f64 {
        self.tare_offset_n
    }
    /// Thresholds of the safe reactions.
    pub fn safety(&self) -> SafetyParams {
        self.params.safety
    }
    pub fn period_s(&self) -> f64 {
        self.params.period_s
    }

    /// Latch faults found outside the core (stale feedback, deadline misses, backend),
    /// with the engine's reaction already chosen by the caller through `command`.
    /// ESTIMATE_BOUND brings its own reaction with it (frozen estimator, AC), so that a
    /// latched ESTIMATE_BOUND always means the same thing however it was set.
    pub fn raise(&mut self, f: Faults) {
        if f.contains(Faults::ESTIMATE_BOUND) {
            self.fall_back_to_ac();
        }
        self.faults.insert(f);
    }

    /// Whether the estimator is frozen (ESTIMATE_BOUND latched): k̂, x̂ stay as they are.
    pub fn estimator_frozen(&self) -> bool {
        self.faults.contains(Faults::ESTIMATE_BOUND)
    }

    /// Apply an operator command at the coming period boundary.
    pub fn command(&mut self, cmd: CoreCommand) -> Result<(), Refused> {
        match cmd {
            CoreCommand::Start => {
                if !self.faults.is_empty() {
                    return Err(Refused::Faulted);
                }
                if self.mode != Mode::Run {
                    self.mode = Mode::Run;
                    self.x_d_m = self.reference();
                    self.rebase();
                    // The arm is at rest: a rate left from before a hold would make the
                    // resume start at the old speed.
                    self.admittance.de_m_per_s = 0.0;
                }
            }
            CoreCommand::Hold => self.mode = Mode::Hold,
            CoreCommand::Retract => self.mode = Mode::Retract,
            CoreCommand::SetController(k) => {
                // The adaptive laws need the estimator, which stays frozen until ClearFaults.
                if k != ControllerKind::Ac && self.estimator_frozen() {
                    return Err(Refused::Faulted);
                }
                self.switch_to(k);
            }
            CoreCommand::SetForce(f) => {
                if !(f.is_finite() && f > 0.0) {
                    return Err(Refused::Invalid("f_d must be a finite force > 0"));
                }
                if f >= self.params.f_d_max_n {
                    return Err(Refused::AboveCeiling(self.params.f_d_max_n));
                }
                self.f_d.target = f;
            }
            CoreCommand::SetGains(g) => {
                params::gains_ok(&g).map_err(Refused::Invalid)?;
                self.gains = g;
                // The operator's gains are the gains from now on, in every phase.
                self.schedule.cancel();
            }
            CoreCommand::Tare(periods) => {
                // Before the first Start the arm has not left the start position, and an
                // untared bias (a tool's weight) may already look like contact.
                if self.phase.phase() != Phase::Free && self.mode != Mode::Idle {
                    return Err(Refused::NotFree);
                }
                if periods == 0 {
                    return Err(Refused::Invalid("tare needs at least one sample"));
                }
                self.tare = Some(Tare {
                    remaining: periods,
                    count: 0,
                    sum_n: 0.0,
                });
            }
            CoreCommand::ClearFaults => {
                // Also thaws the estimator (from its frozen values) and disarms a pending
                // bad-data retract; the mode and the controller stay until Start and
                // SetController.
                self.faults = Faults::NONE;
                self.bad_data = BadData::Clear;
            }
        }
        Ok(())
    }

    /// Switch law, bumpless.
    fn switch_to(&mut self, k: ControllerKind) {
        if k != self.controller {
            // AC keeps the reference the adaptive law had reached: no step in x_d.
            if k == ControllerKind::Ac {
                self.params.ac_x_d_m = self.x_d_m;
            }
            self.controller = k;
            self.x_d_m = self.reference();
            self.rebase();
        }
    }

    /// The reaction to an estimate out of bounds: latch ESTIMATE_BOUND (which freezes the
    /// estimator) and carry on under AC at the x_d in effect.
    fn fall_back_to_ac(&mut self) {
        self.faults.insert(Faults::ESTIMATE_BOUND);
        self.switch_to(ControllerKind::Ac);
    }

    /// The admittance reference of the current law.
    fn reference(&self) -> f64 {
        match self.controller {
            ControllerKind::Ac => self.params.ac_x_d_m,
            ControllerKind::Aac | ControllerKind::Saac => self.estimator.reference(self.f_d.value),
        }
    }

    /// Re-seat the admittance state on the command that is out, so that `x_c = x_d − e`
    /// continues without a step whatever changed (start, resume, switch of law).
    fn rebase(&mut self) {
        self.admittance.e_m = self.x_d_m - self.limiter.last_m();
    }

    /// Check feedback; `f_n` is the force after tare. Returns the faults it shows.
    fn check(&self, fb: &Feedback, f_n: f64) -> Faults {
        let mut bad = Faults::NONE;
        // The range is the sensor's: it applies to the raw reading, not to the tared force.
        let force_ok = f_n.is_finite() && self.params.sensor_range_n.is_none_or(|r| fb.f_n.abs() <= r);
        if !force_ok {
            bad.insert(Faults::BAD_FORCE);
        }
        let pos_ok = fb.x_m.is_finite()
            && self
                .params
                .position_range_m
                .is_none_or(|[lo, hi]| fb.x_m >= lo && fb.x_m <= hi);
        if !pos_ok {
            bad.insert(Faults::BAD_POSITION);
        }
        if force_ok {
            if let Some(max) = self.params.force_max_n {
                if f_n > max {
                    bad.insert(Faults::FORCE_LIMIT);
                }
            }
        }
        bad
    }

    /// One control period of the core alone, as a whole record: no task, no backend
    /// part, untimed (a loop of its own: tests, benches, sweeps).
    pub fn step(&mut self, t_s: f64, fb: Feedback) -> Cycle {
        Cycle::assemble(
            self.step_part(t_s, fb),
            TaskPart::NONE,
            BackendPart::NONE,
            TimingPart::UNTIMED,
        )
    }

    /// One control period at time `t_s` with this period's feedback: the core's part of
    /// the period's record.
    pub fn step_part(&mut self, t_s: f64, fb: Feedback) -> CorePart {
        let period_s = self.params.period_s;
        let f_n = fb.f_n - self.tare_offset_n;
        let good = self.react_to_feedback(&fb, f_n);
        let used = self.last_good;
        let f_d_n = self.f_d.step(period_s);
        let e_f_n = f_d_n - used.f_n;

        // The gains of this period follow the phase the last period ended in.
        self.schedule
            .step(self.phase.phase(), self.phase.in_phase_s, period_s);
        let gains = self.schedule.gains(&self.gains);
        let (x_prop_m, law) = self.propose(used, f_d_n, e_f_n, &gains);
        let (x_c_m, limited) = self.limit(x_prop_m);
        let phase = if good {
            self.phase.step(used.f_n, f_d_n, period_s)
        } else {
            self.phase.phase()
        };

        let part = CorePart {
            n: self.n,
            t_s,
            f_d_n,
            f_e_n: f_n,
            f_hat_n: law.f_hat_n,
            e_f_n,
            de_f_n_per_s: law.de_f,
            x_m: fb.x_m,
            x_c_m,
            x_d_m: self.x_d_m,
            e_m: self.admittance.e_m,
            de_m_per_s: self.admittance.de_m_per_s,
            k_hat_n_per_m: self.estimator.k_hat_n_per_m,
            x_hat_m: self.estimator.x_hat_m,
            eps_n: law.eps_n,
            phase,
            mode: self.mode,
            controller: self.controller,
            faults: self.faults,
            limited,
            k_p: gains.k_p,
            k_d_s: gains.k_d_s,
            b_n_s_per_m: gains.b_n_s_per_m,
        };
        self.n += 1;
        part
    }

    /// The safe reactions to this period's feedback (`f_n` after tare); true if it is
    /// good, and then it becomes the last good feedback.
    fn react_to_feedback(&mut self, fb: &Feedback, f_n: f64) -> bool {
        let bad = self.check(fb, f_n);
        let good = !bad.intersects(Faults::BAD_FORCE.union(Faults::BAD_POSITION));
        if !bad.is_empty() {
            self.faults.insert(bad);
            // Reactions: an overload backs off; bad data freezes the arm where it is, unless
            // it is already backing off.
            self.mode = if bad.contains(Faults::FORCE_LIMIT) || self.mode == Mode::Retract {
                Mode::Retract
            } else {
                Mode::Hold
            };
        }
        if !good && self.bad_data == BadData::Clear {
            self.bad_data = BadData::Holding {
                retract_at_n: self.n.saturating_add(self.params.bad_data_hold_periods),
            };
        }
        if let BadData::Holding { retract_at_n } = self.bad_data {
            // Data that comes back does not cancel it: a sensor that glitched once is not
            // trusted to press again until the operator has looked (ClearFaults).
            if self.n >= retract_at_n {
                self.mode = Mode::Retract;
                self.bad_data = BadData::Retracted;
            }
        }
        if good {
            self.last_good = Feedback { x_m: fb.x_m, f_n };
            self.tare_sample(f_n);
        }
        good
    }

    /// The position the mode asks for this period, before the limits.
    fn propose(&mut self, used: Feedback, f_d_n: f64, e_f_n: f64, gains: &Gains) -> (f64, Law) {
        let f_hat_n = self.estimator.predict(used.x_m);
        let mut law = Law {
            f_hat_n,
            eps_n: f_hat_n - used.f_n,
            de_f: self.de_f.value(),
        };
        let x_prop_m = match self.mode {
            Mode::Run => self.run_law(used, f_d_n, e_f_n, gains, &mut law),
            Mode::Retract => self.retract_target(),
            Mode::Hold | Mode::Idle => self.limiter.last_m(),
        };
        (x_prop_m, law)
    }

    /// The force law's step (AC, AAC, SAAC) with the estimator's update.
    fn run_law(&mut self, used: Feedback, f_d_n: f64, e_f_n: f64, gains: &Gains, law: &mut Law) -> f64 {
        let period_s = self.params.period_s;
        let de_in = match self.de_f_input {
            DerivativeInput::Measured => e_f_n,
            // f_hat_n is still the prediction from the estimates before this update.
            DerivativeInput::Estimate => f_d_n - law.f_hat_n,
        };
        law.de_f = self.de_f.step(de_in, period_s);
        if !self.estimator_frozen() {
            let before = self.estimator;
            let upd = self.estimator.update(used.x_m, used.f_n, gains, period_s);
            law.f_hat_n = upd.f_hat_n;
            law.eps_n = upd.eps_n;
            if upd.clamped {
                // The update that hit the clamp is dropped: the estimates freeze at
                // their last in-range values (a NaN replaced by a range end would
                // give an absurd x_d), and AC takes the x_d those gave.
                self.estimator = before;
                self.fall_back_to_ac();
            }
        }
        self.x_d_m = self.reference();
        let u_n = match self.controller {
            ControllerKind::Ac | ControllerKind::Aac => e_f_n,
            ControllerKind::Saac => gains.k_p * e_f_n + gains.k_d_s * law.de_f,
        };
        self.admittance.step(u_n, gains, period_s);
        if !(self.admittance.e_m.is_finite() && self.admittance.de_m_per_s.is_finite()) {
            // An overflow (absurd but accepted input or gains) would stay NaN for
            // good: restart the model at rest on the command that is out.
            self.admittance.de_m_per_s = 0.0;
            self.rebase();
        }
        self.x_d_m - self.admittance.e_m
    }

    /// A retract's next position: up at the retract speed, braking in time.
    fn retract_target(&self) -> f64 {
        let period_s = self.params.period_s;
        let x = self.limiter.last_m();
        // Slow down in time to stop at the safe height within the acceleration
        // limit, instead of sailing past it.
        let left_m = (self.params.safe_x_m - x).max(0.0);
        // Braking by a·T a period from v covers v²/2a + v·T/2: the largest v that
        // still stops within `left_m` solves v² + aT·v − 2a·left = 0.
        let v = self
            .limiter
            .a_max()
            .map_or(self.params.retract_speed_m_per_s, |a| {
                let at = a * period_s;
                let v_stop = 0.5 * (-at + (at * at + 8.0 * a * left_m).sqrt());
                self.params.retract_speed_m_per_s.min(v_stop)
            });
        let up = v * period_s;
        if x < self.params.safe_x_m && !self.limiter.bound_down(period_s) {
            (x + up).min(self.params.safe_x_m)
        } else {
            x
        }
    }

    /// The command after the limits, and the limits that acted; a run of hits holds.
    fn limit(&mut self, x_prop_m: f64) -> (f64, Faults) {
        let period_s = self.params.period_s;
        // A retract that finds the arm moving down too fast to turn round under the
        // acceleration limit stops it at once, like a hold, rather than press on.
        let stop = match self.mode {
            Mode::Hold | Mode::Idle => true,
            Mode::Retract => self.limiter.bound_down(period_s),
            Mode::Run => false,
        };
        let limiter_before = self.limiter;
        let (mut x_c_m, limited) = self.limiter.apply(x_prop_m, period_s, stop);
        let asked_for = self.approach_limit && limited == Faults::SPEED_LIMIT;
        if self.mode == Mode::Run && !limited.is_empty() && !asked_for {
            self.limit_streak.periods += 1;
            self.limit_streak.acted.insert(limited);
            if self.limit_streak.periods >= self.params.limit_hits_to_hold {
                // Clamped again and again: the law keeps asking for what the limits refuse.
                // The hold takes this very period, so a cycle in Hold never moves.
                self.faults.insert(self.limit_streak.acted);
                self.mode = Mode::Hold;
                self.limiter = limiter_before;
                x_c_m = self.limiter.apply(self.limiter.last_m(), period_s, true).0;
                self.limit_streak = LimitStreak::NONE;
            }
        } else {
            self.limit_streak = LimitStreak::NONE;
        }
        if self.mode == Mode::Run {
            if x_c_m != x_prop_m {
                // Anti-windup: the model follows what was really commanded.
                self.rebase();
            }
        } else {
            // Out of Run the derivative restarts, so a resume sees no spike in ė_f.
            self.de_f.reset();
        }
        (x_c_m, limited)
    }

    fn tare_sample(&mut self, f_n: f64) {
        if let Some(t) = &mut self.tare {
            t.sum_n += f_n;
            t.count += 1;
            t.remaining -= 1;
            if t.remaining == 0 {
                self.tare_offset_n += t.sum_n / f64::from(t.count);
                self.tare = None;
            }
        }
    }
}

/// A hold of `hold_s` in whole periods, rounded up so that it lasts at least that long
/// (with a little slack so that 0.5 s at 5 ms is 100 periods, not 101). NaN or negative: 0.
fn hold_periods(hold_s: f64, period_s: f64) -> u64 {
    // `as` saturates: NaN → 0, huge → u64::MAX.
    (hold_s / period_s - 1e-9).ceil().max(0.0) as u64
}
