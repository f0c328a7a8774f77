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
use super::input::Reader;
use super::keymap;
use super::script::{Poll, Runner, Step};
use super::terminal;
use crate::cell::open as cell_open;
use crate::cycle::Mode;
use crate::device::LinkStatus;
use crate::engine::build::RunPlan;
use crate::engine::sink::RunSink;
use crate::engine::{signals, Background, Command, Pace, Record};
use crate::event::Level;
use crate::log::LogWriter;
use crate::metrics::MetricsAccumulator;
use crate::profile::Profile;
use crate::report::Report;
use crate::run_setup::{self, LogChoice};
use crate::task::plan::Plan;
use crate::task::Task;
use crate::timefmt;

/// About 30 frames a second.
const FRAME: Duration = Duration::from_millis(33);
/// The viewer ring: 20 s of periods at 200 Hz, so a stalled terminal loses nothing for a while.
const VIEW_RING: usize = 4096;
const COMMAND_RING: usize = 256;
/// The key reader's Holds: one is enough; a few more take key repeat before a period.
const ESTOP_RING: usize = 16;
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
    /// `--live`: the listener, bound before the run.
    pub live: Option<std::sync::Arc<std::net::TcpListener>>,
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
    /// The cell never connected: why (the exit status is 1).
    pub connect_error: Option<String>,
}

type Sink = RunSink<Option<LogWriter>>;

/// Where the console stands with the cell.
enum Conn {
    /// The connector thread is opening the cell; its answer comes on the channel.
    Connecting(mpsc::Receiver<Result<Box<dyn crate::backend::Backend>, String>>),
    /// It could not (or has not tried yet): the reason is on screen; `s` tries again.
    Failed,
    /// The engine runs on the cell.
    Running,
}

/// What the engine needs once the cell is connected (taken when it starts).
struct Pending {
    profile: Profile,
    runner: Option<crate::engine::task_runner::TaskRunner>,
    writer: Option<LogWriter>,
    start_epoch_ns: u64,
    /// The live view's ring (`--live`), for the engine's frame viewers.
    live_ring: Option<rtrb::Producer<Record>>,
}

/// Run the console on the profile's cell until the operator quits or a signal stops it.
pub fn run(opts: &ConsoleOptions, mut profile: Profile, text: &str) -> anyhow::Result<ConsoleOutcome> {
    // The UI, and every thread it starts (key reader, connector, log), stay off the
    // control thread's CPU; the control thread pins itself there.
    if let Some(cpu) = profile.realtime.cpu {
        let _ = crate::io::runtime::keep_off_cpu(cpu);
    }
    let info = cell_open::info(&profile);
    let backend_name = info.kind;
    let start_epoch_ns = timefmt::now_epoch_ns();
    let runner = match &opts.task {
        Some(t) => Some(run_setup::prepare_task(&mut profile, t)?),
        None => None,
    };
    let meta = run_setup::run_meta(
        &profile,
        &opts.profile_path,
        text,
        backend_name,
        Pace::Realtime,
        start_epoch_ns,
        opts.task.as_ref(),
    );
    let (log_path, mut writer) = run_setup::open_log(&opts.log, &profile, &meta)?;
    if let (true, Some(w)) = (run_setup::log_frames(&profile), writer.as_mut()) {
        run_setup::add_can_channels(w)?;
    }
    let mut app = App::new(app_config(opts, &profile, &info.label(), log_path.as_deref()));
    let metrics = run_setup::settings(&profile).metrics();
    let (cmd_tx, cmd_rx) = rtrb::RingBuffer::<Command>::new(COMMAND_RING);
    let (view_tx, view_rx) = rtrb::RingBuffer::<Record>::new(VIEW_RING);
    let (estop_tx, estop_rx) = rtrb::RingBuffer::<Command>::new(ESTOP_RING);
    let is_sim = profile.cell.is_sim();
    let (live, live_ring, live_notes) = start_live(opts, &meta, &profile, &mut app)?;
    let mut session = Session {
        live,
        live_notes,
        app: {
            if !is_sim {
                app.set_link(LinkStatus::Connecting);
            }
            app
        },
        cmd_tx,
        view_rx,
        estop_tx: Some(estop_tx),
        engine_ends: Some((cmd_rx, view_tx, estop_rx)),
        bg: None,
        conn: Conn::Failed,
        pending: Some(Pending {
            profile,
            runner,
            writer,
            start_epoch_ns,
            live_ring,
        }),
        metrics: Some(metrics),
        connect_error: None,
        script: opts.script.clone().map(Runner::new),
        script_error: None,
        log_path: log_path.clone(),
        // Only the tests set it: the one way to check from outside that a panic of the
        // UI leaves the terminal usable and the log complete.
        test_panic: std::env::var_os(TEST_PANIC_VAR).is_some(),
    };
    if is_sim {
        // In process: it cannot fail to connect, and the first frame shows it running.
        let p = session.pending_profile()?;
        let backend: Box<dyn crate::backend::Backend> = Box::new(run_setup::simulator(p));
        session.start_engine(backend)?;
    } else {
        session.connect()?;
    }
    let (ui_error, screen) = drive(&mut session, opts.offscreen)?;
    let outcome = session.finish(log_path)?;
    Ok(ConsoleOutcome {
        ui_error: ui_error.or(outcome.1),
        screen,
        ..outcome.0
    })
}

