//! What each command does; errors come back as one line and an exit status.

use crate::cli::{
    Cli, Cmd, ControllerArg, EmulateArgs, PaceArg, ReportArgs, ReportFormat, RunArgs, TimingArgs,
};
use crate::cycle::ControllerKind;
use crate::engine::command::{parse_command, parse_switch};
use crate::engine::{signals, Pace};
use crate::headless;
use crate::profile::{self, ProfileError};
use crate::report;
use crate::run_setup::{self, LogChoice, Options};
use crate::ui::{self, script, ConsoleOptions};
use std::io::IsTerminal;

mod plot;
mod review;

/// A failure for the user: one line, and the process's exit status.
#[derive(Debug)]
pub struct AppError {
    pub message: String,
    pub status: u8,
}

impl AppError {
    fn usage(message: impl Into<String>) -> Self {
        AppError {
            message: message.into(),
            status: 2,
        }
    }
    fn runtime(e: anyhow::Error) -> Self {
        // `{:#}` joins the context chain on one line.
        AppError {
            message: format!("{e:#}"),
            status: 1,
        }
    }
}

impl From<ProfileError> for AppError {
    fn from(e: ProfileError) -> Self {
        AppError {
            message: e.to_string(),
            status: ProfileError::EXIT_STATUS as u8,
        }
    }
}

/// The console's default profile.
pub const DEFAULT_PROFILE: &str = "profiles/spring-plate.toml";

pub fn dispatch(cli: Cli) -> Result<(), AppError> {
    match cli.command {
        None => {
            let c = cli.console;
            let args = RunArgs {
                headless: false,
                profile: c.profile.unwrap_or_else(|| DEFAULT_PROFILE.into()),
                controller: c.controller,
                duration: None,
                pace: None,
                log: c.log,
                no_log: c.no_log,
                switches: vec![],
                commands: vec![],
                window: None,
                report: None,
                keys: c.keys,
                offscreen: c.offscreen,
                task: c.task,
                live: c.live,
            };
            run(args)
        }
        Some(Cmd::Run(args)) => run(args),
        Some(Cmd::Report(args)) => report_cmd(args),
        Some(Cmd::Review(args)) => review::command(&args),
        Some(Cmd::Plot(args)) => plot::command(&args),
        Some(Cmd::Emulate(args)) => emulate(args),
        Some(Cmd::Timing(args)) => timing(args),
        Some(Cmd::Sweep(args)) => sweep(args),
        Some(Cmd::Figures(args)) => figures(&args),
        Some(Cmd::Cell(c)) => crate::setup::command::run(c).map_err(|e| AppError {
            message: e.message,
            status: e.status,
        }),
        Some(Cmd::CheckProfile { profile }) => check_profile(&profile),
    }
}

fn timing(args: TimingArgs) -> Result<(), AppError> {
    crate::timing::check_duration(args.duration).map_err(AppError::usage)?;
    let opts = crate::timing::TimingOptions {
        profile_path: args.profile.unwrap_or_else(|| DEFAULT_PROFILE.into()),
        duration_s: args.duration,
        load: args.load,
        cell: args.cell,
    };
    let (profile, text) = profile::load(&opts.profile_path)?;
    // SIGINT/SIGTERM stop the measurement at a period boundary.
    if let Err(e) = signals::install(false) {
        eprintln!("warning: cannot catch SIGINT/SIGTERM: {e}");
    }
    let r = crate::timing::run(&opts, &profile, &text).map_err(AppError::runtime)?;
    if let Some(sig) = signals::requested() {
        return Err(AppError {
            message: format!("stopped by {}: no verdict", signals::name(sig)),
            status: (128 + sig) as u8,
        });
    }
    if args.json {
        out(&format!("{}\n", crate::timing::output::json(&r)));
    } else {
        out(&crate::timing::output::text(&r));
    }
    Ok(())
}

