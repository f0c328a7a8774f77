//! The console's run: the engine in the background (control thread + log thread), the
//! UI loop on this thread, and an orderly end whatever ends it (a quit, a signal, a lost
//! terminal, a panic of the UI): Stop, join, finish the log, restore the terminal.

use std::io;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Context;
use std::sync::mpsc;

use crossterm::event::KeyEvent;
use ratatui::backend::{Backend, TestBackend};
use ratatui::Terminal;

use super::action::Action;
use super::app::{App, AppConfig, Overlay, Quit};
use super::input::{self, Input};
use super::keymap;
use super::script::{Poll, Runner, Step};
use super::terminal;
use crate::control::ControlCore;
use crate::cycle::Mode;
use crate::engine::sink::RunSink;
use crate::engine::{signals, Background, Command, Pace, Record, RunSpec};
use crate::event::Level;
use crate::headless::{self, LogChoice};
use crate::log::LogWriter;
use crate::metrics::MetricsAccumulator;
use crate::profile::Profile;
use crate::report::Report;
use crate::sim::Simulator;
use crate::task::plan::Plan;
use crate::task::Task;
use crate::timefmt;

/// About 30 frames a second.
const FRAME: Duration = Duration::from_millis(33);
/// The viewer ring: 20 s of periods at 200 Hz, so a stalled terminal loses nothing for a while.
const VIEW_RING: usize = 4096;
const COMMAND_RING: usize = 256;
/// How often the status bar's log size is read from the file system.
const LOG_SIZE_EVERY: Duration = Duration::from_millis(500);

#[derive(Debug, Clone)]
pub struct ConsoleOptions {
    pub profile_path: PathBuf,
    pub log: LogChoice,
    /// A key script (already parsed).
    pub script: Option<Vec<Step>>,
    /// Draw into an off-screen buffer of this size instead of the terminal (scripted runs
    /// without a terminal); the last frame is returned.
    pub offscreen: Option<(u16, u16)>,
    /// A polishing task: it starts with the operator's Start and runs on TRACKING.
    pub task: Option<Task>,
}

/// How a console run ended.
pub struct ConsoleOutcome {
    pub report: Report,
    /// The signal that stopped the loop, if one did.
    pub signal: Option<i32>,
    /// The last frame, as text, of an off-screen run.
    pub screen: Option<String>,
    /// Why a key script failed (an `until=` that timed out).
    pub script_error: Option<String>,
    /// The UI's own failure (a lost terminal, a panic), after the log was finished.
    pub ui_error: Option<String>,
    /// The operator quit with L: open the review next.
    pub review: bool,
}

type Sink = RunSink<Option<LogWriter>>;