/// The console's configuration: the profile's, with the jog panel's work frame and where
/// `w` saves a taught frame, and the task's plan.
fn app_config(
    opts: &ConsoleOptions,
    profile: &Profile,
    label: &str,
    log_path: Option<&std::path::Path>,
) -> AppConfig {
    let mut cfg = AppConfig::from_profile(profile, label, log_path.map(|p| p.display().to_string()));
    cfg.setup = Some(crate::ui::jog::SetupConfig {
        work: crate::arm::frame::WorkFrame::of(&profile.arm),
        frame_out: opts
            .profile_path
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join("frames")
            .join(format!("{}.toml", profile.name)),
    });
    // The runner was built from the same task, so its plan is sound.
    cfg.task = opts.task.as_ref().and_then(|t| Plan::of(t).ok());
    cfg
}

/// The UI loop on an off-screen terminal of `offscreen` (w, h) or on the real one: the
/// UI's error, if any, and the last screen off-screen.
fn drive(
    session: &mut Session,
    offscreen: Option<(u16, u16)>,
) -> anyhow::Result<(Option<String>, Option<String>)> {
    Ok(match offscreen {
        Some((w, h)) => {
            let mut t = Terminal::new(TestBackend::new(w, h)).context("off-screen terminal")?;
            let err = session.drive(&mut t, None);
            (err, Some(screen_text(t.backend())))
        }
        None => match terminal::Session::enter(session.estop_tx.take()) {
            Ok(mut tty) => {
                let (t, keys) = tty.parts();
                let err = session.drive(t, Some(keys));
                drop(tty);
                (err, None)
            }
            Err(e) => (Some(format!("cannot set up the terminal: {e}")), None),
        },
    })
}

/// The live view of `--live`: the server, its ring for the engine, and its lines (the
/// address goes on the note line and stderr now, a dropped client later).
#[allow(clippy::type_complexity)]
fn start_live(
    opts: &ConsoleOptions,
    meta: &crate::log::RunMeta,
    profile: &Profile,
    app: &mut App,
) -> anyhow::Result<(
    Option<crate::live::LiveServer>,
    Option<rtrb::Producer<Record>>,
    Option<mpsc::Receiver<String>>,
)> {
    let Some(listener) = &opts.live else {
        return Ok((None, None, None));
    };
    let listener = listener.try_clone().context("--live: the listener")?;
    let (tx, rx) = mpsc::channel::<String>();
    let tx = std::sync::Mutex::new(tx);
    let notes: crate::live::Notes = std::sync::Arc::new(move |line| {
        if let Ok(tx) = tx.lock() {
            let _ = tx.send(line);
        }
    });
    let (server, ring) = run_setup::start_live(listener, meta, profile, notes)?;
    eprintln!("{}", server.url_line());
    app.set_note(Level::Info, server.url_line());
    Ok((Some(server), Some(ring), Some(rx)))
}

