//! The emulated arms as a person runs them: a shipped cell profile with the task's surface,
//! its devices on free loopback ports, `saac emulate` playing them, and `saac run
//! --headless` on it; the same profile with `[cell]` on the simulator, in process.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use saac_console::cycle::{Cycle, TaskState};
use saac_console::log::read_log;
use serde_json::Value;

pub const BIN: &str = env!("CARGO_BIN_EXE_saac");

/// The emulated arms of the shipped profiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arm {
    /// The AUBO cabinet's ARCS interface with its own sensor (fast pace in lockstep).
    Arcs,
    /// The AUBO cabinet's ARCS interface with an RDT sensor (real time).
    ArcsRdt,
    /// CiA 402 joint drives with the bus's F/T node (socketcand, fast pace in lockstep).
    Cia402,
    /// AUBO's joint registers with an RDT sensor (real time).
    AuboRdt,
    /// The project's own CAN mapping (`protocol = "saac"`) with the bus's F/T node: the
    /// CiA 402 profile on it (socketcand, fast pace in lockstep).
    Saac,
}

impl Arm {
    pub fn profile(self) -> &'static str {
        match self {
            Arm::Arcs => "aubo-i5-arcs-emulated.toml",
            Arm::ArcsRdt => "aubo-i5-arcs-netft-emulated.toml",
            Arm::Cia402 => "aubo-i5-emulated.toml",
            Arm::AuboRdt => "aubo-i5-joints-emulated.toml",
            Arm::Saac => "aubo-i5-emulated.toml",
        }
    }

    /// What it changes in its shipped profile.
    fn edits(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Arm::Saac => &[("protocol = \"cia402\" ", "protocol = \"saac\" ")],
            _ => &[],
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Arm::Arcs => "ARCS",
            Arm::ArcsRdt => "ARCS + RDT",
            Arm::Cia402 => "CiA 402 + F/T node",
            Arm::AuboRdt => "AUBO joints + RDT",
            Arm::Saac => "saac mapping + F/T node",
        }
    }

    /// The addresses of its devices in the shipped profile, and whether each is UDP.
    fn addresses(self) -> &'static [(&'static str, bool)] {
        match self {
            Arm::Arcs => &[("127.0.0.1:30004", false)],
            Arm::ArcsRdt => &[("127.0.0.1:30004", false), ("127.0.0.1:49152", true)],
            Arm::Cia402 | Arm::Saac => &[("127.0.0.1:29536", false)],
            Arm::AuboRdt => &[("127.0.0.1:29536", false), ("127.0.0.1:49152", true)],
        }
    }

    /// Its force streams over RDT, in wall time: the run is at real time.
    pub fn realtime(self) -> bool {
        matches!(self, Arm::ArcsRdt | Arm::AuboRdt)
    }
}

/// A shipped task and the profile whose `[sim.surface]` it polishes.
#[derive(Debug, Clone, Copy)]
pub struct ShippedTask {
    pub file: &'static str,
    pub surface_of: &'static str,
}

pub const TASKS: [ShippedTask; 5] = [
    ShippedTask {
        file: "line-soft-patch.toml",
        surface_of: "soft-patch.toml",
    },
    ShippedTask {
        file: "line-step-edge.toml",
        surface_of: "step-edge.toml",
    },
    ShippedTask {
        file: "line-tilted.toml",
        surface_of: "tilted-plate.toml",
    },
    ShippedTask {
        file: "line-wavy.toml",
        surface_of: "wavy-plate.toml",
    },
    ShippedTask {
        file: "raster-soft-patch.toml",
        surface_of: "soft-patch.toml",
    },
];

pub fn profiles() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
}

pub fn free_port(udp: bool) -> u16 {
    if udp {
        std::net::UdpSocket::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port()
    } else {
        std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port()
    }
}

/// The `[sim.surface]` table of a shipped profile, as its text.
fn surface_table(profile: &str) -> String {
    let text = std::fs::read_to_string(profiles().join(profile)).unwrap();
    let at = text
        .find("[sim.surface]")
        .unwrap_or_else(|| panic!("{profile} has no [sim.surface]"));
    let rest = &text[at + 1..];
    let end = rest.find("\n[").map_or(text.len(), |e| at + 1 + e);
    text[at..end].to_string()
}

