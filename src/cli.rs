//! Command-line definitions.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Debug, Parser)]
#[command(
    name = "saac",
    version,
    about = "Force-tracking admittance control console for an AUBO-i5 polishing cell"
)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// Without a subcommand: the console.
    #[command(flatten)]
    pub console: ConsoleArgs,
    #[command(subcommand)]
    pub command: Option<Cmd>,
}

/// `saac` with no subcommand opens the console with these.
#[derive(Debug, Args)]
pub struct ConsoleArgs {
    /// The profile (default: profiles/spring-plate.toml).
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// Controller at start (default: the profile's).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Log file (default: logs/<UTC time>-<profile>-<controller>.mcap).
    #[arg(long, conflicts_with = "no_log")]
    pub log: Option<PathBuf>,
    /// Write no log.
    #[arg(long)]
    pub no_log: bool,
    /// Drive the console from a key script: one key name a line, `type=TEXT`,
    /// `wait=SECONDS`, `until=PHASE [timeout=SECONDS]`.
    #[arg(long, value_name = "FILE")]
    pub keys: Option<PathBuf>,
    /// Draw into an off-screen buffer of W×H (e.g. 80x24) instead of the terminal and
    /// print the last frame at the end; needs --keys.
    #[arg(long, value_name = "WxH", requires = "keys")]
    pub offscreen: Option<String>,
    /// A polishing task file (default: the profile's `task`, if any).
    #[arg(long, value_name = "FILE")]
    pub task: Option<PathBuf>,
    /// Serve the run live over the Foxglove WebSocket protocol (docs/live.md) at ADDR;
    /// `--live` alone: 127.0.0.1:8765, port 0: any free port (the address is printed as
    /// `live: ws://ADDR` on stderr). Anyone who can reach the port sees the run: a
    /// non-loopback address must be given explicitly, and is warned about.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = crate::live::DEFAULT_ADDR)]
    pub live: Option<String>,
}

#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Run a profile in the console (or headless with --headless).
    Run(RunArgs),
    /// Compute the report of a logged run.
    Report(ReportArgs),
    /// Browse logged runs: the list of logs, a run's charts with a cursor, compares.
    Review(ReviewArgs),
    /// Draw logged runs as an SVG or PNG figure: force, position, estimates, a task's
    /// force-error map; several logs overlaid.
    Plot(PlotArgs),
    /// Play the profile's AUBO-i5 cell, driven by the simulator, at the addresses it names:
    /// the cabinet's ARCS interface, or the CAN joints and F/T sensor on socketcand.
    Emulate(EmulateArgs),
    /// Can this PC hold the profile's period? The engine against a bare loop, like cyclictest.
    Timing(TimingArgs),
    /// A grid of simulated runs over gains (or the plate's stiffness, Δx_e, f_d) on one
    /// profile, on all cores: a table (CSV, JSON) and a heat map (terminal, SVG).
    Sweep(SweepArgs),
    /// Regenerate the paper's figures (S1–S4 and the experiment, AAC against SAAC) from
    /// the shipped profiles: SVG files and a markdown table beside the paper's figures.
    Figures(FiguresArgs),
    /// Set the cell up before a polish, on the profile's arm from where it is: jog the
    /// tool, touch off the part, teach the part's frame from touched points.
    #[command(subcommand)]
    Cell(CellCmd),
    /// Validate a profile and print the resolved parameters.
    CheckProfile {
        /// The profile file.
        profile: PathBuf,
    },
}

