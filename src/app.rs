//! What each command does; errors come back as one line and an exit status.

use crate::cli::{Cli, Cmd, ControllerArg, EmulateArgs, PaceArg, ReportArgs, ReportFormat, RunArgs};
use crate::cycle::ControllerKind;
use crate::engine::command::{parse_command, parse_switch};
use crate::engine::{signals, Pace};
use crate::headless::{self, LogChoice, Options};
use crate::profile::{self, ProfileError};
use crate::report;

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
            // Until the console lands, the bare command runs the default profile headless.
            let args = RunArgs {
                headless: true,
                profile: cli.profile.unwrap_or_else(|| DEFAULT_PROFILE.into()),
                controller: None,
                duration: None,
                pace: PaceArg::Fast,
                log: None,
                no_log: false,
                switches: vec![],
                commands: vec![],
                window: None,
                report: ReportFormat::Text,
            };
            run(args)
        }
        Some(Cmd::Run(args)) => run(args),
        Some(Cmd::Report(args)) => report_cmd(args),
        Some(Cmd::Emulate(args)) => emulate(args),
        Some(Cmd::CheckProfile { profile }) => check_profile(&profile),
    }
}

fn controller(c: ControllerArg) -> ControllerKind {
    match c {
        ControllerArg::Ac => ControllerKind::Ac,
        ControllerArg::Aac => ControllerKind::Aac,
        ControllerArg::Saac => ControllerKind::Saac,
    }
}

fn run(args: RunArgs) -> Result<(), AppError> {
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
        if !(d.is_finite() && d > 0.0) {
            return Err(AppError::usage(format!("--duration {d}: must be > 0")));
        }
    }
    let opts = Options {
        profile_path: args.profile.clone(),
        controller: args.controller.map(controller),
        duration_s: args.duration,
        pace: match args.pace {
            PaceArg::Fast => Pace::Fast,
            PaceArg::Realtime => Pace::Realtime,
        },
        log: match (&args.log, args.no_log) {
            (_, true) => LogChoice::Off,
            (Some(p), false) => LogChoice::File(p.clone()),
            (None, false) => LogChoice::Default,
        },
        script,
        window_s,
    };
    let (profile, text) = headless::resolve_profile(&opts)?;
    if profile.backend.kind == crate::profile::can::BackendKind::Can {
        crate::can::open::check_pace(&profile, opts.pace).map_err(AppError::usage)?;
    }
    // SIGINT/SIGTERM stop the loop at a period boundary; the log is then finished.
    if let Err(e) = signals::install(false) {
        eprintln!("warning: cannot catch SIGINT/SIGTERM: {e}");
    }
    let result = headless::run(&opts, profile, &text).map_err(AppError::runtime)?;
    match args.report {
        ReportFormat::Json => println!("{}", result.report.to_json()),
        ReportFormat::Text => print!("{}", result.report.to_text()),
    }
    match result.signal {
        // The shell's convention for "ended by signal N", after a clean finish.
        Some(sig) => Err(AppError {
            message: format!("stopped by {}; the log is complete", signals::name(sig)),
            status: (128 + sig) as u8,
        }),
        None => Ok(()),
    }
}

fn report_cmd(args: ReportArgs) -> Result<(), AppError> {
    let window_s = args
        .window
        .as_deref()
        .map(crate::cli::parse_window)
        .transpose()
        .map_err(AppError::usage)?;
    let r = report::from_log(&args.log, window_s).map_err(AppError::runtime)?;
    if args.json {
        println!("{}", r.to_json());
    } else {
        print!("{}", r.to_text());
    }
    Ok(())
}

fn emulate(args: EmulateArgs) -> Result<(), AppError> {
    use std::io::Write;
    let (p, _) = profile::load(&args.profile)?;
    if p.can.is_none() {
        return Err(AppError::usage(format!(
            "{}: saac emulate needs a [can] table (the frame mapping to play)",
            args.profile.display()
        )));
    }
    let listener = std::net::TcpListener::bind(&args.listen)
        .map_err(|e| AppError::usage(format!("--listen {}: cannot listen: {e}", args.listen)))?;
    let addr = listener
        .local_addr()
        .map_err(|e| AppError::runtime(anyhow::anyhow!("cannot read the listening address: {e}")))?;
    if let Err(e) = signals::install(false) {
        eprintln!("warning: cannot catch SIGINT/SIGTERM: {e}");
    }
    // Written, not printed: a reader that has gone away is no reason to panic.
    let mut out = std::io::stdout();
    let _ = writeln!(out, "saac emulate: listening on {addr} (socketcand, bus can0)");
    let _ = out.flush();
    let stop = || signals::requested().is_some();
    let snapshot = crate::can::emulator::run_server(&listener, &p, args.once, &stop)
        .map_err(|e| AppError::runtime(anyhow::anyhow!(e)))?;
    if let Some(s) = snapshot {
        let json = serde_json::to_string(&s).map_err(|e| AppError::runtime(e.into()))?;
        let _ = writeln!(out, "{json}");
    }
    Ok(())
}

fn check_profile(path: &std::path::Path) -> Result<(), AppError> {
    let (p, _) = profile::load(path)?;
    let resolved = toml::to_string_pretty(&p).map_err(|e| AppError::runtime(e.into()))?;
    println!("# {}: valid", path.display());
    println!(
        "# AC reference x_d = {} m; retract to {} m",
        p.ac_x_d_m(),
        p.safe_x_m()
    );
    print!("{resolved}");
    Ok(())
}