/// `extra`'s lines `[table] key = value` put into that table of `text` (after its header,
/// or in a new one at the end).
fn extra_in_tables(text: &str, extra: &str) -> String {
    let mut out = text.to_string();
    for line in extra.lines().filter(|l| !l.trim().is_empty()) {
        let (table, kv) = line
            .split_once(' ')
            .unwrap_or_else(|| panic!("not `[table] key = value`: {line}"));
        let header = format!("\n{table}\n");
        match out.find(&header) {
            Some(at) => out.insert_str(at + header.len(), &format!("{kv}\n")),
            // A table the profile leaves to its base: its own, at the end.
            None => out.push_str(&format!("{header}{kv}\n")),
        }
    }
    out
}

/// What a run gave.
pub struct Run {
    pub report: Value,
    pub cycles: Vec<Cycle>,
    pub log: PathBuf,
}

impl Run {
    pub fn passes(&self) -> Vec<Value> {
        self.report["passes"].as_array().cloned().unwrap_or_default()
    }
}

/// An emulated cell of a shipped profile with a task's surface, on free ports.
pub struct Cell {
    pub arm: Arm,
    pub profile: PathBuf,
    pub sim_twin: PathBuf,
    /// A TCP port its emulator listens on (the arm's).
    pub port: u16,
    dir: PathBuf,
}

impl Cell {
    /// `extra`: lines `[table] key = value` put into both profiles' tables.
    pub fn new(dir: &Path, arm: Arm, surface_of: &str, extra: &str) -> Cell {
        let mut text = std::fs::read_to_string(profiles().join(arm.profile()))
            .unwrap()
            .replace(
                "extends = \"base/",
                concat!("extends = \"", env!("CARGO_MANIFEST_DIR"), "/profiles/base/"),
            );
        for (from, to) in arm.edits() {
            assert!(text.contains(from), "{} has no {from}", arm.profile());
            text = text.replace(from, to);
        }
        let mut port = 0;
        for (addr, udp) in arm.addresses() {
            assert!(text.contains(addr), "{} has no {addr}", arm.profile());
            let p = free_port(*udp);
            if !udp && port == 0 {
                port = p;
            }
            text = text.replace(addr, &format!("127.0.0.1:{p}"));
        }
        assert!(!text.contains("[sim.surface]"), "{} has a surface", arm.profile());
        // This host takes the CPU away at random: a short burst of late periods or of
        // late answers is not what is tested (as in the console's cell tests).
        let text = extra_in_tables(&text, extra)
            .replace("missing_periods = 3 ", "missing_periods = 40 ")
            .replace("late_periods = 3 ", "late_periods = 40 ")
            .replace("stale_s = 0.02 ", "stale_s = 0.2 ")
            + "\n"
            // No surface: the flat plate.
            + &(if surface_of.is_empty() { String::new() } else { surface_table(surface_of) })
            + "\n[safety]\nmissed_deadline_burst = 40\nstale_periods = 40\n";
        let profile = dir.join(arm.profile());
        std::fs::write(&profile, &text).unwrap();
        let (arm_kind, sensor_kind) = match arm {
            Arm::Arcs => ("arcs", "arcs"),
            Arm::ArcsRdt => ("arcs", "netft"),
            Arm::Cia402 | Arm::Saac => ("can", "can"),
            Arm::AuboRdt => ("can", "netft"),
        };
        let twin = text
            .replace(&format!("arm = \"{arm_kind}\""), "arm = \"sim\"")
            .replace(&format!("sensor = \"{sensor_kind}\""), "sensor = \"sim\"");
        let sim_twin = dir.join(format!("sim-{}", arm.profile()));
        std::fs::write(&sim_twin, twin).unwrap();
        Cell {
            arm,
            profile,
            sim_twin,
            port,
            dir: dir.to_path_buf(),
        }
    }

    /// The task on the simulator in process, at fast pace.
    pub fn run_on_the_simulator(&self, task: &str) -> Run {
        run_headless(
            &self.sim_twin,
            task,
            &self.dir.join("sim.mcap"),
            &["--pace", "fast"],
        )
    }

