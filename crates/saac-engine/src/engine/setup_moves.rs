//! Setting the cell up from the console, on the control thread: a jog (a jerk-limited
//! straight move of the tool by a step in the work frame, through the transit planner)
//! and a touch-off (`arm::probe`). Either only while the force loop idles, with no
//! fault latched and no task moving; the tool is placed each period through the core
//! (`place`, within its box) and the cell (`set_lateral`). A hold stops either within
//! its deceleration limits. Nothing allocates after `new`.

use crate::backend::Backend;
use saac_core::control::{ControlCore, Feedback, Refused};
use saac_core::cycle::Mode;
use saac_core::event::EventKind;
use saac_core::probe::{Probe, ProbeSettings, ProbeState};
use saac_core::transit::{Limits, Transit, TransitError};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Moving {
    None,
    Jog,
    Touch,
}

pub struct SetupMoves {
    jog: Transit,
    probe_settings: ProbeSettings,
    probe: Option<Probe>,
    moving: Moving,
    /// The tool's lateral command over the part (the force loop owns only the height).
    lateral_m: [f64; 2],
    /// Whether the tool has left the start pose's lateral place.
    moved: bool,
    /// A hold stopped the move in progress.
    held: bool,
    /// Where the jog goes: its last period lands there exactly.
    target_m: [f64; 3],
}

impl SetupMoves {
    /// Built before the run: the planner's storage (this allocates).
    pub fn new(jog: Limits, probe: ProbeSettings, period_s: f64) -> Result<SetupMoves, TransitError> {
        Ok(SetupMoves {
            jog: Transit::empty(jog, period_s)?,
            probe_settings: probe,
            probe: None,
            moving: Moving::None,
            lateral_m: [0.0, 0.0],
            moved: false,
            held: false,
            target_m: [0.0; 3],
        })
    }

    pub fn is_moving(&self) -> bool {
        self.moving != Moving::None
    }

    /// The tool was jogged off the start pose (a task's route starts from there).
    pub fn moved(&self) -> bool {
        self.moved
    }

    fn check_idle(&self, core: &ControlCore, task_busy: bool) -> Result<(), Refused> {
        if !core.faults().is_empty() {
            return Err(Refused::Faulted);
        }
        if core.mode() != Mode::Idle || task_busy {
            return Err(Refused::Invalid("only while the force loop is idle"));
        }
        if self.is_moving() {
            return Err(Refused::Invalid("a jog or a touch-off is moving: wait, or hold"));
        }
        Ok(())
    }

    /// A jog by `d_m` (work frame: lateral x, y and the height), checked before it moves:
    /// inside the core's box, and the whole line through the cell's kinematics.
    pub fn jog(
        &mut self,
        d_m: [f64; 3],
        core: &ControlCore,
        backend: &dyn Backend,
        task_busy: bool,
    ) -> Result<(), Refused> {
        self.check_idle(core, task_busy)?;
        if !d_m.iter().all(|v| v.is_finite()) {
            return Err(Refused::Invalid("a jog step that is not finite"));
        }
        let from = [self.lateral_m[0], self.lateral_m[1], core.x_c_m()];
        let to = [from[0] + d_m[0], from[1] + d_m[1], from[2] + d_m[2]];
        if !core.in_box(to[2]) {
            return Err(Refused::Invalid("outside the workspace box (limits.box_m)"));
        }
        backend.reachable(from, to).map_err(Refused::Invalid)?;
        self.jog
            .replan(&[from, to])
            .map_err(|_| Refused::Invalid("the jog cannot be planned"))?;
        self.moving = Moving::Jog;
        self.held = false;
        self.target_m = to;
        Ok(())
    }

    /// A touch-off down the normal from where the tool is.
    pub fn touch(&mut self, core: &ControlCore, task_busy: bool) -> Result<(), Refused> {
        self.check_idle(core, task_busy)?;
        if !core.in_box(core.x_c_m() - self.probe_settings.range_m) {
            return Err(Refused::Invalid(
                "the probe's range leaves the workspace box (limits.box_m)",
            ));
        }
        self.probe = Some(Probe::new(self.probe_settings, core.x_c_m()));
        self.moving = Moving::Touch;
        self.held = false;
        Ok(())
    }

    /// One period, after the read: the tool placed, and an event when a move ends.
    pub fn step(
        &mut self,
        core: &mut ControlCore,
        backend: &mut dyn Backend,
        fb: &Feedback,
    ) -> Option<EventKind> {
        if core.mode() == Mode::Hold && self.is_moving() && !self.held {
            self.held = true;
            self.jog.stop();
            if let Some(p) = self.probe.as_mut() {
                p.stop();
            }
        }
        // Drives not yet enabled: the move waits where it is, as a task's transit does.
        if !backend.following() && !self.held {
            return None;
        }
        match self.moving {
            Moving::None => None,
            Moving::Jog => {
                let mut s = self.jog.step();
                if s.done && !self.held {
                    s.p_m = self.target_m;
                }
                self.lateral_m = [s.p_m[0], s.p_m[1]];
                self.moved |= self.lateral_m != [0.0, 0.0];
                let _ = backend.set_lateral(self.lateral_m);
                let _ = core.place(s.p_m[2]);
                s.done.then(|| {
                    self.moving = Moving::None;
                    EventKind::Jogged {
                        x_m: s.p_m[0],
                        y_m: s.p_m[1],
                        z_m: s.p_m[2],
                    }
                })
            }
            Moving::Touch => self.step_touch(core, fb),
        }
    }

    fn step_touch(&mut self, core: &mut ControlCore, fb: &Feedback) -> Option<EventKind> {
        let p = self.probe.as_mut()?;
        let x_c = p.step(fb.x_m, fb.f_n - core.tare_offset_n());
        let _ = core.place(x_c);
        if !p.is_over() {
            return None;
        }
        self.moving = Moving::None;
        let [x_m, y_m] = self.lateral_m;
        Some(match (p.state(), p.result()) {
            _ if self.held => EventKind::Warning("the touch-off was stopped by a hold"),
            (ProbeState::Done, Some(r)) => EventKind::Touched {
                x_m,
                y_m,
                contact_x_m: r.contact_x_m,
                overtravel_m: r.overtravel_m,
            },
            _ => EventKind::NoContact {
                range_m: self.probe_settings.range_m,
            },
        })
    }
}
