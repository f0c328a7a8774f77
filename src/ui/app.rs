//! The console's state: what it has seen of the run (its own bounded history, the
//! segment metrics, the events) and what the operator is doing (forms, pause, zoom,
//! quit). It reads no clock and touches no terminal, so screens are reproducible.

use std::collections::VecDeque;

use super::forms::{ForceEntry, GainForm};
use super::history::History;
use super::phase::ShownPhase;
use super::segment::{Figures, LiveSegments};
use crate::control::{CoreCommand, Refused};
use crate::cycle::{ControllerKind, Cycle, Mode, Phase, TaskState};
use crate::device::LinkStatus;
use crate::engine::command::{Command, Confirmation};
use crate::engine::task_runner::TaskCommand;
use crate::engine::Record;
use crate::event::{self, Event, EventKind, Level};
use crate::metrics::passes::{PassAccumulator, PassMetrics};
use crate::metrics::{MetricsAccumulator, Timing};
use crate::profile::{Gains, Profile};
use crate::task::error_map::ErrorMap;
use crate::task::plan::Plan;

/// Time windows of the charts, s; `z` and `Z` step through them.
pub const ZOOM_S: [f64; 6] = [2.0, 5.0, 10.0, 20.0, 30.0, 60.0];
const DEFAULT_ZOOM: usize = 2;
/// How much of the run the console keeps: the widest zoom.
pub const HISTORY_S: f64 = 60.0;
/// Bound on the kept periods whatever the period (a 0.1 ms period would otherwise keep 600k).
const HISTORY_MAX_CYCLES: usize = 100_000;
/// The RMS of e_f is over this much of the newest segment.
pub const RMS_WINDOW_S: f64 = 2.0;
/// Events the events panel keeps.
const EVENTS_KEPT: usize = 64;
/// Step of the f_d keys, N.
pub const DEFAULT_FORCE_STEP_N: f64 = 1.0;

/// What the console knows of the cell before the first period.
#[derive(Debug, Clone, PartialEq)]
pub struct AppConfig {
    pub profile_name: String,
    pub backend: String,
    pub period_s: f64,
    pub band_frac: f64,
    pub start_x_m: f64,
    pub safe_x_m: f64,
    pub retract_speed_m_per_s: f64,
    pub force_max_n: Option<f64>,
    pub f_d_n: f64,
    pub f_d_step_n: f64,
    pub gains: Gains,
    pub controller: ControllerKind,
    /// The log file as shown, or `None` without a log.
    pub log: Option<String>,
    /// The simulated sensor's noise floor, for the report (the simulator only).
    pub sensor_noise: Option<crate::report::NoiseFloor>,
    /// The polishing task the loop runs, if any.
    pub task: Option<Plan>,
    /// Setting the cell up (`j`): the work frame and where a taught frame goes.
    pub setup: Option<super::jog::SetupConfig>,
}

impl AppConfig {
    pub fn from_profile(p: &Profile, backend: &str, log: Option<String>) -> Self {
        AppConfig {
            profile_name: p.name.clone(),
            backend: backend.to_string(),
            period_s: p.control.period_s,
            band_frac: p.phase.band_frac,
            start_x_m: p.start.x_m,
            safe_x_m: p.safe_x_m(),
            retract_speed_m_per_s: p.start.retract_speed_m_per_s,
            force_max_n: Some(p.force_ceiling_n()),
            f_d_n: p.set_point.f_d_n,
            f_d_step_n: DEFAULT_FORCE_STEP_N,
            gains: p.control.gains,
            controller: p.control.controller,
            log,
            task: None,
            sensor_noise: crate::report::NoiseFloor::of(p),
            setup: None,
        }
    }
}

/// A form or dialog over the live view.
#[derive(Debug, Clone, PartialEq)]
pub enum Overlay {
    None,
    Help,
    Gains(GainForm),
    Force(ForceEntry),
    ConfirmQuit,
    Jog(super::jog::JogMode),
}

/// Where a quit stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quit {
    Running,
    /// Retract sent; waiting for x_c to reach the safe height.
    Retracting,
    /// Send Stop and leave.
    Exit,
}

/// One line of the events panel.
#[derive(Debug, Clone, PartialEq)]
pub struct EventLine {
    /// Time of the newest of the repeats.
    pub t_s: f64,
    pub level: Level,
    pub text: String,
    /// How many times in a row it happened (a limit that acts again and again).
    pub count: u32,
}