    /// The task on the simulator in process with the noise seed `seed`.
    pub fn run_on_the_simulator_seeded(&self, task: &str, seed: u64) -> Run {
        let text = std::fs::read_to_string(&self.sim_twin).unwrap() + &format!("\n[sim]\nseed = {seed}\n");
        let path = self.dir.join(format!("sim-seed-{seed}.toml"));
        std::fs::write(&path, text).unwrap();
        run_headless(
            &path,
            task,
            &self.dir.join(format!("sim-{seed}.mcap")),
            &["--pace", "fast"],
        )
    }

    /// The task on the emulated arm, `saac emulate` playing its devices.
    pub fn run_emulated(&self, task: &str) -> Run {
        self.run_emulated_with(task, &[])
    }

    /// The same with `--command`s (`t:command`).
    pub fn run_emulated_with(&self, task: &str, commands: &[String]) -> Run {
        self.run_emulated_on(task, commands, &[])
    }

    /// The same against an emulator given `emulator_args` (a hidden part pose, payload).
    pub fn run_emulated_on(&self, task: &str, commands: &[String], emulator_args: &[&str]) -> Run {
        let mut emu = Emulator::start_with(&self.profile, self.port, emulator_args);
        let log = self.dir.join("arm.mcap");
        let mut args: Vec<&str> = if self.arm.realtime() {
            vec![]
        } else {
            vec!["--pace", "fast"]
        };
        for c in commands {
            args.extend(["--command", c.as_str()]);
        }
        let r = run_headless(&self.profile, task, &log, &args);
        emu.kill();
        r
    }
}

pub fn run_headless(profile: &Path, task: &str, log: &Path, extra: &[&str]) -> Run {
    let _ = std::fs::remove_file(log);
    let out = Command::new(BIN)
        .args(["run", "--headless", "--report", "json", "--profile"])
        .arg(profile)
        .arg("--task")
        .arg(profiles().join("tasks").join(task))
        .arg("--log")
        .arg(log)
        .args(extra)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{task} on {}: {stdout}{}",
        profile.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    let cycles = read_log(log, false).unwrap().cycles;
    Run {
        report,
        cycles,
        log: log.to_path_buf(),
    }
}

/// Whether something listens on TCP `port`, from the kernel's tables: unlike a probe
/// connection, this leaves the server no client to serve (and see go) first.
pub fn listening(port: u16) -> bool {
    let want = format!(":{port:04X}");
    ["/proc/net/tcp", "/proc/net/tcp6"].iter().any(|table| {
        let text = std::fs::read_to_string(table).unwrap_or_default();
        text.lines().skip(1).any(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            // 0A: TCP_LISTEN.
            f.len() > 3 && f[1].ends_with(&want) && f[3] == "0A"
        })
    })
}