#[derive(Debug, Subcommand)]
pub enum CellCmd {
    /// Step the tool by DX,DY,DZ mm (a jerk-limited move at the jog limits of [setup]).
    Jog {
        #[command(flatten)]
        cell: CellArgs,
        /// The step, mm: x, y, z.
        #[arg(long, value_name = "DX,DY,DZ", allow_hyphen_values = true)]
        by: String,
        /// The frame the step is in.
        #[arg(long, value_enum, default_value = "work")]
        frame: FrameArg,
    },
    /// Touch off: down the tool axis at [setup]'s probe speed until the force passes
    /// probe_force_n, stop, record the contact, back off.
    Probe {
        #[command(flatten)]
        cell: CellArgs,
        /// How far down to look, mm (default: setup.probe_range_m).
        #[arg(long, value_name = "MM", allow_negative_numbers = true)]
        range: Option<f64>,
    },
    /// Identify the tool's payload: the wrist through 8 static orientations, the wrench
    /// averaged at each, the mass, centre of mass and the sensor's offsets fitted; then a
    /// slow pass back through them with the fit's compensation, and the file written.
    Payload {
        #[command(flatten)]
        cell: CellArgs,
        /// The file for the identified `[arm.tool]` (default: tool-<profile name>.toml
        /// beside the profile).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace an existing file (the confirmation).
        #[arg(long)]
        force: bool,
    },
    /// Teach the part's frame: touch off at each X,Y (mm, in the current work frame, at
    /// the tool's height), the first the origin, the second on +x; fit the plane and write
    /// the frame file.
    TeachFrame {
        #[command(flatten)]
        cell: CellArgs,
        /// The points, mm: X,Y X,Y X,Y [...] (repeatable; a point whose x is negative as
        /// `--at=-10,5`).
        #[arg(long, value_name = "X,Y", num_args = 1.., required = true)]
        at: Vec<String>,
        /// The frame file to write (default: profiles/frames/<profile name>.toml).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace an existing frame file (the confirmation).
        #[arg(long)]
        force: bool,
        /// How far down each touch-off looks, mm (default: setup.probe_range_m).
        #[arg(long, value_name = "MM", allow_negative_numbers = true)]
        range: Option<f64>,
    },
}