#[derive(Debug, Clone)]
pub struct App {
    pub(crate) cfg: AppConfig,
    pub(crate) history: History,
    /// The charts' data while paused: a copy of the history at the pause.
    pub(crate) frozen: Option<Vec<Cycle>>,
    pub(crate) zoom: usize,
    /// The shown phase and the time it began.
    pub(crate) shown: Option<(ShownPhase, f64)>,
    /// The whole run so far, for the loop-health figures.
    pub(crate) run: MetricsAccumulator,
    /// The run cut into segments as the report and the review cut it.
    pub(crate) segments: LiveSegments,
    /// Gains and f_d as last asked for (the loop's confirmations keep or revert them).
    pub(crate) gains: Gains,
    pub(crate) f_d_target_n: f64,
    f_d_confirmed_n: f64,
    gains_confirmed: Gains,
    pub(crate) events: VecDeque<EventLine>,
    pub(crate) warnings: Vec<String>,
    pub(crate) overlay: Overlay,
    pub(crate) quit: Quit,
    pub(crate) outbox: Vec<Command>,
    /// The newest feedback for the operator (a refusal, a hint).
    pub(crate) note: Option<(Level, String)>,
    pub(crate) marks: u32,
    /// Periods the viewer ring lost (the console lagged; the log has them).
    pub(crate) lost: u64,
    pub(crate) log_size_bytes: Option<u64>,
    /// The engine has finished (a signal, or the end of the quit).
    pub(crate) engine_ended: bool,
    /// The operator quit with L: the review opens after the console.
    pub(crate) review_after: bool,
    /// The task's force error over the part, for the whole task (fixed size).
    pub(crate) error_map: Option<ErrorMap>,
    /// Figures of each pass so far.
    pub(crate) passes: PassAccumulator,
    /// The operator paused the task (P); P again resumes.
    pub(crate) task_held: bool,
    /// The link to the cell (`None`: the simulator in process has none).
    pub(crate) link: Option<LinkStatus>,
    /// Why the cell could not be connected, until a retry.
    pub(crate) connect_error: Option<String>,
    /// Touched points for the part's frame (base frame), and whether the next save may
    /// replace the frame file.
    pub(crate) teach: Vec<[f64; 3]>,
    pub(crate) replace_frame: bool,
}

impl App {
    pub fn new(cfg: AppConfig) -> Self {
        let keep = ((HISTORY_S / cfg.period_s).ceil() as usize).clamp(1, HISTORY_MAX_CYCLES);
        App {
            history: History::new(keep),
            frozen: None,
            zoom: DEFAULT_ZOOM,
            shown: None,
            run: MetricsAccumulator::new([0.0, 0.0], cfg.band_frac, cfg.period_s),
            segments: LiveSegments::new(cfg.band_frac, cfg.period_s, cfg.f_d_n),
            gains: cfg.gains,
            gains_confirmed: cfg.gains,
            f_d_target_n: cfg.f_d_n,
            f_d_confirmed_n: cfg.f_d_n,
            events: VecDeque::with_capacity(EVENTS_KEPT),
            warnings: Vec::new(),
            overlay: Overlay::None,
            quit: Quit::Running,
            outbox: Vec::new(),
            note: None,
            marks: 0,
            lost: 0,
            log_size_bytes: None,
            engine_ended: false,
            review_after: false,
            error_map: cfg.task.as_ref().map(ErrorMap::for_plan),
            passes: PassAccumulator::default(),
            task_held: false,
            link: None,
            connect_error: None,
            teach: Vec::new(),
            replace_frame: false,
            cfg,
        }
    }

    /// The state of the link to the cell, as the console's connector or the loop says.
    pub fn set_link(&mut self, l: LinkStatus) {
        self.link = Some(l);
        if l != LinkStatus::Lost {
            self.connect_error = None;
        }
    }

    /// The cell could not be connected: the reason stays on screen until a retry.
    pub fn set_connect_failed(&mut self, why: &str) {
        self.link = Some(LinkStatus::Lost);
        self.connect_error = Some(why.to_string());
        self.note = Some((Level::Error, format!("cannot connect: {why} (s: retry, q: quit)")));
        self.events.push_back(EventLine {
            t_s: self.latest().map_or(0.0, |c| c.t_s),
            level: Level::Error,
            text: format!("cannot connect: {why}"),
            count: 1,
        });
        if self.events.len() > EVENTS_KEPT {
            self.events.pop_front();
        }
    }