fn sweep(args: crate::cli::SweepArgs) -> Result<(), AppError> {
    let path = args.profile.unwrap_or_else(|| DEFAULT_PROFILE.into());
    let (profile, _) = profile::load(&path)?;
    let plan = crate::sweep::command::plan(
        profile,
        &args.axes,
        args.controllers.into_iter().map(controller).collect(),
        args.seeds.as_deref(),
        args.duration,
        args.frozen,
    )
    .map_err(AppError::usage)?;
    let mut plan = plan;
    if let Some(t) = &args.task {
        let task = crate::task::load(t).map_err(AppError::usage)?;
        // Refused now, as `saac run` refuses it, not once a point.
        let mut p = plan.profile.clone();
        p.cell = crate::profile::arm::CellParams::default();
        crate::run_setup::prepare_task(&mut p, &task).map_err(|e| AppError::usage(format!("{e:#}")))?;
        plan.task = Some(task);
    }
    let text = crate::sweep::command::run(
        &plan,
        args.figure,
        args.csv.as_deref(),
        args.json.as_deref(),
        args.svg.as_deref(),
    )
    .map_err(AppError::runtime)?;
    out(&text);
    Ok(())
}

fn figures(args: &crate::cli::FiguresArgs) -> Result<(), AppError> {
    let written =
        crate::figures::write_all(&args.profiles, &args.out).map_err(|e| AppError::runtime(e.into()))?;
    let mut text = String::new();
    for p in &written {
        text.push_str(&format!("wrote {}\n", p.display()));
    }
    out(&text);
    Ok(())
}

fn controller(c: ControllerArg) -> ControllerKind {
    match c {
        ControllerArg::Ac => ControllerKind::Ac,
        ControllerArg::Aac => ControllerKind::Aac,
        ControllerArg::Saac => ControllerKind::Saac,
    }
}

fn log_choice(args: &RunArgs) -> LogChoice {
    match (&args.log, args.no_log) {
        (_, true) => LogChoice::Off,
        (Some(p), false) => LogChoice::File(p.clone()),
        (None, false) => LogChoice::Default,
    }
}

