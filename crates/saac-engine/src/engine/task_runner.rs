//! A polishing task on the control thread: on an arm, the transit to the point above the
//! path's start first (`route`); the approach waits for TRACKING, the path moves only
//! while the force loop holds the contact (it pauses when contact is lost and resumes at
//! the same point), the force follows the task's schedule, and at the end the tool dwells
//! and lifts off (and, on an arm, goes home). Built before the run starts; nothing here
//! allocates after.

pub mod route;

use route::{RouteRun, Stage};
use saac_core::control::{ControlCore, CoreCommand};
use saac_core::cycle::{Mode, Phase, TaskPart, TaskState};
use saac_core::task::motion::{Motion, Progress};
use saac_core::task::path::strokes;
use saac_core::task::spec::{Along, ForceSchedule, Invalid, Task};

/// Operator commands for a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskCommand {
    Pause,
    Resume,
    /// Go on to the next pass.
    Skip,
    /// Stop the task and retract.
    Abort,
}

impl TaskCommand {
    pub fn name(self) -> &'static str {
        match self {
            TaskCommand::Pause => "task_pause",
            TaskCommand::Resume => "task_resume",
            TaskCommand::Skip => "task_skip",
            TaskCommand::Abort => "task_abort",
        }
    }
}

/// What the task sets in the period's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskOutput {
    pub lateral_m: [f64; 2],
    pub state: TaskState,
    pub pass: u32,
    pub done_m: f64,
    pub left_s: f64,
    /// A transit's progress, 0 to 1 (NaN when none is under way).
    pub transit: f64,
}

impl TaskOutput {
    /// The task's part of the period's record.
    pub fn part(&self) -> TaskPart {
        TaskPart {
            lateral_x_m: self.lateral_m[0],
            lateral_y_m: self.lateral_m[1],
            task: self.state,
            pass: self.pass,
            task_done_m: self.done_m,
            task_left_s: self.left_s,
            transit: self.transit,
        }
    }
}

pub struct TaskRunner {
    motion: Motion,
    force: ForceSchedule,
    approach_speed_m_per_s: f64,
    settle_s: f64,
    /// Time TRACKING so far in the approach.
    tracked_s: f64,
    state: TaskState,
    held_by_operator: bool,
    moving_s: f64,
    dwell_left_s: f64,
    started: bool,
    /// Contact was lost while paused: the tool comes down again at the approach's speed
    /// and the path waits for the settling time in TRACKING, as at the start.
    reapproach: bool,
    /// On an arm: the transits to the path's start and home.
    route: Option<RouteRun>,
    /// Aborted: the state the task ends in once home.
    aborted: bool,
}

impl TaskRunner {
    /// The task on the simulator (no transits: its tool starts at the path's start), or
    /// on an arm with its `route`.
    pub fn new(task: &Task, route: Option<RouteRun>) -> Result<Self, Invalid> {
        task.validate()?;
        let kind = task.path.geometry()?;
        Ok(TaskRunner {
            motion: Motion::new(
                strokes(&kind),
                task.path.feed_m_per_s,
                task.path.accel_max_m_per_s2,
                task.finish.repeat,
            ),
            force: task.force.clone(),
            approach_speed_m_per_s: task.approach.speed_max_m_per_s,
            settle_s: task.approach.settle_s,
            tracked_s: 0.0,
            state: if route.is_some() {
                TaskState::Transit
            } else {
                TaskState::Approach
            },
            held_by_operator: false,
            moving_s: 0.0,
            dwell_left_s: task.finish.dwell_s,
            started: false,
            reapproach: false,
            route,
            aborted: false,
        })
    }

    /// The path's time at the feed, plus the dwell (and on an arm its transits: to the
    /// path, and home about as long again).
    pub fn time_left_s(&self) -> f64 {
        let transits = self
            .route
            .as_ref()
            .map_or(0.0, |r| 2.0 * r.transit().duration_s());
        self.motion.time_left_s() + self.dwell_left_s.max(0.0) + transits
    }

    pub fn state(&self) -> TaskState {
        self.state
    }

    /// Finished or aborted, and the tool back at the safe height (on an arm: home).
    pub fn is_over(&self, core: &ControlCore) -> bool {
        let ended = matches!(self.state, TaskState::Done | TaskState::Aborted);
        ended && (self.route.is_some() || core.at_safe_height())
    }

    /// The route's transits, on an arm.
    pub fn route(&self) -> Option<&RouteRun> {
        self.route.as_ref()
    }

    /// Whether a transit is moving the arm: its drives must be enabled for it, though the
    /// force loop idles.
    pub fn moves_the_arm(&self) -> bool {
        // The lift-off is the way home's first leg: drives that disabled there would
        // leave the tool at the part, the route waiting for them.
        let transit = matches!(
            self.state,
            TaskState::Transit | TaskState::Lift | TaskState::Return
        );
        transit && self.route.as_ref().is_some_and(RouteRun::moving)
    }

