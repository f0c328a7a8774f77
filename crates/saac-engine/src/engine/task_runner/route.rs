//! A task's transits on an arm, played on the control thread: to the point above the
//! path's start, and back home after the lift-off. The force loop idles meanwhile (its
//! command placed where the transit has the tool, so that its next Start goes on from
//! there). An operator's hold or a fault hold stops the transit within its deceleration
//! limits; a Start after it goes on from where it stopped; a retract aborts the task.
//! Every plan is made in place: nothing here allocates after `new`.

use saac_core::control::ControlCore;
use saac_core::cycle::Mode;
use saac_core::task::route::Route;
use saac_core::transit::{Sample, Transit, TransitError, MAX_LEGS};

/// Where the route is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Not begun: the first Start begins it.
    Waiting,
    /// Under way (or stopping, or stopped by a hold).
    Moving,
    /// At its end.
    Arrived,
}

/// What a period of the route gives the task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteStep {
    pub lateral_m: [f64; 2],
    /// 0 at its start, 1 at its end.
    pub progress: f64,
    pub time_left_s: f64,
    /// The operator retracted: the task is to be aborted.
    pub abort: bool,
}

pub struct RouteRun {
    route: Route,
    transit: Transit,
    /// The current plan's points, for a resume after a stop.
    points: [[f64; 3]; MAX_LEGS + 1],
    n_points: usize,
    /// The last period's sample: the leg a stop happened on.
    last: Sample,
    stage: Stage,
    /// Whether the arm follows its targets (drives enabled): the transit waits for it.
    arm_following: bool,
    /// A plan the runtime could not make (never expected): the route rests there.
    pub failed: Option<TransitError>,
}

impl RouteRun {
    /// The route with its transit to the path's start planned, before the run.
    pub fn new(route: Route) -> Result<RouteRun, TransitError> {
        let transit = Transit::empty(route.limits, route.period_s)?;
        let mut r = RouteRun {
            last: transit.at(0.0),
            transit,
            route,
            points: [[0.0; 3]; MAX_LEGS + 1],
            n_points: 0,
            stage: Stage::Waiting,
            arm_following: true,
            failed: None,
        };
        r.set_points(&[route.home_m, route.start_m]);
        r.transit.replan(&r.points[..r.n_points])?;
        r.last = r.transit.at(0.0);
        Ok(r)
    }

    pub fn route(&self) -> &Route {
        &self.route
    }

    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// The arm follows its targets, or not yet (drives enabling): reported each period.
    pub fn set_arm_following(&mut self, following: bool) {
        self.arm_following = following;
    }

    /// The current leg, by the index of its first point (on the way home: 0 lifts off,
    /// 1 crosses, 2 comes down).
    pub fn leg(&self) -> usize {
        self.last.leg
    }

    /// Whether the route is moving the arm (its drives must be enabled for it).
    pub fn moving(&self) -> bool {
        self.stage == Stage::Moving
    }

    pub fn transit(&self) -> &Transit {
        &self.transit
    }

    fn set_points(&mut self, p: &[[f64; 3]]) {
        let n = p.len().min(MAX_LEGS + 1);
        self.points[..n].copy_from_slice(&p[..n]);
        self.n_points = n;
    }

    /// From the tool at `lateral_m` and height `x_m`: up along the normal to the safe
    /// height, across to over home, and down to the start pose (a leg the tool is already
    /// at the end of is skipped).
    pub fn go_home(&mut self, lateral_m: [f64; 2], x_m: f64) {
        let safe = self.route.safe_x_m.max(x_m);
        let [hx, hy, _] = self.route.home_m;
        let [lx, ly] = lateral_m;
        self.set_points(&[[lx, ly, x_m], [lx, ly, safe], [hx, hy, safe], self.route.home_m]);
        self.replan();
        self.stage = Stage::Moving;
    }

    /// Plan the current points; a failure (never expected: the points are finite and the
    /// limits were checked) leaves the transit at rest where it is.
    fn replan(&mut self) {
        if let Err(e) = self.transit.replan(&self.points[..self.n_points]) {
            self.failed = Some(e);
        }
        self.last = self.transit.at(0.0);
    }

    /// Plan the rest of the current points from `from_m`, where a stop left the tool.
    fn plan_from(&mut self, from_m: [f64; 3]) {
        let mut pts = [[0.0; 3]; MAX_LEGS + 1];
        pts[0] = from_m;
        let rest_from = (self.last.leg + 1).min(self.n_points);
        let n = 1 + self.n_points - rest_from;
        pts[1..n].copy_from_slice(&self.points[rest_from..self.n_points]);
        self.set_points(&pts[..n]);
        self.replan();
    }

    /// One period. The core idles while the transit moves; a hold stops it; a Start after
    /// a stop (or the first one) goes on from where the tool is.
    pub fn step(&mut self, core: &mut ControlCore) -> RouteStep {
        match core.mode() {
            Mode::Run if self.stage != Stage::Arrived => self.go_on(core),
            Mode::Hold | Mode::Retract => self.transit.stop(),
            _ => {}
        }
        let s = if self.stage == Stage::Waiting {
            self.transit.at(0.0)
        } else if !self.arm_following && !self.transit.is_stopping() {
            // Drives not yet enabled: the transit waits where it is (a stop goes on).
            self.last
        } else {
            self.transit.step()
        };
        self.last = s;
        if core.mode() != Mode::Retract {
            // Refused only outside the box, which the pre-flight's route never leaves.
            let _ = core.place(s.p_m[2]);
        }
        if self.stage == Stage::Moving && self.transit.is_done() && !self.transit.is_stopped() {
            self.stage = Stage::Arrived;
        }
        RouteStep {
            lateral_m: [s.p_m[0], s.p_m[1]],
            progress: if self.stage == Stage::Waiting {
                0.0
            } else {
                self.transit.progress()
            },
            time_left_s: (self.transit.duration_s() - self.transit.elapsed_s()).max(0.0),
            abort: core.mode() == Mode::Retract,
        }
    }

    /// Start (or go on): the core idles, and a transit a hold stopped is planned again
    /// from where it stopped.
    fn go_on(&mut self, core: &mut ControlCore) {
        if !core.idle_for_transit() {
            return;
        }
        match self.stage {
            Stage::Waiting => self.stage = Stage::Moving,
            Stage::Moving if self.transit.is_stopped() || self.transit.is_stopping() => {
                let from = self.transit.position_m();
                self.plan_from(from);
            }
            _ => {}
        }
    }
}
