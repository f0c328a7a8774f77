//! Actions change the state and queue commands for the engine; the loop's events then
//! confirm them (or say it refused).

use super::action::Action;
use super::app::{App, Overlay, Quit, ZOOM_S};
use super::forms::{check_force, ForceEntry, GainForm};
use super::keymap::Context;
use crate::control::CoreCommand;
use crate::cycle::Mode;
use crate::engine::command::{Command, DEFAULT_TARE_PERIODS};
use crate::event::{Label, Level};

impl App {
    /// Which keys are live now.
    pub fn context(&self) -> Context {
        match self.overlay {
            Overlay::None => Context::Main,
            Overlay::Help => Context::Help,
            Overlay::Gains(_) | Overlay::Force(_) => Context::Form,
            Overlay::ConfirmQuit => Context::Confirm,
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
            Action::EStop => {
                self.core(CoreCommand::Hold);
                self.overlay = Overlay::None;
                if self.quit == Quit::Retracting {
                    self.quit = Quit::Running;
                    self.set_note(Level::Warning, "E-STOP: holding; the quit is cancelled");
                } else {
                    self.set_note(Level::Warning, "E-STOP: holding");
                }
            }
            Action::Start => {
                if self.faults_latched() {
                    self.set_note(Level::Warning, "faults are latched: clear them first (c)");
                }
                self.core(CoreCommand::Start);
            }
            Action::Hold => self.core(CoreCommand::Hold),
            Action::Retract => self.core(CoreCommand::Retract),
            Action::Controller(k) => self.core(CoreCommand::SetController(k)),
            Action::ForceStep(dir) => {
                let f = self.f_d_target_n + f64::from(dir) * self.cfg.f_d_step_n;
                self.ask_force(f);
            }
            Action::OpenForceEntry => self.overlay = Overlay::Force(ForceEntry::default()),
            Action::OpenGainEditor => self.overlay = Overlay::Gains(GainForm::default()),
            Action::Tare => self.core(CoreCommand::Tare(DEFAULT_TARE_PERIODS)),
            Action::ClearFaults => self.core(CoreCommand::ClearFaults),
            Action::Mark => {
                self.marks += 1;
                let label = format!("mark {}", self.marks);
                self.send(Command::Mark(Label::new(&label)));
                self.set_note(Level::Info, format!("{label} sent to the log"));
            }
            Action::TogglePause => {
                self.frozen = match self.frozen {
                    Some(_) => None,
                    None => Some(self.history.as_slice().to_vec()),
                };
            }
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
            Action::Input(_)
            | Action::Backspace
            | Action::Submit
            | Action::Cancel
            | Action::Up
            | Action::Down => self.form(a),
        }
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