    /// The arm follows its targets now, or not yet: its transits wait for it.
    pub fn set_arm_following(&mut self, following: bool) {
        if let Some(r) = self.route.as_mut() {
            r.set_arm_following(following);
        }
    }

    pub fn command(&mut self, c: TaskCommand, core: &mut ControlCore) -> bool {
        match (c, self.state) {
            (_, TaskState::Done | TaskState::Aborted) => false,
            // On an arm an abort lifts off and goes home, as the end of the path does.
            (TaskCommand::Abort, TaskState::Lift | TaskState::Return) if self.route.is_some() => {
                self.aborted = true;
                true
            }
            (TaskCommand::Abort, _) => {
                self.abort(core);
                true
            }
            (TaskCommand::Pause, TaskState::Running | TaskState::Paused | TaskState::Approach) => {
                self.held_by_operator = true;
                true
            }
            (TaskCommand::Resume, _) => {
                let was = self.held_by_operator;
                self.held_by_operator = false;
                was
            }
            (TaskCommand::Skip, TaskState::Running | TaskState::Paused) => {
                self.motion.skip_pass();
                true
            }
            _ => false,
        }
    }

    /// Stop the task: lift off (and, on an arm, go home afterwards).
    fn abort(&mut self, core: &mut ControlCore) {
        if self.route.is_some() {
            self.aborted = true;
            self.lift_off(core);
        } else {
            core.limit_speed(None);
            let _ = core.command(CoreCommand::Retract);
            self.state = TaskState::Aborted;
        }
    }

    /// The lift-off: with a route, its transit lifts the tool along the normal to the
    /// safe height and takes it home, jerk-limited, the force loop idle; with faults
    /// latched (the loop cannot idle) the core's own retract lifts it, and the way home
    /// follows from the safe height.
    fn lift_off(&mut self, core: &mut ControlCore) {
        self.state = TaskState::Lift;
        core.limit_speed(None);
        if let Some(route) = self.route.as_mut() {
            if core.idle_for_transit() {
                route.go_home(self.motion.progress().lateral_m, core.x_c_m());
                return;
            }
        }
        let _ = core.command(CoreCommand::Retract);
    }

    /// The approach begins: at its speed, pressing at the schedule's first force, so that
    /// the path starts on it.
    fn begin_approach(&mut self, core: &mut ControlCore) {
        self.started = true;
        core.limit_speed(Some(self.approach_speed_m_per_s));
        let _ = core.command(CoreCommand::SetForce(self.force.at(0.0)));
    }

    /// One period, before the core's step.
    pub fn step(&mut self, core: &mut ControlCore, period_s: f64) -> TaskOutput {
        // Until the task is over the force loop runs on the base gains (its path needs
        // their bandwidth), not the tracking gains.
        core.suspend_tracking_gains(!matches!(self.state, TaskState::Done | TaskState::Aborted));
        if let Some(o) = self.step_route(core) {
            return o;
        }
        if !self.started {
            self.begin_approach(core);
        }
        let running_loop = core.mode() == Mode::Run;
        let in_contact = core.phase() != Phase::Free;
        self.advance(core, period_s);
        let moving = matches!(self.state, TaskState::Running | TaskState::Paused);
        let p = self.follow_path(core, period_s, moving);
        // The dwell counts only while the loop presses; a hold (the operator's, a fault's)
        // stops it, and the task never overrides a hold with its lift-off.
        if self.state == TaskState::Dwell && running_loop && in_contact {
            self.dwell_left_s -= period_s;
            if self.dwell_left_s <= 1e-12 {
                self.lift_off(core);
            }
        } else if self.state == TaskState::Lift && self.route.is_none() {
            self.state = TaskState::Done;
        }
        TaskOutput {
            lateral_m: p.lateral_m,
            state: self.state,
            // A pass is counted only while the path is under way, not in the approach or dwell.
            pass: if moving {
                p.pass.map_or(0, |i| i as u32 + 1)
            } else {
                0
            },
            done_m: p.done_m,
            left_s: match self.state {
                TaskState::Aborted | TaskState::Done => 0.0,
                _ => self.motion.time_left_s() + self.dwell_left_s.max(0.0),
            },
            transit: f64::NAN,
        }
    }