/// Stdout and stderr, written without panicking: after SIGHUP the terminal is gone and a
/// failed write is nothing to stop for.
fn out(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn run(args: RunArgs) -> Result<(), AppError> {
    if args.headless {
        run_headless(args)
    } else {
        run_console(args)
    }
}

fn run_headless(args: RunArgs) -> Result<(), AppError> {
    for (given, name) in [
        (args.keys.is_some(), "--keys"),
        (args.offscreen.is_some(), "--offscreen"),
    ] {
        if given {
            return Err(AppError::usage(format!(
                "{name} is for the console: drop --headless"
            )));
        }
    }
    let mut script = Vec::new();
    for s in &args.switches {
        script.push(parse_switch(s).map_err(|e| AppError::usage(format!("--switch {e}")))?);
    }
    for s in &args.commands {
        script.push(parse_command(s).map_err(|e| AppError::usage(format!("--command {e}")))?);
    }
    let window_s = args
        .window
        .as_deref()
        .map(crate::cli::parse_window)
        .transpose()
        .map_err(AppError::usage)?;
    if let Some(d) = args.duration {
        crate::cli::check_duration(d).map_err(AppError::usage)?;
    }
    let mut opts = Options {
        profile_path: args.profile.clone(),
        controller: args.controller.map(controller),
        duration_s: args.duration,
        pace: match args.pace {
            Some(PaceArg::Realtime) => Pace::Realtime,
            _ => Pace::Fast,
        },
        log: log_choice(&args),
        script,
        window_s,
        task_path: args.task.clone(),
    };
    let (profile, text) = run_setup::resolve_profile(&opts)?;
    // A cell in wall time (a real one, or a streaming sensor) runs at its period unasked.
    if args.pace.is_none() && !crate::cell::open::info(&profile).emulated {
        opts.pace = Pace::Realtime;
    }
    run_setup::check_task(&opts, &profile).map_err(|e| AppError::usage(format!("{e:#}")))?;
    crate::cell::open::check_pace(&profile, opts.pace).map_err(AppError::usage)?;
    let live = live_listener(args.live.as_deref())?;
    // SIGINT/SIGTERM stop the loop at a period boundary; the log is then finished.
    if let Err(e) = signals::install(false) {
        eprintln!("warning: cannot catch SIGINT/SIGTERM: {e}");
    }
    let result = headless::run_live(&opts, profile, &text, live).map_err(AppError::runtime)?;
    match args.report.unwrap_or(ReportFormat::Text) {
        ReportFormat::Json => out(&format!("{}\n", result.report.to_json())),
        ReportFormat::Text => out(&result.report.to_text()),
    }
    signal_exit(result.signal, result.report.log.as_deref())
}

/// The exit after the run; `log` is the run's log file, `None` with `--no-log`.
fn signal_exit(signal: Option<i32>, log: Option<&str>) -> Result<(), AppError> {
    match signal {
        // The shell's convention for "ended by signal N", after a clean finish.
        Some(sig) => Err(AppError {
            message: match log {
                Some(path) => format!("stopped by {}; the log is complete: {path}", signals::name(sig)),
                None => format!("stopped by {}; no log (--no-log)", signals::name(sig)),
            },
            status: (128 + sig) as u8,
        }),
        None => Ok(()),
    }
}

/// `--live`'s listener, bound before the run starts (a taken port is a one-line error),
/// with the warning for an address others can reach.
fn live_listener(addr: Option<&str>) -> Result<Option<std::net::TcpListener>, AppError> {
    let Some(text) = addr else {
        return Ok(None);
    };
    let listener = crate::live::bind(text).map_err(|e| match e {
        crate::live::LiveError::Address { .. } => AppError::usage(e.to_string()),
        other => AppError::runtime(other.into()),
    })?;
    if let Some(w) = listener.local_addr().ok().and_then(crate::live::exposure_warning) {
        eprintln!("{w}");
    }
    Ok(Some(listener))
}

/// The headless run's options, refused in the console (which runs until the operator quits).
fn refuse_headless_options(args: &RunArgs) -> Result<(), AppError> {
    let headless_only = [
        (args.duration.is_some(), "--duration"),
        (args.pace.is_some(), "--pace"),
        (!args.switches.is_empty(), "--switch"),
        (!args.commands.is_empty(), "--command"),
        (args.window.is_some(), "--window"),
        (args.report.is_some(), "--report"),
    ];
    for (given, name) in headless_only {
        if given {
            return Err(AppError::usage(format!(
                "{name} is for headless runs: add --headless (the console runs in real time until you quit)"
            )));
        }
    }
    Ok(())
}

/// The `--keys` script, parsed.
fn keys_script(args: &RunArgs) -> Result<Option<Vec<script::Step>>, AppError> {
    let Some(path) = &args.keys else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| AppError::usage(format!("--keys {}: {e}", path.display())))?;
    script::parse(&text)
        .map(Some)
        .map_err(|e| AppError::usage(format!("--keys {}: {e}", path.display())))
}