/// Run the console on the profile's simulator until the operator quits or a signal stops it.
pub fn run(opts: &ConsoleOptions, mut profile: Profile, text: &str) -> anyhow::Result<ConsoleOutcome> {
    let backend_name = "sim";
    let start_epoch_ns = timefmt::now_epoch_ns();
    let runner = match &opts.task {
        Some(t) => Some(headless::prepare_task(&mut profile, t)?),
        None => None,
    };
    let meta = headless::run_meta(
        &profile,
        &opts.profile_path,
        text,
        backend_name,
        Pace::Realtime,
        start_epoch_ns,
        opts.task.as_ref(),
    );
    let (log_path, writer) = headless::open_log(&opts.log, &profile, &meta)?;
    let (cmd_tx, cmd_rx) = rtrb::RingBuffer::<Command>::new(COMMAND_RING);
    let (view_tx, view_rx) = rtrb::RingBuffer::<Record>::new(VIEW_RING);
    // The console waits for Start: nothing moves until the operator says so.
    let mut spec = RunSpec::new(
        ControlCore::new(&profile, Mode::Idle),
        Box::new(Simulator::new(&profile)),
        Pace::Realtime,
        None,
    );
    spec.commands = Some(cmd_rx);
    spec.viewers = vec![view_tx];
    spec.watch_signals = true;
    spec.rt = profile.realtime;
    spec.start_epoch_ns = start_epoch_ns;
    // The console outlives the task: the operator reads the figures, then quits.
    spec.task = runner;
    let metrics = MetricsAccumulator::new(
        profile.metrics.window,
        profile.phase.band_frac,
        profile.control.period_s,
    );
    let bg = Background::spawn(spec, RunSink::new(metrics, writer))?;

    let mut cfg = AppConfig::from_profile(
        &profile,
        backend_name,
        log_path.as_ref().map(|p| p.display().to_string()),
    );
    // The runner was built from the same task, so its plan is sound.
    cfg.task = opts.task.as_ref().and_then(|t| Plan::of(t).ok());
    let app = App::new(cfg);
    let mut session = Session {
        app,
        cmd_tx,
        view_rx,
        bg: Some(bg),
        script: opts.script.clone().map(Runner::new),
        script_error: None,
        log_path: log_path.clone(),
        // Only the tests set it: the one way to check from outside that a panic of the
        // UI leaves the terminal usable and the log complete.
        test_panic: std::env::var_os(TEST_PANIC_VAR).is_some(),
    };
    let (ui_error, screen) = match opts.offscreen {
        Some((w, h)) => {
            let mut t = Terminal::new(TestBackend::new(w, h)).context("off-screen terminal")?;
            let err = session.drive(&mut t, false);
            (err, Some(screen_text(t.backend())))
        }
        None => {
            terminal::install_panic_hook();
            match terminal::enter() {
                Ok(mut t) => {
                    let err = session.drive(&mut t, true);
                    terminal::leave(t);
                    (err, None)
                }
                Err(e) => (Some(format!("cannot set up the terminal: {e}")), None),
            }
        }
    };
    let outcome = session.finish(&profile, log_path)?;
    Ok(ConsoleOutcome {
        ui_error: ui_error.or(outcome.1),
        screen,
        ..outcome.0
    })
}

struct Session {
    app: App,
    cmd_tx: rtrb::Producer<Command>,
    view_rx: rtrb::Consumer<Record>,
    bg: Option<Background<Sink>>,
    script: Option<Runner>,
    script_error: Option<String>,
    log_path: Option<PathBuf>,
    test_panic: bool,
}

/// Set (to anything) to make the UI thread panic after its first frame.
pub const TEST_PANIC_VAR: &str = "SAAC_TEST_UI_PANIC";