    /// One record from the engine's viewer ring.
    pub fn ingest(&mut self, r: &Record) {
        match r {
            Record::Cycle { cycle, .. } => self.ingest_cycle(cycle),
            Record::Event { event, .. } => self.ingest_event(event),
            Record::Command { confirmation, .. } => self.ingest_confirmation(confirmation),
            // Raw CAN frames are for the log, not the live view.
            Record::Frame { .. } => {}
        }
    }

    fn ingest_cycle(&mut self, c: &Cycle) {
        let prev_x_c_m = self.history.last().map(|p| p.x_c_m);
        if let Some(prev) = self.history.last().copied() {
            if c.n > prev.n + 1 {
                self.lost += c.n - prev.n - 1;
            }
            // The same derivation as the log's, so both list the same changes.
            event::changes(&prev, c, &mut |e| self.push_event(&e));
        }
        let phase = ShownPhase::of(c);
        if self.shown.is_none_or(|(p, _)| p != phase) {
            self.shown = Some((phase, c.t_s));
        }
        self.segments.push(c);
        self.run.push(c);
        if let Some(m) = self.error_map.as_mut() {
            m.push_cycle(c);
        }
        self.passes.push(c, self.cfg.period_s);
        if matches!(c.task, TaskState::Done | TaskState::Aborted) {
            self.task_held = false;
        }
        self.history.push(*c);
        // Done when the retract has come to rest at the safe height (the acceleration
        // limit may carry it a little past before it stops).
        let at_rest = prev_x_c_m == Some(c.x_c_m);
        if self.quit == Quit::Retracting && c.mode == Mode::Retract && at_rest && self.at_safe_height(c) {
            self.quit = Quit::Exit;
        }
    }

    fn ingest_event(&mut self, e: &Event) {
        match e.kind {
            EventKind::Warning(w) if !self.warnings.iter().any(|x| x == w) => {
                self.warnings.push(w.to_string());
            }
            EventKind::Touched {
                x_m,
                y_m,
                contact_x_m,
                ..
            } => {
                if let Some(cfg) = &self.cfg.setup {
                    self.teach
                        .push(super::jog::touched_base_m(&cfg.work, x_m, y_m, contact_x_m));
                    self.replace_frame = false;
                    self.note = Some((
                        Level::Info,
                        format!("{}: teach point {}", e.message(), self.teach.len()),
                    ));
                }
            }
            EventKind::NoContact { .. } | EventKind::Jogged { .. } => {
                let level = if matches!(e.kind, EventKind::NoContact { .. }) {
                    Level::Warning
                } else {
                    Level::Info
                };
                self.note = Some((level, e.message()));
            }
            EventKind::Link(l) => {
                self.link = Some(l);
                if l == LinkStatus::Lost {
                    self.note = Some((
                        Level::Error,
                        "the link to the cell is lost: the loop holds".to_string(),
                    ));
                }
            }
            _ => {}
        }
        self.push_event(e);
    }

    /// What the loop made of a command: the console's view follows what it took, and goes
    /// back to it on a refusal, which the note line explains.
    fn ingest_confirmation(&mut self, c: &Confirmation) {
        match (c.command, c.refused) {
            (Command::Core(CoreCommand::SetForce(v)), None) => {
                self.f_d_confirmed_n = v;
                self.f_d_target_n = v;
                self.segments.set_point(v);
            }
            (Command::Gain(g, v), None) => {
                self.gains_confirmed = g.set(self.gains_confirmed, v);
                self.gains = g.set(self.gains, v);
            }
            (cmd, Some(why)) => {
                match cmd {
                    Command::Task(TaskCommand::Pause) => self.task_held = false,
                    Command::Core(CoreCommand::SetForce(_)) => self.f_d_target_n = self.f_d_confirmed_n,
                    Command::Gain(..) => self.gains = self.gains_confirmed,
                    _ => {}
                }
                let key = if why == Refused::Faulted { " (c)" } else { "" };
                let name = cmd.describe().0;
                self.note = Some((Level::Warning, format!("the loop refused {name}: {why}{key}")));
            }
            _ => {}
        }
        self.push_event(&c.event());
    }

