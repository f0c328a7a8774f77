//! Command-line definitions.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Debug, Parser)]
#[command(
    name = "saac",
    version,
    about = "Force-tracking admittance control console for an AUBO-i5 polishing cell"
)]
pub struct Cli {
    /// Profile for the console when no subcommand is given.
    #[arg(long, global = false)]
    pub profile: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Option<Cmd>,
}

#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Run a profile (headless with --headless).
    Run(RunArgs),
    /// Compute the report of a logged run.
    Report(ReportArgs),
    /// Play the AUBO-i5 cell (joints and F/T sensor, driven by the simulator) on a
    /// socketcand server, for the console or any CAN tool to connect to.
    Emulate(EmulateArgs),
    /// Validate a profile and print the resolved parameters.
    CheckProfile {
        /// The profile file.
        profile: PathBuf,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PaceArg {
    Fast,
    Realtime,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    Ac,
    Aac,
    Saac,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReportFormat {
    Text,
    Json,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Run without the terminal UI and print a report at the end.
    #[arg(long)]
    pub headless: bool,
    /// The profile file.
    #[arg(long, default_value = "profiles/spring-plate.toml")]
    pub profile: PathBuf,
    /// Controller at start (default: the profile's).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Run length in seconds of control time (default: the profile's).
    #[arg(long)]
    pub duration: Option<f64>,
    /// fast: as fast as the CPU allows (simulated time); realtime: at the profile's period.
    #[arg(long, value_enum, default_value = "fast")]
    pub pace: PaceArg,
    /// Log file (default: logs/<UTC time>-<profile>-<controller>.mcap).
    #[arg(long, conflicts_with = "no_log")]
    pub log: Option<PathBuf>,
    /// Write no log.
    #[arg(long)]
    pub no_log: bool,
    /// Switch controller at a time: T:CTRL, e.g. 10:aac. Repeatable.
    #[arg(long = "switch", value_name = "T:CTRL")]
    pub switches: Vec<String>,
    /// Operator command at a time: T:CMD[=VALUE], e.g. 12:fd=15, 15:retract. Repeatable.
    #[arg(long = "command", value_name = "T:CMD[=VALUE]")]
    pub commands: Vec<String>,
    /// Metrics window T0:T1 in seconds (default: the profile's [metrics] window).
    #[arg(long, value_name = "T0:T1")]
    pub window: Option<String>,
    /// Report format.
    #[arg(long, value_enum, default_value = "text")]
    pub report: ReportFormat,
}

#[derive(Debug, Args)]
pub struct EmulateArgs {
    /// Address to listen on, e.g. 127.0.0.1:29536 (port 0: any free port; the address is
    /// printed on the first line of stdout).
    #[arg(long, default_value = "127.0.0.1:29536")]
    pub listen: String,
    /// The profile: its [can] mapping, [sim] physics and faults, [emulator] bus faults.
    #[arg(long)]
    pub profile: PathBuf,
    /// Serve one client, then print what the cell last sent as JSON and exit.
    #[arg(long)]
    pub once: bool,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The MCAP log.
    pub log: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Metrics window T0:T1 (default: the logged profile's).
    #[arg(long, value_name = "T0:T1")]
    pub window: Option<String>,
}

/// `10:20` → `[10, 20]`.
pub fn parse_window(s: &str) -> Result<[f64; 2], String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("--window {s:?}: expected T0:T1"))?;
    let t0: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("--window {s:?}: {a:?} is not a number"))?;
    let t1: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("--window {s:?}: {b:?} is not a number"))?;
    if !(t0.is_finite() && t1.is_finite() && t0 >= 0.0 && t0 < t1) {
        return Err(format!("--window {s:?}: needs 0 <= T0 < T1"));
    }
    Ok([t0, t1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows() {
        assert_eq!(parse_window("10:20"), Ok([10.0, 20.0]));
        assert_eq!(parse_window(" 8 : 20.5"), Ok([8.0, 20.5]));
        for bad in ["10", "20:10", "a:2", "-1:2", "1:inf"] {
            assert!(parse_window(bad).is_err(), "{bad}");
        }
    }
}