/// What every `saac cell` command takes.
#[derive(Debug, Args)]
pub struct CellArgs {
    /// The profile of the cell.
    #[arg(long)]
    pub profile: PathBuf,
    /// Period pacing: realtime, or fast for an emulated cell in lockstep.
    #[arg(long, value_enum, default_value = "realtime")]
    pub pace: PaceArg,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub report: ReportFormat,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FrameArg {
    Work,
    Base,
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
pub struct SweepArgs {
    /// The profile (default: profiles/spring-plate.toml).
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// An axis: NAME=LO:HI:N (N values, both ends included) or NAME=V1,V2,…; repeatable
    /// (the first two are the heat map's columns and rows). NAME is a gain (m_kg,
    /// b_n_s_per_m, k_n_per_m, k_p, k_d_s, alpha, beta), tracking.k_p, tracking.k_d_s,
    /// tracking.b_n_s_per_m, tracking.dwell_s, tracking.ramp_s, de_f_cutoff_hz, dx_e_m
    /// (x̂_e(0) − x_e), k_e_n_per_m (the plate's stiffness), f_d_n, or the cabinet's
    /// servoJoint lookahead_time_s and gain (a profile with [arcs]).
    #[arg(
        long = "axis",
        value_name = "NAME=LO:HI:N",
        required = true,
        allow_hyphen_values = true
    )]
    pub axes: Vec<String>,
    /// Controllers, comma-separated (default: the profile's).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub controllers: Vec<ControllerArg>,
    /// Noise seeds: A-B or A,B,C (default: the profile's).
    #[arg(long)]
    pub seeds: Option<String>,
    /// Run length of each point in seconds (default: the profile's).
    // Hyphen values (`-inf` too, not only negative numbers) reach our bound's message.
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Run this task at every point (to its end, on the profile's simulator); the
    /// pass-mean and pass-max figures are its worst pass's mean and max |e_f|.
    #[arg(long, value_name = "TASK")]
    pub task: Option<PathBuf>,
    /// Freeze the estimates at k̂_e(0), x̂_e(0) (α = β = 1e-9), as eq. 55 assumes.
    #[arg(long)]
    pub frozen: bool,
    /// The figure the heat map shows.
    #[arg(long, value_enum, default_value = "true-mse")]
    pub figure: crate::sweep::table::Figure,
    /// Write the table as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write the table as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the heat map as SVG.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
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
    /// Run length in seconds of control time, up to 86400 (default: the profile's).
    // Hyphen values (not only negative numbers: `-inf` too) reach our bound's message.
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Headless: fast runs as fast as the CPU allows (simulated time); realtime at the
    /// profile's period. The default is fast for a cell whose time runs by the loop (the
    /// simulator, an emulated cabinet or bus), realtime for any other. The console always
    /// runs realtime.
    #[arg(long, value_enum)]
    pub pace: Option<PaceArg>,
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
    /// One the loop refuses is a warning in the report; the run goes on and exits 0.
    #[arg(long = "command", value_name = "T:CMD[=VALUE]")]
    pub commands: Vec<String>,
    /// Metrics window T0:T1 in seconds (default: the profile's [metrics] window).
    #[arg(long, value_name = "T0:T1", allow_hyphen_values = true)]
    pub window: Option<String>,
    /// Report format (headless; default text).
    #[arg(long, value_enum)]
    pub report: Option<ReportFormat>,
    /// Console: a key script (see `saac --help`).
    #[arg(long, value_name = "FILE")]
    pub keys: Option<PathBuf>,
    /// Console: draw off-screen at W×H and print the last frame; needs --keys.
    #[arg(long, value_name = "WxH", requires = "keys")]
    pub offscreen: Option<String>,
    /// A polishing task file (default: the profile's `task`, if any).
    #[arg(long)]
    pub task: Option<PathBuf>,
    /// Serve the run live over the Foxglove WebSocket protocol (docs/live.md) at ADDR;
    /// `--live` alone: 127.0.0.1:8765, port 0: any free port (the address is printed as
    /// `live: ws://ADDR` on stderr). Anyone who can reach the port sees the run: a
    /// non-loopback address must be given explicitly, and is warned about.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = crate::live::DEFAULT_ADDR)]
    pub live: Option<String>,
}

#[derive(Debug, Args)]
pub struct EmulateArgs {
    /// Listen here instead of at the profile's address (`arcs.address`, `can.address`),
    /// for a cell of one device, e.g. 127.0.0.1:0 (any free port; the address is on the
    /// device's line of stdout).
    #[arg(long)]
    pub listen: Option<String>,
    /// The profile: its cell's devices ([arcs] with [arm]; [can] with [emulator] bus
    /// faults), [sim] physics and faults.
    #[arg(long)]
    pub profile: PathBuf,
    /// Serve one client on each device, then print what each last held as JSON and exit.
    #[arg(long)]
    pub once: bool,
    /// The RDT sensor's stream rate, Hz (1000 to 7000), instead of the profile's
    /// `netft.rate_hz`.
    #[arg(long)]
    pub rdt_rate_hz: Option<f64>,
    /// The part's real pose, apart from the profile: its surface's origin x,y,z (m) and
    /// roll,pitch,yaw (rad) in the base frame (the plate's rest `sim.x_e_m` below it).
    /// For checking a taught frame against a truth the console was not given.
    #[arg(long, value_name = "X,Y,Z,ROLL,PITCH,YAW", allow_hyphen_values = true)]
    pub part_pose: Option<String>,
    /// The tool's real payload, apart from `[arm.tool]`: mass (kg) and centre of mass
    /// cx,cy,cz (m, sensor frame); the emulated sensor reads its weight.
    #[arg(long, value_name = "MASS,CX,CY,CZ", allow_hyphen_values = true)]
    pub payload: Option<String>,
    /// The emulated sensor's own offsets, apart from the profile: force FX,FY,FZ (N) and
    /// torque TX,TY,TZ (N·m) in its frame, added to every reading.
    #[arg(long, value_name = "FX,FY,FZ,TX,TY,TZ", allow_hyphen_values = true)]
    pub sensor_offsets: Option<String>,
}

#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// The folder to write into (made if missing; files of the same names are replaced).
    #[arg(long, default_value = "docs/figures")]
    pub out: PathBuf,
    /// Where the paper's profiles are.
    #[arg(long, default_value = "profiles")]
    pub profiles: PathBuf,
}

#[derive(Debug, Args)]
pub struct TimingArgs {
    /// The profile (default: the console's, profiles/spring-plate.toml).
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// Seconds of measurement, split between the two loops (1 to 3600).
    // Hyphen values (`-inf` too, not only negative numbers) reach our bound's message.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub duration: f64,
    /// Keep the other cores busy with spinning threads meanwhile.
    #[arg(long)]
    pub load: bool,
    /// Also run the engine on an emulated cabinet in process, a third slice each round:
    /// the period's stages (IK and checks) on the cabinet against the simulator's.
    #[arg(long)]
    pub cell: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The MCAP log.
    pub log: PathBuf,
    /// Print JSON.
    #[arg(long, conflicts_with = "markdown")]
    pub json: bool,
    /// Print Markdown, with a row per segment between controller switches.
    #[arg(long)]
    pub markdown: bool,
    /// Also write the periods as CSV to this file.
    #[arg(long, value_name = "OUT")]
    pub csv: Option<PathBuf>,
    /// Metrics window T0:T1 (default: the logged profile's).
    #[arg(long, value_name = "T0:T1", allow_hyphen_values = true)]
    pub window: Option<String>,
}

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The MCAP logs, overlaid in this order.
    #[arg(required = true, value_name = "LOG")]
    pub logs: Vec<PathBuf>,
    /// The figure: FILE.svg (vector) or FILE.png.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Time window T0:T1 in seconds, on the aligned axis (default: the runs whole).
    #[arg(long, value_name = "T0:T1", allow_hyphen_values = true)]
    pub window: Option<String>,
    /// Where each log's t = 0 is: its start, or its first contact.
    #[arg(long, value_enum, default_value = "start")]
    pub align: AlignArg,
    /// Panels or signals, comma-separated: force, position, estimates, task, or signal
    /// names (f_e_n, f_d_n, band, f_hat_n, x_m, x_c_m, x_d_m, x_hat_m, k_hat_n_per_m);
    /// default: all that have data.
    #[arg(long, value_name = "LIST")]
    pub signals: Option<String>,
    /// Figure size in px, WxH (default: 1200 wide, 240 px a panel).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AlignArg {
    Start,
    Contact,
}

