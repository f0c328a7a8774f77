//! Actions change the state and queue commands for the engine; the loop's events then
//! confirm them (or say it refused).

use super::action::Action;
use super::app::{App, Overlay, Quit, ZOOM_S};
use super::forms::{check_force, ForceEntry, GainForm};
use super::jog::{save_frame, JogMode, STEPS_MM};
use super::keymap::Context;
use crate::control::CoreCommand;
use crate::cycle::Mode;
use crate::engine::command::{Command, DEFAULT_TARE_PERIODS};
use crate::engine::task_runner::TaskCommand;
use crate::event::{Label, Level};

impl App {
    /// Which keys are live now.
    pub fn context(&self) -> Context {
        match self.overlay {
            Overlay::None => Context::Main,
            Overlay::Help => Context::Help,
            Overlay::Gains(_) | Overlay::Force(_) => Context::Form,
            Overlay::ConfirmQuit => Context::Confirm,
            Overlay::Jog(_) => Context::Jog,
        }
    }

    fn send(&mut self, c: Command) {
        self.outbox.push(c);
    }

    fn core(&mut self, c: CoreCommand) {
        self.send(Command::Core(c));
    }

    pub fn update(&mut self, a: Action) {
        match a {
            Action::EStop => self.e_stop(),
            Action::Start => self.start_run(),
            Action::Hold => self.core(CoreCommand::Hold),
            Action::Retract => self.core(CoreCommand::Retract),
            Action::Controller(k) => self.core(CoreCommand::SetController(k)),
            Action::ForceStep(dir) => {
                let f = self.f_d_target_n + f64::from(dir) * self.cfg.f_d_step_n;
                self.ask_force(f);
            }
            Action::OpenForceEntry => self.overlay = Overlay::Force(ForceEntry::default()),
            Action::OpenGainEditor => {
                self.gains_from_loop();
                self.overlay = Overlay::Gains(GainForm::default());
            }
            Action::Tare => self.core(CoreCommand::Tare(DEFAULT_TARE_PERIODS)),
            Action::ClearFaults => self.core(CoreCommand::ClearFaults),
            Action::Mark => self.add_mark(),
            Action::TaskPauseResume => self.pause_or_resume_task(),
            Action::TaskSkip => {
                self.task_command(TaskCommand::Skip);
            }
            Action::TaskAbort => {
                if self.task_command(TaskCommand::Abort) {
                    self.task_held = false;
                }
            }
            Action::TogglePause => self.toggle_freeze(),
            Action::ZoomIn => self.zoom = self.zoom.saturating_sub(1),
            Action::ZoomOut => self.zoom = (self.zoom + 1).min(ZOOM_S.len() - 1),
            Action::ToggleHelp => {
                self.overlay = match self.overlay {
                    Overlay::Help => Overlay::None,
                    _ => Overlay::Help,
                }
            }
            Action::Quit => self.ask_quit(),
            Action::QuitToReview => {
                self.review_after = true;
                self.ask_quit();
            }
            Action::ToggleJog
            | Action::JogMove(..)
            | Action::JogStep
            | Action::JogFrame
            | Action::TouchOff
            | Action::SaveFrame
            | Action::ClearPoints => self.jog(a),
            Action::Input(_)
            | Action::Backspace
            | Action::Submit
            | Action::Cancel
            | Action::Up
            | Action::Down => self.form(a),
        }
    }

    /// Holds, and cancels a quit that is waiting for the retract.
    fn e_stop(&mut self) {
        self.core(CoreCommand::Hold);
        self.overlay = Overlay::None;
        if self.quit == Quit::Retracting {
            self.quit = Quit::Running;
            self.set_note(Level::Warning, "E-STOP: holding; the quit is cancelled");
        } else {
            self.set_note(Level::Warning, "E-STOP: holding");
        }
    }

    /// Sent even with faults latched; the note says what to do first.
    fn start_run(&mut self) {
        if self.faults_latched() {
            self.set_note(Level::Warning, "faults are latched: clear them first (c)");
        }
        self.core(CoreCommand::Start);
    }

    /// A numbered mark in the log, to find a moment again in the review.
    fn add_mark(&mut self) {
        self.marks += 1;
        let label = format!("mark {}", self.marks);
        self.send(Command::Mark(Label::new(&label)));
        self.set_note(Level::Info, format!("{label} sent to the log"));
    }