impl Session {
    /// The UI loop, caught: whatever happens in it, the caller then stops the engine.
    /// Returns the UI's failure, if any.
    fn drive<B: Backend>(&mut self, t: &mut Terminal<B>, input: bool) -> Option<String> {
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.ui_loop(t, input))) {
            Ok(Ok(())) => None,
            Ok(Err(e)) => Some(format!("terminal: {e}")),
            Err(p) => Some(format!(
                "the console panicked: {}",
                p.downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_default()
            )),
        }
    }

    fn engine_finished(&self) -> bool {
        self.bg.as_ref().is_none_or(|b| b.is_finished())
    }

    fn ui_loop<B: Backend>(&mut self, t: &mut Terminal<B>, input: bool) -> io::Result<()> {
        let reader = if input { Some(input::spawn()?) } else { None };
        let mut next_frame = Instant::now();
        let mut next_size = Instant::now();
        let mut retract_deadline: Option<Instant> = None;
        loop {
            let now = Instant::now();
            let timeout = next_frame.saturating_duration_since(now);
            match &reader {
                Some(r) => match r.rx.recv_timeout(timeout) {
                    Ok(first) => {
                        // Everything queued, so that a burst of keys is not spread over frames.
                        for i in std::iter::once(first).chain(r.rx.try_iter()) {
                            match i {
                                Input::Key(k) => self.key(k),
                                Input::Gone(why) => return Err(io::Error::other(why)),
                            }
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(io::Error::other("the key reader ended"));
                    }
                },
                None => std::thread::sleep(timeout),
            }
            self.script_step(input);
            // Sent before drawing: the E-stop does not wait for a frame.
            self.send_commands();

            let now = Instant::now();
            if now >= next_frame {
                while let Ok(r) = self.view_rx.pop() {
                    self.app.ingest(&r);
                }
                if now >= next_size {
                    self.app.set_log_size(log_size(self.log_path.as_deref()));
                    next_size = now + LOG_SIZE_EVERY;
                }
                t.draw(|f| f.render_widget(&self.app, f.area()))?;
                if self.test_panic {
                    panic!("{TEST_PANIC_VAR} is set");
                }
                // No burst of catch-up frames after a stall.
                next_frame = (next_frame + FRAME).max(now);
            }

            match self.app.quit_state() {
                Quit::Exit => return Ok(()),
                Quit::Retracting => {
                    let d = *retract_deadline
                        .get_or_insert_with(|| now + Duration::from_secs_f64(self.app.retract_timeout_s()));
                    if now >= d {
                        self.app.retract_timed_out();
                    }
                }
                Quit::Running => retract_deadline = None,
            }
            if self.engine_finished() {
                // A signal (or a failure) ended the loop: show its last periods, then leave.
                while let Ok(r) = self.view_rx.pop() {
                    self.app.ingest(&r);
                }
                self.app.set_engine_ended();
                self.app.set_note(Level::Warning, "the control loop has ended");
                t.draw(|f| f.render_widget(&self.app, f.area()))?;
                return Ok(());
            }
        }
    }

    fn key(&mut self, k: KeyEvent) {
        if let Some(a) = keymap::action(self.app.context(), k) {
            self.app.update(a);
        }
    }

    /// One step of the key script per loop turn, like a fast typist.
    fn script_step(&mut self, interactive: bool) {
        let Some(runner) = self.script.as_mut() else {
            return;
        };
        match runner.poll(Instant::now(), self.app.shown_phase()) {
            Poll::Press(k) => self.key(k),
            Poll::Pending => {}
            Poll::Done => {
                self.script = None;
                // Without a keyboard nobody else can quit.
                if !interactive {
                    self.quit_confirmed();
                }
            }
            Poll::TimedOut(msg) => {
                self.script = None;
                self.app.set_note(Level::Error, msg.clone());
                self.script_error = Some(msg);
                self.quit_confirmed();
            }
        }
    }

    /// Quit, answering yes if asked.
    fn quit_confirmed(&mut self) {
        if self.app.quit_state() == Quit::Running {
            self.app.update(Action::Quit);
            if self.app.overlay == Overlay::ConfirmQuit {
                self.app.update(Action::Submit);
            }
        }
    }

    fn send_commands(&mut self) {
        for c in self.app.take_commands() {
            if self.cmd_tx.push(c).is_err() {
                let (name, _) = c.describe();
                self.app
                    .set_note(Level::Error, format!("command ring full: {name} not sent"));
            }
        }
    }

    /// Stop the loop (it holds), wait for it, finish the log, and make the report.
    fn finish(
        mut self,
        profile: &Profile,
        log_path: Option<PathBuf>,
    ) -> anyhow::Result<(ConsoleOutcome, Option<String>)> {
        let bg = self.bg.take().context("the engine was already joined")?;
        if signals::requested().is_some() {
            // A signal is stopping the loop on its own (and logging which one): let it.
            let t0 = Instant::now();
            while !bg.is_finished() && t0.elapsed() < Duration::from_secs(1) {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        if !bg.is_finished() {
            let t0 = Instant::now();
            // The loop takes 16 commands a period: a full ring empties within milliseconds.
            while self.cmd_tx.push(Command::Stop).is_err() && t0.elapsed() < Duration::from_secs(1) {
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        let out = bg.join()?;
        let failure = out.failure();
        let stats = out.stats;
        let report = headless::finish(&profile.name, out.sink, log_path.as_deref())?;
        Ok((
            ConsoleOutcome {
                report,
                signal: stats.and_then(|s| s.signal),
                screen: None,
                script_error: self.script_error,
                ui_error: None,
                review: self.app.review_after,
            },
            failure.map(|f| f.to_string()),
        ))
    }
}

fn log_size(path: Option<&Path>) -> Option<u64> {
    std::fs::metadata(path?).ok().map(|m| m.len())
}

/// The off-screen buffer as lines of text, trailing blanks trimmed.
pub fn screen_text(b: &TestBackend) -> String {
    let buf = b.buffer();
    let mut out = String::new();
    for y in 0..buf.area.height {
        let mut line = String::new();
        for x in 0..buf.area.width {
            line.push_str(buf[(x, y)].symbol());
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}