    fn push_event(&mut self, e: &Event) {
        let text = e.message();
        if let Some(last) = self.events.back_mut() {
            if last.text == text {
                last.count += 1;
                last.t_s = e.t_s;
                return;
            }
        }
        if self.events.len() == EVENTS_KEPT {
            self.events.pop_front();
        }
        self.events.push_back(EventLine {
            t_s: e.t_s,
            level: e.level(),
            text,
            count: 1,
        });
    }

    pub(crate) fn at_safe_height(&self, c: &Cycle) -> bool {
        // The retract stops exactly at the safe height; a micrometre of slack for rounding.
        c.x_c_m >= self.cfg.safe_x_m - 1e-6
    }

    pub fn latest(&self) -> Option<&Cycle> {
        self.history.last()
    }

    /// The gains the loop ran last period (the phase schedule moves k_p, k_d, b): the
    /// editor starts from them, as the loop applies an edit to them.
    pub(crate) fn gains_from_loop(&mut self) {
        if let Some(c) = self.history.last() {
            if c.k_p.is_finite() && c.k_d_s.is_finite() && c.b_n_s_per_m.is_finite() {
                for g in [&mut self.gains, &mut self.gains_confirmed] {
                    g.k_p = c.k_p;
                    g.k_d_s = c.k_d_s;
                    g.b_n_s_per_m = c.b_n_s_per_m;
                }
            }
        }
    }

    pub fn shown_phase(&self) -> Option<ShownPhase> {
        self.shown.map(|(p, _)| p)
    }

    /// Time spent in the shown phase, s.
    pub fn time_in_phase_s(&self) -> Option<f64> {
        let (_, since) = self.shown?;
        Some(self.latest()?.t_s - since)
    }

    pub fn in_contact(&self) -> bool {
        self.latest().is_some_and(|c| c.phase != Phase::Free)
    }

    pub(crate) fn faults_latched(&self) -> bool {
        self.latest().is_some_and(|c| !c.faults.is_empty())
    }

    /// The cycles the charts draw: the history, or its copy while paused.
    pub fn chart_cycles(&self) -> &[Cycle] {
        self.frozen.as_deref().unwrap_or(self.history.as_slice())
    }

    pub fn paused(&self) -> bool {
        self.frozen.is_some()
    }

    pub fn window_s(&self) -> f64 {
        ZOOM_S[self.zoom.min(ZOOM_S.len() - 1)]
    }

    /// The segment under way, else the last one; `None` before the first Start.
    pub fn segment_figures(&self) -> Option<Figures> {
        self.segments.figures(self.history.as_slice(), RMS_WINDOW_S)
    }

    pub fn timing(&self) -> Timing {
        self.run.finish().timing
    }

    pub fn quit_state(&self) -> Quit {
        self.quit
    }

    /// Commands queued for the engine since the last call.
    pub fn take_commands(&mut self) -> Vec<Command> {
        std::mem::take(&mut self.outbox)
    }

    /// The key reader already pushed this key's Hold on the E-stop ring: drop it from the
    /// queue, so the loop does not log a second one.
    pub fn unqueue_holds(&mut self) {
        self.outbox
            .retain(|c| !matches!(c, Command::Core(crate::control::CoreCommand::Hold)));
    }

    pub fn set_log_size(&mut self, bytes: Option<u64>) {
        self.log_size_bytes = bytes;
    }

    /// The engine has ended (a signal stopped it, or the quit finished).
    pub fn set_engine_ended(&mut self) {
        self.engine_ended = true;
    }

    pub fn set_note(&mut self, level: Level, text: impl Into<String>) {
        self.note = Some((level, text.into()));
    }

    /// The pass under way, or the last one.
    pub fn pass_figures(&self) -> Option<PassMetrics> {
        self.passes.last()
    }

    pub fn config(&self) -> &AppConfig {
        &self.cfg
    }

    /// Wall-clock bound on a quit's retract: twice the climb at the retract speed, plus
    /// time to stop and turn round. Past it the console stops the loop where it is.
    pub fn retract_timeout_s(&self) -> f64 {
        let x_c = self.latest().map_or(self.cfg.safe_x_m, |c| c.x_c_m);
        let climb_m = (self.cfg.safe_x_m - x_c).max(0.0);
        let speed = self.cfg.retract_speed_m_per_s;
        let t = if speed > 0.0 { 2.0 * climb_m / speed } else { 0.0 };
        // NaN (a bad x_c) gives the fixed part only.
        if t.is_finite() {
            t.min(600.0) + 5.0
        } else {
            5.0
        }
    }
}