    /// Without a task loaded nothing is sent, so the held flag stays as it was.
    fn pause_or_resume_task(&mut self) {
        let c = if self.task_held {
            TaskCommand::Resume
        } else {
            TaskCommand::Pause
        };
        if self.task_command(c) {
            self.task_held = c == TaskCommand::Pause;
        }
    }

    /// Freezes the charts on a copy of the history, or lets them run on.
    fn toggle_freeze(&mut self) {
        self.frozen = match self.frozen {
            Some(_) => None,
            None => Some(self.history.as_slice().to_vec()),
        };
    }

    /// The jog panel's actions: the moves go to the loop, which checks them.
    fn jog(&mut self, a: Action) {
        let Some(cfg) = self.cfg.setup.clone() else {
            self.set_note(Level::Warning, "this console cannot set the cell up");
            return;
        };
        let mut mode = match self.overlay {
            Overlay::Jog(m) => m,
            _ => JogMode::default(),
        };
        match a {
            Action::ToggleJog => {
                if matches!(self.overlay, Overlay::Jog(_)) {
                    self.overlay = Overlay::None;
                } else {
                    self.overlay = Overlay::Jog(mode);
                    self.set_note(
                        Level::Info,
                        "jog: the force loop must be idle; Space stops a move",
                    );
                }
                return;
            }
            Action::JogMove(axis, dir) => {
                let d = mode.step_m(&cfg.work, usize::from(axis), f64::from(dir));
                self.send(Command::Jog(d));
            }
            Action::JogStep => mode.step = (mode.step + 1) % STEPS_MM.len(),
            Action::JogFrame => mode.base = !mode.base,
            Action::TouchOff => {
                self.send(Command::Touch);
                self.set_note(Level::Info, "touching off down the tool axis");
            }
            Action::SaveFrame => match save_frame(&cfg, &self.teach, self.replace_frame) {
                Ok(line) => {
                    self.replace_frame = false;
                    self.set_note(Level::Info, line);
                }
                Err(e) => {
                    self.replace_frame = e.ends_with("w again replaces it");
                    self.set_note(Level::Warning, format!("frame not saved: {e}"));
                }
            },
            Action::ClearPoints => {
                self.teach.clear();
                self.set_note(Level::Info, "teach points forgotten");
            }
            _ => {}
        }
        self.overlay = Overlay::Jog(mode);
    }

    /// Sends a task command; without a task, says so and sends nothing.
    fn task_command(&mut self, c: TaskCommand) -> bool {
        if self.cfg.task.is_none() {
            self.set_note(Level::Warning, "no task loaded (saac --task FILE)");
            return false;
        }
        self.send(Command::Task(c));
        let what = match c {
            TaskCommand::Pause => "task: pause sent",
            TaskCommand::Resume => "task: resume sent (it moves once TRACKING)",
            TaskCommand::Skip => "task: skip to the next pass sent",
            TaskCommand::Abort => "task: abort sent (retracting)",
        };
        self.set_note(Level::Info, what);
        true
    }

    fn ask_force(&mut self, f_n: f64) {
        match check_force(f_n, self.cfg.force_max_n) {
            Ok(f) => {
                self.f_d_target_n = f;
                self.core(CoreCommand::SetForce(f));
            }
            Err(e) => self.set_note(Level::Warning, format!("refused: {e}")),
        }
    }

    fn ask_quit(&mut self) {
        match self.quit {
            // A second quit during the retract: stop where it is.
            Quit::Retracting => {
                self.quit = Quit::Exit;
                self.set_note(Level::Warning, "quit now: holding where it is");
            }
            Quit::Exit => {}
            Quit::Running if self.in_contact() && !self.engine_ended => self.overlay = Overlay::ConfirmQuit,
            Quit::Running => self.begin_quit(),
        }
    }

    /// Retract first, unless there is nothing to retract from.
    fn begin_quit(&mut self) {
        self.overlay = Overlay::None;
        let at_rest = match self.latest() {
            None => true,
            // Never started: the arm is still at its start height.
            Some(c) => c.mode == Mode::Idle || (c.mode == Mode::Retract && self.at_safe_height(c)),
        };
        if at_rest || self.engine_ended {
            self.quit = Quit::Exit;
        } else {
            self.core(CoreCommand::Retract);
            self.quit = Quit::Retracting;
            self.set_note(
                Level::Info,
                "retracting to the safe height before quitting (q again: stop here)",
            );
        }
    }