fn run_console(args: RunArgs) -> Result<(), AppError> {
    refuse_headless_options(&args)?;
    let offscreen = args
        .offscreen
        .as_deref()
        .map(crate::cli::parse_size)
        .transpose()
        .map_err(AppError::usage)?;
    let script = keys_script(&args)?;
    if offscreen.is_none() && !std::io::stdout().is_terminal() {
        return Err(AppError::usage(
            "the console needs a terminal: use `saac run --headless` for a run without one, \
             or --keys FILE --offscreen 80x24 for a scripted one",
        ));
    }
    let opts = Options {
        profile_path: args.profile.clone(),
        controller: args.controller.map(controller),
        duration_s: None,
        pace: Pace::Realtime,
        log: log_choice(&args),
        script: vec![],
        window_s: None,
        task_path: args.task.clone(),
    };
    let (profile, text) = run_setup::resolve_profile(&opts)?;
    // SIGHUP too: a terminal that goes away stops the loop (it holds) and the log is finished.
    if let Err(e) = signals::install(true) {
        eprintln!("warning: cannot catch SIGINT/SIGTERM/SIGHUP: {e}");
    }
    let live = live_listener(args.live.as_deref())?.map(std::sync::Arc::new);
    let console_opts = ConsoleOptions {
        live,
        profile_path: args.profile.clone(),
        log: opts.log.clone(),
        script,
        offscreen,
        task: run_setup::check_task(&opts, &profile).map_err(|e| AppError::usage(format!("{e:#}")))?,
    };
    let o = ui::run(&console_opts, profile, &text).map_err(AppError::runtime)?;
    if let Some(screen) = &o.screen {
        out(screen);
    }
    out(&o.report.to_text());
    // A signal first: a lost terminal after SIGHUP is its consequence.
    if o.signal.is_some() {
        return signal_exit(o.signal, o.report.log.as_deref());
    }
    if let Some(e) = o.ui_error.or(o.script_error).or(o.connect_error) {
        let saved = o
            .report
            .log
            .map_or_else(String::new, |p| format!(" (log saved: {p})"));
        return Err(AppError {
            message: format!("{e}{saved}"),
            status: 1,
        });
    }
    if o.review && o.signal.is_none() && console_opts.offscreen.is_none() {
        review::after_console(o.report.log.as_deref())?;
    }
    signal_exit(o.signal, o.report.log.as_deref())
}

fn report_cmd(args: ReportArgs) -> Result<(), AppError> {
    let window_s = args
        .window
        .as_deref()
        .map(crate::cli::parse_window)
        .transpose()
        .map_err(AppError::usage)?;
    let (r, contents, _) = report::from_log_full(&args.log, window_s).map_err(AppError::runtime)?;
    if let Some(out) = &args.csv {
        let write = || -> std::io::Result<()> {
            let mut w = std::io::BufWriter::new(std::fs::File::create(out)?);
            crate::review::export::write_csv(&mut w, &contents.cycles)?;
            std::io::Write::flush(&mut w)
        };
        write().map_err(|e| AppError::runtime(anyhow::anyhow!("cannot write {}: {e}", out.display())))?;
    }
    if args.json {
        println!("{}", r.to_json());
    } else if args.markdown {
        print!("{}", crate::review::export::markdown(&r, &r.segments));
    } else {
        print!("{}", r.to_text());
    }
    Ok(())
}

fn emulate(args: EmulateArgs) -> Result<(), AppError> {
    use crate::emulate::EmulateError;
    crate::emulate::run(args).map_err(|e| match e {
        EmulateError::Profile(e) => e.into(),
        EmulateError::Usage(m) => AppError::usage(m),
        EmulateError::Runtime(m) => AppError::runtime(anyhow::anyhow!(m)),
    })
}

fn check_profile(path: &std::path::Path) -> Result<(), AppError> {
    let (p, _) = profile::load(path)?;
    // The task it names must load and suit it too.
    let opts = Options {
        profile_path: path.to_path_buf(),
        controller: None,
        duration_s: None,
        pace: Pace::Fast,
        log: LogChoice::Off,
        script: vec![],
        window_s: None,
        task_path: None,
    };
    let task = run_setup::check_task(&opts, &p).map_err(|e| AppError::usage(format!("{e:#}")))?;
    let resolved = toml::to_string_pretty(&p).map_err(|e| AppError::runtime(e.into()))?;
    println!("# {}: valid", path.display());
    if let Some(t) = task {
        println!("# task {}: valid", t.name);
    }
    println!(
        "# AC reference x_d = {} m; retract to {} m",
        p.ac_x_d_m(),
        p.safe_x_m()
    );
    print!("{resolved}");
    Ok(())
}