#[derive(Debug, Args)]
pub struct ReviewArgs {
    /// A folder of logs, or one log (default: logs).
    pub path: Option<PathBuf>,
    /// Drive the review from a key script (one key name a line, `type=TEXT`, `wait=SECONDS`);
    /// each key waits for the logs being loaded.
    #[arg(long, value_name = "FILE")]
    pub keys: Option<PathBuf>,
    /// Draw off-screen at W×H and print the last frame; needs --keys.
    #[arg(long, value_name = "WxH", requires = "keys")]
    pub offscreen: Option<String>,
}

/// The longest run, and the latest end of a window, in seconds: 24 h. A polishing run
/// lasts minutes and a soak hours; past a day the number is a slip (`1e300` would run
/// until killed while its log fills the disk).
pub const MAX_RUN_S: f64 = 86_400.0;

/// `--duration`: more than 0 and at most `MAX_RUN_S` (NaN and infinities are neither).
pub fn check_duration(d_s: f64) -> Result<(), String> {
    if d_s > 0.0 && d_s <= MAX_RUN_S {
        Ok(())
    } else {
        Err(format!(
            // `{:?}`: 1e300 as 1e300, not its 301 digits.
            "--duration {d_s:?}: must be more than 0 and at most {MAX_RUN_S} s (24 h)"
        ))
    }
}

/// `10:20` → `[10, 20]`, within `[0, MAX_RUN_S]`.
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
    // Comparisons with NaN are false: a NaN end is refused here too.
    if !(t0 >= 0.0 && t0 < t1 && t1 <= MAX_RUN_S) {
        return Err(format!(
            "--window {s:?}: needs 0 <= T0 < T1 <= {MAX_RUN_S} s (24 h)"
        ));
    }
    Ok([t0, t1])
}

/// `80x24` → `(80, 24)`; 20×10 to 1000×500.
pub fn parse_size(s: &str) -> Result<(u16, u16), String> {
    let bad = || format!("--offscreen {s:?}: expected WxH, e.g. 80x24 (20x10 to 1000x500)");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u16 = w.trim().parse().map_err(|_| bad())?;
    let h: u16 = h.trim().parse().map_err(|_| bad())?;
    if !((20..=1000).contains(&w) && (10..=500).contains(&h)) {
        return Err(bad());
    }
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows() {
        assert_eq!(parse_window("10:20"), Ok([10.0, 20.0]));
        assert_eq!(parse_window(" 8 : 20.5"), Ok([8.0, 20.5]));
        assert_eq!(parse_window("0:86400"), Ok([0.0, MAX_RUN_S]));
        for bad in [
            "10",
            "20:10",
            "a:2",
            "-1:2",
            "1:inf",
            "0:86400.5",
            "NaN:1",
            "0:NaN",
        ] {
            assert!(parse_window(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn durations() {
        for ok in [0.005, 20.0, MAX_RUN_S] {
            assert!(check_duration(ok).is_ok(), "{ok}");
        }
        for bad in [
            0.0,
            -5.0,
            86_400.5,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert!(check_duration(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn sizes() {
        assert_eq!(parse_size("80x24"), Ok((80, 24)));
        assert_eq!(parse_size("160X48"), Ok((160, 48)));
        for bad in [
            "80", "80x", "x24", "0x0", "10x10", "80x24x2", "-80x24", "99999x24",
        ] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }
}