    /// The console's wall-clock bound on the retract ran out.
    pub fn retract_timed_out(&mut self) {
        if self.quit == Quit::Retracting {
            self.quit = Quit::Exit;
            self.set_note(
                Level::Warning,
                "the retract did not finish in time: holding where it is",
            );
        }
    }

    fn form(&mut self, a: Action) {
        let gains = self.gains;
        let force_max = self.cfg.force_max_n;
        let mut send = None;
        let mut force = None;
        match (&mut self.overlay, a) {
            (Overlay::ConfirmQuit, Action::Submit) => return self.begin_quit(),
            (Overlay::ConfirmQuit, Action::Cancel) => self.overlay = Overlay::None,
            (Overlay::Gains(_) | Overlay::Force(_), Action::Cancel) => self.overlay = Overlay::None,
            (Overlay::Gains(g), Action::Up) => g.up(),
            (Overlay::Gains(g), Action::Down) => g.down(),
            (Overlay::Gains(g), Action::Input(c)) => g.field.input(c),
            (Overlay::Gains(g), Action::Backspace) => g.field.backspace(),
            (Overlay::Gains(g), Action::Submit) => send = g.submit(&gains),
            (Overlay::Force(e), Action::Input(c)) => e.field.input(c),
            (Overlay::Force(e), Action::Backspace) => e.field.backspace(),
            (Overlay::Force(e), Action::Submit) => force = e.submit(force_max),
            _ => {}
        }
        if let Some((g, v)) = send {
            self.gains = g.set(self.gains, v);
            self.send(Command::Gain(g, v));
        }
        if let Some(f) = force {
            self.overlay = Overlay::None;
            self.ask_force(f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Refused;
    use crate::cycle::{ControllerKind, Cycle, Phase};
    use crate::engine::{Confirmation, Record};
    use crate::profile::Gains;
    use crate::ui::app::AppConfig;

    fn cfg() -> AppConfig {
        AppConfig {
            profile_name: "t".into(),
            backend: "sim".into(),
            period_s: 0.005,
            band_frac: 0.05,
            start_x_m: 0.0,
            safe_x_m: 0.05,
            retract_speed_m_per_s: 0.02,
            force_max_n: Some(40.0),
            f_d_n: 10.0,
            f_d_step_n: 1.0,
            gains: Gains {
                m_kg: 5.0,
                b_n_s_per_m: 600.0,
                k_n_per_m: 1500.0,
                k_p: 5.0,
                k_d_s: 0.2,
                alpha: 1.0,
                beta: 1.0,
            },
            controller: ControllerKind::Saac,
            log: None,
            task: None,
            sensor_noise: None,
            setup: None,
        }
    }

    fn cycle(app: &mut App, n: u64, mode: Mode, phase: Phase, x_c_m: f64) {
        let cycle = Cycle {
            n,
            t_s: n as f64 * 0.005,
            f_d_n: 10.0,
            mode,
            phase,
            x_c_m,
            ..Cycle::default()
        };
        app.ingest(&Record::Cycle {
            cycle,
            log_time_ns: 0,
        });
    }

    /// The loop's word on `command`: applied, or refused for `refused`.
    fn confirm(app: &mut App, command: Command, refused: Option<Refused>) {
        app.ingest(&Record::Command {
            confirmation: Confirmation {
                t_s: 1.0,
                command,
                refused,
            },
            log_time_ns: 0,
        });
    }

    #[test]
    fn quit_in_contact_asks_then_retracts_then_leaves_at_rest() {
        let mut app = App::new(cfg());
        cycle(&mut app, 0, Mode::Run, Phase::Tracking, -0.012);
        app.update(Action::Quit);
        assert_eq!(app.overlay, Overlay::ConfirmQuit);
        assert!(app.take_commands().is_empty());
        // "n" keeps it running.
        app.update(Action::Cancel);
        assert_eq!((app.overlay.clone(), app.quit), (Overlay::None, Quit::Running));
        app.update(Action::Quit);
        app.update(Action::Submit);
        assert_eq!(app.take_commands(), vec![Command::Core(CoreCommand::Retract)]);
        assert_eq!(app.quit, Quit::Retracting);
        // Climbing, then at the safe height but still moving, then at rest: leave.
        cycle(&mut app, 1, Mode::Retract, Phase::Free, 0.04);
        cycle(&mut app, 2, Mode::Retract, Phase::Free, 0.0502);
        assert_eq!(app.quit, Quit::Retracting);
        cycle(&mut app, 3, Mode::Retract, Phase::Free, 0.0502);
        assert_eq!(app.quit, Quit::Exit);
    }

    #[test]
    fn quit_before_start_leaves_at_once_and_space_cancels_a_quit() {
        let mut app = App::new(cfg());
        cycle(&mut app, 0, Mode::Idle, Phase::Free, 0.0);
        app.update(Action::Quit);
        assert_eq!(app.quit, Quit::Exit);
        assert!(app.take_commands().is_empty(), "nothing to retract from");

        let mut app = App::new(cfg());
        cycle(&mut app, 0, Mode::Run, Phase::Free, -0.002);
        app.update(Action::Quit);
        assert_eq!(
            app.quit,
            Quit::Retracting,
            "free space: no question, but a retract"
        );
        app.take_commands();
        app.update(Action::EStop);
        assert_eq!(app.take_commands(), vec![Command::Core(CoreCommand::Hold)]);
        assert_eq!(app.quit, Quit::Running);
        // q twice during a retract: stop where it is.
        app.update(Action::Quit);
        app.update(Action::Quit);
        assert_eq!(app.quit, Quit::Exit);
    }

    #[test]
    fn space_holds_from_a_form_and_closes_it() {
        let mut app = App::new(cfg());
        app.update(Action::OpenGainEditor);
        app.update(Action::Input('7'));
        app.update(Action::EStop);
        assert_eq!(app.take_commands(), vec![Command::Core(CoreCommand::Hold)]);
        assert_eq!(app.overlay, Overlay::None);
    }

    #[test]
    fn force_steps_are_checked_and_follow_the_loop() {
        let mut app = App::new(cfg());
        app.update(Action::ForceStep(1));
        app.update(Action::ForceStep(1));
        // Steps add up before the loop confirms them: 10 → 11 → 12.
        assert_eq!(
            app.take_commands(),
            vec![
                Command::Core(CoreCommand::SetForce(11.0)),
                Command::Core(CoreCommand::SetForce(12.0))
            ]
        );
        cycle(&mut app, 0, Mode::Run, Phase::Tracking, 0.0);
        confirm(&mut app, Command::Core(CoreCommand::SetForce(11.0)), None);
        confirm(
            &mut app,
            Command::Core(CoreCommand::SetForce(12.0)),
            Some(Refused::Invalid("f_d must be below the force limit")),
        );
        // The refusal goes back to what the loop last took.
        assert_eq!(app.f_d_target_n, 11.0);
        // A new segment starts at the next period of the loop.
        cycle(&mut app, 1, Mode::Run, Phase::Tracking, 0.0);
        assert_eq!(
            app.segments.shown_cause(),
            Some((crate::metrics::segments::Cause::SetPoint(11.0), 0.005))
        );
        // Down to the limit of > 0: 11 steps down would reach 0, which is refused.
        for _ in 0..11 {
            app.update(Action::ForceStep(-1));
        }
        let sent = app.take_commands();
        assert_eq!(sent.len(), 10, "{sent:?}");
        assert_eq!(sent.last(), Some(&Command::Core(CoreCommand::SetForce(1.0))));
        assert!(app
            .note
            .as_ref()
            .is_some_and(|(_, t)| t.contains("must be a finite force > 0")));
    }

    #[test]
    fn a_refused_command_says_why_on_the_note_line_and_in_the_event_list() {
        let mut app = App::new(cfg());
        cycle(&mut app, 0, Mode::Run, Phase::Tracking, 0.0);
        confirm(
            &mut app,
            Command::Core(CoreCommand::SetForce(1e9)),
            Some(Refused::Invalid("f_d must be below the force limit")),
        );
        assert_eq!(
            app.note,
            Some((
                Level::Warning,
                "the loop refused fd: f_d must be below the force limit".to_string()
            ))
        );
        assert_eq!(app.f_d_target_n, 10.0, "back to what the loop last took");
        assert_eq!(app.events.back().map(|e| e.text.as_str()), Some("refused fd"));
        // Latched faults name the key that clears them.
        confirm(
            &mut app,
            Command::Core(CoreCommand::Start),
            Some(Refused::Faulted),
        );
        assert_eq!(
            app.note.as_ref().map(|(_, t)| t.as_str()),
            Some("the loop refused start: faults are latched: clear them first (c)")
        );
        // A gain the loop took is the gain from then on; a refused one goes back to it.
        confirm(
            &mut app,
            Command::Gain(crate::engine::command::Gain::Kp, 4.0),
            None,
        );
        assert_eq!(app.gains.k_p, 4.0);
        app.gains.k_p = 9.0;
        confirm(
            &mut app,
            Command::Gain(crate::engine::command::Gain::Kp, 9.0),
            Some(Refused::Invalid("bad gain")),
        );
        assert_eq!(app.gains.k_p, 4.0);
    }

    /// paper-s1 has no [limits]: its ceiling is 2 × f_d = 20 N, on the keys as on a
    /// scripted command.
    #[test]
    fn a_profile_without_limits_refuses_set_points_at_its_ceiling() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml");
        let (p, _) = crate::profile::load(&path).expect("paper-s1");
        let mut app = App::new(AppConfig::from_profile(&p, "sim", None));
        // 10 N → 19 N in steps of 1 N; the tenth step, to 20 N, is refused.
        for _ in 0..10 {
            app.update(Action::ForceStep(1));
        }
        let sent = app.take_commands();
        assert_eq!(sent.len(), 9, "{sent:?}");
        assert_eq!(sent.last(), Some(&Command::Core(CoreCommand::SetForce(19.0))));
        assert_eq!(
            app.note,
            Some((
                Level::Warning,
                "refused: f_d = 20: must be below the force limit 20 N".to_string()
            ))
        );
        // Typed: 1e9 N is refused in the form, with the ceiling.
        app.update(Action::OpenForceEntry);
        for c in "1e9".chars() {
            app.update(Action::Input(c));
        }
        app.update(Action::Submit);
        assert!(app.take_commands().is_empty());
        assert!(matches!(
            &app.overlay,
            Overlay::Force(e) if e.field.error.as_deref()
                == Some("f_d = 1000000000: must be below the force limit 20 N")
        ));
    }

    #[test]
    fn typed_force_over_the_limit_is_refused_and_the_form_stays() {
        let mut app = App::new(cfg());
        app.update(Action::OpenForceEntry);
        for c in "45".chars() {
            app.update(Action::Input(c));
        }
        app.update(Action::Submit);
        assert!(app.take_commands().is_empty());
        assert!(matches!(&app.overlay, Overlay::Force(e) if e.field.error.is_some()));
        app.update(Action::Backspace);
        app.update(Action::Backspace);
        app.update(Action::Input('8'));
        app.update(Action::Submit);
        assert_eq!(
            app.take_commands(),
            vec![Command::Core(CoreCommand::SetForce(8.0))]
        );
        assert_eq!(app.overlay, Overlay::None);
    }

    #[test]
    fn pause_freezes_the_charts_not_the_history_and_zoom_is_bounded() {
        let mut app = App::new(cfg());
        cycle(&mut app, 0, Mode::Run, Phase::Free, 0.0);
        app.update(Action::TogglePause);
        cycle(&mut app, 1, Mode::Run, Phase::Free, 0.0);
        assert_eq!(app.chart_cycles().len(), 1);
        assert_eq!(app.latest().map(|c| c.n), Some(1));
        app.update(Action::TogglePause);
        assert_eq!(app.chart_cycles().len(), 2);
        for _ in 0..10 {
            app.update(Action::ZoomIn);
        }
        assert_eq!(app.window_s(), 2.0);
        for _ in 0..10 {
            app.update(Action::ZoomOut);
        }
        assert_eq!(app.window_s(), 60.0);
    }

    #[test]
    fn a_switch_starts_a_segment_and_lost_periods_are_counted() {
        let mut app = App::new(cfg());
        cycle(&mut app, 0, Mode::Run, Phase::Tracking, 0.0);
        let c = Cycle {
            n: 5,
            t_s: 0.025,
            controller: ControllerKind::Aac,
            mode: Mode::Run,
            ..Cycle::default()
        };
        app.ingest(&Record::Cycle {
            cycle: c,
            log_time_ns: 0,
        });
        assert_eq!(
            app.segments.shown_cause(),
            Some((
                crate::metrics::segments::Cause::Switch(ControllerKind::Aac),
                0.025
            ))
        );
        assert_eq!(app.lost, 4);
        assert!(app.events.iter().any(|e| e.text == "controller saac -> aac"));
    }
}