struct Session {
    /// The live view (`--live`) and its lines (a dropped client), for the note line.
    live: Option<crate::live::LiveServer>,
    live_notes: Option<mpsc::Receiver<String>>,
    app: App,
    cmd_tx: rtrb::Producer<Command>,
    view_rx: rtrb::Consumer<Record>,
    /// The E-stop ring's producer, until the key reader takes it.
    estop_tx: Option<rtrb::Producer<Command>>,
    /// The engine's ends of the three rings, until it starts.
    engine_ends: Option<(
        rtrb::Consumer<Command>,
        rtrb::Producer<Record>,
        rtrb::Consumer<Command>,
    )>,
    bg: Option<Background<Sink>>,
    conn: Conn,
    pending: Option<Pending>,
    metrics: Option<MetricsAccumulator>,
    /// The last failure to connect, if the cell never connected: the exit status is 1.
    connect_error: Option<String>,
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
    fn drive<B: Backend>(&mut self, t: &mut Terminal<B>, keys: Option<&Reader>) -> Option<String> {
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.ui_loop(t, keys))) {
            Ok(Ok(())) => None,
            Ok(Err(e)) => Some(format!("terminal: {e}")),
            Err(p) => Some(format!(
                "the console panicked: {}",
                crate::panic_message::of(&*p).unwrap_or_default()
            )),
        }
    }

    fn engine_finished(&self) -> bool {
        self.bg.as_ref().is_some_and(|b| b.is_finished())
    }

    fn pending_profile(&self) -> anyhow::Result<&Profile> {
        self.pending
            .as_ref()
            .map(|p| &p.profile)
            .context("the engine was already started")
    }

    /// Open the cell on a thread of its own, so that the screen stays live (and `q`
    /// works) while a cabinet takes its time to answer.
    fn connect(&mut self) -> anyhow::Result<()> {
        let p = self.pending_profile()?.clone();
        let label = cell_open::info(&p).label();
        let (tx, rx) = mpsc::channel();
        std::thread::Builder::new()
            .name("saac-connect".into())
            .spawn(move || {
                let _ = tx.send(cell_open::open(&p, Pace::Realtime));
            })
            .context("cannot start the connector thread")?;
        self.app.set_link(LinkStatus::Connecting);
        self.app.set_note(Level::Info, format!("connecting to {label}"));
        self.conn = Conn::Connecting(rx);
        Ok(())
    }

    /// The connector's answer, once it has come.
    fn poll_connect(&mut self) {
        let Conn::Connecting(rx) = &self.conn else {
            return;
        };
        let answer = match rx.try_recv() {
            Ok(a) => a,
            Err(mpsc::TryRecvError::Empty) => return,
            Err(mpsc::TryRecvError::Disconnected) => {
                Err("the connector thread ended without an answer".into())
            }
        };
        let result = answer.and_then(|b| self.start_engine(b).map_err(|e| format!("{e:#}")));
        if let Err(why) = result {
            self.app.set_connect_failed(&why);
            if let Some(w) = self.pending.as_mut().and_then(|p| p.writer.as_mut()) {
                let _ = w.write_message(
                    Level::Error,
                    "connect",
                    format!("cannot connect: {why}"),
                    timefmt::now_epoch_ns(),
                );
            }
            self.connect_error = Some(why);
            self.conn = Conn::Failed;
        }
    }

    /// The live view's lines on the note line, the newest shown.
    fn poll_live(&mut self) {
        while let Some(line) = self.live_notes.as_ref().and_then(|rx| rx.try_recv().ok()) {
            self.app.set_note(Level::Warning, line);
        }
    }

    /// Start the engine on a connected cell.
    fn start_engine(&mut self, backend: Box<dyn crate::backend::Backend>) -> anyhow::Result<()> {
        let pending = self.pending.take().context("the engine was already started")?;
        let (cmd_rx, view_tx, estop_rx) = self
            .engine_ends
            .take()
            .context("the engine was already started")?;
        let metrics = self.metrics.take().context("the engine was already started")?;
        let profile = &pending.profile;
        // The console waits for Start: nothing moves until the operator says so.
        let settings = run_setup::settings(profile);
        let mut spec = settings.spec(RunPlan {
            backend,
            pace: Pace::Realtime,
            periods: None,
            mode: Mode::Idle,
            start_epoch_ns: pending.start_epoch_ns,
        });
        spec.commands = Some(cmd_rx);
        spec.estop = Some(estop_rx);
        spec.viewers = vec![view_tx];
        spec.frame_viewers.extend(pending.live_ring);
        spec.watch_signals = true;
        // The console outlives the task: the operator reads the figures, then quits.
        spec.task = pending.runner;
        // Jog and touch-off (j), with the profile's [setup] limits.
        let s = &profile.setup;
        let probe = s.probe(profile.control.period_s, s.probe_range_m);
        spec.setup = Some(
            crate::engine::setup_moves::SetupMoves::new(s.jog_limits(), probe, profile.control.period_s)
                .map_err(|e| anyhow::anyhow!("[setup]: {e}"))?,
        );
        let sink = RunSink::new(metrics, pending.writer).with_segments(settings.segmenter());
        self.bg = Some(Background::spawn(spec, sink)?);
        if self.connect_error.take().is_some() || matches!(self.conn, Conn::Connecting(_)) {
            self.app
                .set_note(Level::Info, "connected: s starts the force loop");
        }
        self.conn = Conn::Running;
        Ok(())
    }

    fn ui_loop<B: Backend>(&mut self, t: &mut Terminal<B>, keys: Option<&Reader>) -> io::Result<()> {
        let input = keys.is_some();
        let mut next_frame = Instant::now();
        let mut next_size = Instant::now();
        let mut retract_deadline: Option<Instant> = None;
        loop {
            let now = Instant::now();
            let timeout = next_frame.saturating_duration_since(now);
            match keys {
                Some(r) => {
                    r.take(timeout, |key, held| self.reader_key(key, held))?;
                }
                None => std::thread::sleep(timeout),
            }
            self.script_step(input);
            self.poll_connect();
            self.poll_live();
            // Sent before drawing: the E-stop does not wait for a frame.
            self.send_commands();
            if self.bg.is_none() && (self.app.quit_state() != Quit::Running || signals::requested().is_some())
            {
                // Nothing moves without the engine: a quit needs no retract.
                t.draw(|f| f.render_widget(&self.app, f.area()))?;
                return Ok(());
            }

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

    /// A key from the reader. When it already pushed the key's Hold (E-stop, Ctrl-C),
    /// the UI sends no second one (it would only log twice), and the commands of earlier
    /// keys not yet sent are void: queued behind the hold they could start the arm again.
    fn reader_key(&mut self, k: KeyEvent, held: bool) {
        if !held {
            return self.key(k);
        }
        let void = self.app.take_commands().len();
        self.key(k);
        self.app.unqueue_holds();
        if void > 0 {
            self.app.set_note(
                Level::Warning,
                format!("E-STOP: holding; {void} command(s) typed before it dropped"),
            );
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
        if self.bg.is_none() {
            // No engine yet: Start retries a failed connection; nothing else has a loop to go to.
            let wants_start = self
                .app
                .take_commands()
                .iter()
                .any(|c| matches!(c, Command::Core(crate::control::CoreCommand::Start)));
            match &self.conn {
                Conn::Failed if wants_start => {
                    if let Err(e) = self.connect() {
                        self.app.set_connect_failed(&format!("{e:#}"));
                    }
                }
                Conn::Connecting(_) if wants_start => {
                    self.app.set_note(Level::Warning, "still connecting to the cell");
                }
                _ => {}
            }
            return;
        }
        for c in self.app.take_commands() {
            if self.cmd_tx.push(c).is_err() {
                let (name, _) = c.describe();
                self.app
                    .set_note(Level::Error, format!("command ring full: {name} not sent"));
            }
        }
    }

    /// Stop the loop (it holds), wait for it, finish the log, and make the report.
    fn finish(mut self, log_path: Option<PathBuf>) -> anyhow::Result<(ConsoleOutcome, Option<String>)> {
        let Some(bg) = self.bg.take() else {
            // The cell never connected: the log keeps why, and the run is a failure.
            let pending = self.pending.take().context("the engine state was lost")?;
            let metrics = self.metrics.take().context("the engine state was lost")?;
            let report = run_setup::finish(
                &pending.profile.name,
                crate::report::NoiseFloor::of(&pending.profile),
                RunSink::new(metrics, pending.writer),
                log_path.as_deref(),
            )?;
            let why = self
                .connect_error
                .clone()
                .unwrap_or_else(|| "the operator quit before the cell connected".into());
            return Ok((
                ConsoleOutcome {
                    report,
                    signal: signals::requested(),
                    screen: None,
                    script_error: self.script_error,
                    ui_error: None,
                    review: false,
                    connect_error: Some(why),
                },
                None,
            ));
        };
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
        let joined = bg.join();
        // The control thread is gone: the live view sends the last records and closes.
        if let Some(live) = self.live.take() {
            live.finish();
        }
        let mut out = joined?;
        let failure = out.take_failure();
        let stats = out.stats;
        let report = run_setup::finish(
            &self.app.config().profile_name,
            self.app.config().sensor_noise,
            out.sink,
            log_path.as_deref(),
        )?;
        Ok((
            ConsoleOutcome {
                report,
                signal: stats.and_then(|s| s.signal),
                screen: None,
                script_error: self.script_error,
                ui_error: None,
                review: self.app.review_after,
                connect_error: None,
            },
            failure.map(|f| format!("{:#}", anyhow::Error::new(f))),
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