    /// On an arm, the periods the route owns: the transit to the path's start (then the
    /// approach begins), the lift-off's end, and the way home. `None`: the task's own.
    fn step_route(&mut self, core: &mut ControlCore) -> Option<TaskOutput> {
        let route = self.route.as_mut()?;
        match self.state {
            TaskState::Transit => {
                let s = route.step(core);
                if s.abort {
                    self.abort(core);
                } else if route.stage() == Stage::Arrived && core.command(CoreCommand::Start).is_ok() {
                    self.state = TaskState::Approach;
                    self.begin_approach(core);
                }
                Some(self.route_output(s.lateral_m, s.progress, s.time_left_s))
            }
            // The route's transit lifts the tool: it is on its way home once up.
            TaskState::Lift if route.moving() => {
                let s = route.step(core);
                // Past the lift's leg (its end falls between two periods).
                if route.leg() >= 1 {
                    self.state = TaskState::Return;
                }
                Some(self.route_output(s.lateral_m, s.progress, s.time_left_s))
            }
            // The core's retract lifted it (faults were latched): home from here, this
            // period on, once they are cleared (the loop can idle then).
            TaskState::Lift if core.at_safe_height() && core.mode() == Mode::Retract => {
                if !core.idle_for_transit() {
                    return None;
                }
                route.go_home(self.motion.progress().lateral_m, core.x_c_m());
                self.state = TaskState::Return;
                self.step_route(core)
            }
            TaskState::Return => {
                let s = route.step(core);
                if route.stage() == Stage::Arrived {
                    self.state = if self.aborted {
                        TaskState::Aborted
                    } else {
                        TaskState::Done
                    };
                }
                Some(self.route_output(s.lateral_m, s.progress, s.time_left_s))
            }
            // Home: the tool stays there, whatever the path's last point was.
            TaskState::Done | TaskState::Aborted if route.stage() == Stage::Arrived => {
                let s = route.step(core);
                Some(self.route_output(s.lateral_m, s.progress, s.time_left_s))
            }
            _ => None,
        }
    }

    fn route_output(&self, lateral_m: [f64; 2], progress: f64, transit_left_s: f64) -> TaskOutput {
        let p = self.motion.progress();
        TaskOutput {
            lateral_m,
            state: self.state,
            pass: 0,
            done_m: p.done_m,
            left_s: match self.state {
                TaskState::Done | TaskState::Aborted => 0.0,
                TaskState::Transit => transit_left_s + self.motion.time_left_s() + self.dwell_left_s,
                _ => transit_left_s,
            },
            transit: match self.state {
                TaskState::Transit | TaskState::Return => progress,
                _ => f64::NAN,
            },
        }
    }

    /// The approach, pause and resume transitions of this period.
    fn advance(&mut self, core: &mut ControlCore, period_s: f64) {
        let tracking = core.phase() == Phase::Tracking;
        let in_contact = core.phase() != Phase::Free;
        let running_loop = core.mode() == Mode::Run;
        // Out of contact is out of TRACKING, so the settling count starts again from 0.
        if self.state == TaskState::Paused && !in_contact && !self.reapproach {
            self.reapproach = true;
            core.limit_speed(Some(self.approach_speed_m_per_s));
        }
        let approaching =
            self.state == TaskState::Approach || (self.state == TaskState::Paused && self.reapproach);
        if approaching {
            // Out of TRACKING (or held) starts the settling time again.
            self.tracked_s = if tracking && running_loop && !self.held_by_operator {
                self.tracked_s + period_s
            } else {
                0.0
            };
        }
        let settled = self.tracked_s >= self.settle_s - 0.5 * period_s;
        match self.state {
            // Within half a period of the settling time: a time that is a whole number of
            // periods is not lost to rounding.
            TaskState::Approach if tracking && running_loop && !self.held_by_operator && settled => {
                core.limit_speed(None);
                self.state = TaskState::Running;
            }
            // Contact lost, or the loop no longer runs (hold, fault): the path waits.
            TaskState::Running if !in_contact || !running_loop || self.held_by_operator => {
                self.state = TaskState::Paused;
            }
            // It resumes where it stopped once the force is tracked again (and, after a
            // loss of contact, has settled again).
            TaskState::Paused
                if tracking && running_loop && !self.held_by_operator && (!self.reapproach || settled) =>
            {
                if self.reapproach {
                    self.reapproach = false;
                    core.limit_speed(None);
                }
                self.state = TaskState::Running
            }
            _ => {}
        }
    }

    /// The path's progress this period, and the force the schedule gives there.
    fn follow_path(&mut self, core: &mut ControlCore, period_s: f64, moving: bool) -> Progress {
        let go = self.state == TaskState::Running;
        let p = if moving {
            self.motion.step(period_s, go)
        } else {
            self.motion.progress()
        };
        if go {
            self.moving_s += period_s;
        }
        if moving {
            let at = match self.force.along {
                Along::Time => self.moving_s,
                Along::Distance => p.done_m,
            };
            let f = self.force.at(at);
            if (f - core.f_d_target_n()).abs() > 1e-12 {
                // Validated positive and finite, so never refused for its value.
                let _ = core.command(CoreCommand::SetForce(f));
            }
            if p.finished {
                self.state = TaskState::Dwell;
            }
        }
        p
    }
}