/// Poll `listening` every 50 ms; fails after `timeout_s`.
pub fn wait_listening(port: u16, timeout_s: u64) {
    let t0 = Instant::now();
    while !listening(port) {
        assert!(
            t0.elapsed() < Duration::from_secs(timeout_s),
            "nothing listened on port {port} within {timeout_s} s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// `saac emulate` on a profile, every device at its address; killed on drop.
pub struct Emulator(Child);

impl Emulator {
    pub fn start(profile: &Path, port: u16) -> Emulator {
        Emulator::start_with(profile, port, &[])
    }

    /// With `saac emulate`'s own arguments (a part pose, a payload).
    pub fn start_with(profile: &Path, port: u16, args: &[&str]) -> Emulator {
        let child = Command::new(BIN)
            .args(["emulate", "--profile"])
            .arg(profile)
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        wait_listening(port, 30);
        Emulator(child)
    }

    pub fn kill(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        self.kill();
    }
}

fn f(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

pub fn print_passes(arm: Arm, task: &str, sim: &Run, on_arm: &Run) {
    for (s, a) in sim.passes().iter().zip(on_arm.passes()) {
        eprintln!(
            "| {} | {task} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} |",
            arm.name(),
            s["pass"],
            f(s, "mean_abs_error_n"),
            f(&a, "mean_abs_error_n"),
            f(s, "max_abs_error_n"),
            f(&a, "max_abs_error_n"),
            s["contact_losses"],
            a["contact_losses"]
        );
    }
}

/// Per pass: mean and max |e_f| within 5 % (or 0.005 N), the same contact losses.
pub fn assert_same_passes(arm: Arm, task: &str, sim: &Run, on_arm: &Run) {
    let (s, a) = (sim.passes(), on_arm.passes());
    assert!(!s.is_empty(), "{task}: no pass on the simulator");
    assert_eq!(s.len(), a.len(), "{task} on {}: passes", arm.name());
    for (ps, pa) in s.iter().zip(&a) {
        for k in ["mean_abs_error_n", "max_abs_error_n"] {
            let (want, got) = (f(ps, k), f(pa, k));
            let tol = (0.05 * want.abs()).max(0.005);
            assert!(
                (got - want).abs() <= tol,
                "{task} on {}, pass {}: {k} {got} N against the simulator's {want} N",
                arm.name(),
                ps["pass"]
            );
        }
        assert_eq!(
            ps["contact_losses"],
            pa["contact_losses"],
            "{task} on {}",
            arm.name()
        );
    }
}

/// Per pass: mean and max |e_f| within the range the simulator gives over noise seeds
/// (widened by 10 %, or 0.005 N), the contact losses one of theirs. For an arm whose
/// sensor draws its own noise (an RDT sensor's fresh sample in every record): its noise
/// is another draw of the same law, not the simulator's draw, and it runs in real time,
/// where the host's scheduling moves a record by a period now and then (on a loaded CI
/// host the wavy line's max came 0.5 % past the seeds' range widened by 5 %).
pub fn assert_passes_within_seeds(arm: Arm, task: &str, sims: &[Run], on_arm: &Run) {
    let a = on_arm.passes();
    for sim in sims {
        assert_eq!(sim.passes().len(), a.len(), "{task} on {}: passes", arm.name());
    }
    for (i, pa) in a.iter().enumerate() {
        for k in ["mean_abs_error_n", "max_abs_error_n"] {
            let of_seeds: Vec<f64> = sims.iter().map(|s| f(&s.passes()[i], k)).collect();
            let lo = of_seeds.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = of_seeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let (lo, hi) = (lo - (0.1 * lo).max(0.005), hi + (0.1 * hi).max(0.005));
            let got = f(pa, k);
            assert!(
                (lo..=hi).contains(&got),
                "{task} on {}, pass {}: {k} {got} N outside the seeds' [{lo}, {hi}] N",
                arm.name(),
                pa["pass"]
            );
        }
        assert!(
            sims.iter()
                .any(|s| s.passes()[i]["contact_losses"] == pa["contact_losses"]),
            "{task} on {}, pass {}: contact losses",
            arm.name(),
            pa["pass"]
        );
    }
}

/// The distance from `p` to the segment `a`–`b`.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let u = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
}

/// While the path runs, the tool tip (the FK of the measured joints) is within `tol_m`
/// of the task's path.
pub fn assert_tip_on_the_path(arm: Arm, task: &str, on_arm: &Run, tol_m: f64) {
    let t = saac_console::task::load(&profiles().join("tasks").join(task)).unwrap();
    let strokes = saac_console::task::path::strokes(&t.path.geometry().unwrap());
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for c in on_arm.cycles.iter().filter(|c| c.task == TaskState::Running) {
        let p = [c.tip_x_m, c.tip_y_m];
        assert!(p.iter().all(|v| v.is_finite()), "period {}: no tool tip", c.n);
        let d = strokes
            .iter()
            .map(|s| to_segment(p, s.from_m, s.to_m))
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
        n += 1;
    }
    assert!(n > 100, "{task} on {}: {n} periods on the path", arm.name());
    eprintln!(
        "{task} on {}: the tip's farthest from the path {:.4} mm",
        arm.name(),
        worst * 1e3
    );
    assert!(
        worst <= tol_m,
        "{task} on {}: the tool tip went {:.3} mm from the path",
        arm.name(),
        worst * 1e3
    );
}
