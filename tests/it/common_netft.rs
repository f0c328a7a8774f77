//! Whole sim+netft runs for the RDT tests: paper case S1 with its force over RDT, the
//! sensor played in-process on loopback (`netft.emulated = true`), at realtime pace (the
//! stream is wall-clock), logged and read back.

use std::net::SocketAddr;
use std::path::Path;

use saac_console::cycle::{Faults, Mode};
use saac_console::headless;
use saac_console::log::{read_log, LogContents};
use saac_console::netft::client::{self, NetftStats};
use saac_console::pacer::Pace;
use saac_console::profile;
use saac_console::run_setup::{LogChoice, Options};

pub const S1: &str = "profiles/paper-s1.toml";
/// paper-s1.toml: control.period_s.
pub const T_S: f64 = 0.005;
/// Set in the [netft] table below (also the default).
pub const STALE_S: f64 = 0.02;
/// The emulator's rate, set below: one record a millisecond.
pub const RATE_HZ: f64 = 1000.0;
/// paper-s1.toml leaves [safety] at its defaults: 0.5 s of hold on bad data.
pub const BAD_DATA_HOLD_PERIODS: usize = 100; // 0.5 / 0.005

/// S1 with `[cell]` and `[netft]` (and `extra`, e.g. `[[netft.fault]]` tables) added.
pub fn profile_text(address: &str, extra: &str) -> String {
    let base = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(S1)).unwrap();
    // S1's [realtime] puts the control thread under SCHED_FIFO pinned to CPU 1 and keeps
    // the I/O threads off it; runs side by side on a small test machine must not compete
    // at that priority. It is the last table of the file.
    let base = base.split("\n[realtime]").next().unwrap();
    format!(
        "{base}\n[cell]\narm = \"sim\"\nsensor = \"netft\"\n\n[netft]\naddress = \"{address}\"\n\
         emulated = true\nstale_s = {STALE_S:?}\nrate_hz = {RATE_HZ:?}\n{extra}"
    )
}

pub struct NetftRun {
    pub log: LogContents,
    /// Log time of the run's start (the pacer's start: period n is due n·T later).
    pub p0_ns: u64,
    /// Log time taken before the cell was opened, so before the emulator's stream began.
    pub start_epoch_ns: u64,
    /// The receive task's counters at the end of the run.
    pub stats: NetftStats,
}

impl NetftRun {
    /// The periods that may hold the start of an emulator fault at `at_s` (seconds from
    /// the emulator's first Start request, which came between `start_epoch_ns` and the
    /// pacer's start): `[lo, hi]` by the period's deadline.
    pub fn fault_window(&self, at_s: f64) -> (usize, usize) {
        let open_s = (self.p0_ns - self.start_epoch_ns) as f64 / 1e9;
        let lo = ((at_s - open_s) / T_S).floor().max(0.0) as usize;
        let hi = (at_s / T_S).ceil() as usize;
        (lo, hi)
    }

    /// The first period whose faults carry `bit`.
    pub fn first_with(&self, bit: Faults) -> Option<usize> {
        self.log.cycles.iter().position(|c| c.faults.contains(bit))
    }

    /// The event `message` is in the log at period `n`'s time, as an error.
    pub fn assert_event_at(&self, message: &str, n: usize) {
        let ev = self
            .log
            .events
            .iter()
            .find(|e| e.message == message)
            .unwrap_or_else(|| panic!("no event {message:?}"));
        assert_eq!(
            ev.log_time_ns, self.log.cycle_log_times_ns[n],
            "{message}: logged at the period that latched it"
        );
    }

    /// Nothing wrong and the loop in Run in periods `0..end`.
    pub fn assert_clean_before(&self, end: usize, what: &str) {
        for c in &self.log.cycles[..end] {
            assert!(
                c.faults.is_empty() && c.mode == Mode::Run,
                "{what}: period {} before the fault: faults {:?}, mode {:?}",
                c.n,
                c.faults.names().collect::<Vec<_>>(),
                c.mode
            );
        }
    }
}

pub fn sensor_addr(address: &str) -> SocketAddr {
    address.parse().unwrap()
}

/// Run `text` headless for `duration_s` at realtime pace with a log; check the log is
/// complete with every period in it.
pub fn run(name: &str, address: &str, text: &str, duration_s: f64) -> NetftRun {
    // A real-time run: in one of the binary's few real-time slots.
    let _slot = crate::realtime::slot();
    run_in_slot(name, address, text, duration_s)
}

/// `run`, for a caller that holds a real-time slot already (one that starts something
/// alongside the run, which must not wait on the slot).
pub fn run_in_slot(name: &str, address: &str, text: &str, duration_s: f64) -> NetftRun {
    let dir = tempfile::tempdir().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(S1);
    let mut p = profile::parse(text, &path).unwrap_or_else(|e| panic!("{name}: {e}"));
    p.metrics.duration_s = duration_s;
    let log_path = dir.path().join(format!("{name}.mcap"));
    let opts = Options {
        profile_path: path,
        controller: None,
        duration_s: Some(duration_s),
        pace: Pace::Realtime,
        log: LogChoice::File(log_path.clone()),
        script: vec![],
        window_s: None,
        task_path: None,
    };
    headless::run(&opts, p, text).unwrap_or_else(|e| panic!("{name}: {e:#}"));
    let log = read_log(&log_path, false).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(log.complete, "{name}: log complete");
    let periods = (duration_s / T_S).round() as usize;
    assert_eq!(log.cycles.len(), periods, "{name}: one record a period");
    for (i, c) in log.cycles.iter().enumerate() {
        assert_eq!(c.n, i as u64, "{name}: periods contiguous");
    }
    assert!(
        log.cycle_log_times_ns.windows(2).all(|w| w[0] < w[1]),
        "{name}: log times increase"
    );
    let p0_ns = log
        .events
        .iter()
        .find(|e| e.message == "run started")
        .map(|e| e.log_time_ns)
        .unwrap_or_else(|| panic!("{name}: no run-started event"));
    let start_epoch_ns = log.meta.as_ref().unwrap().start_epoch_ns;
    assert!(start_epoch_ns <= p0_ns);
    let probe = client::probe(sensor_addr(address)).unwrap_or_else(|| panic!("{name}: no stream"));
    let stats = probe.counters.snapshot();
    NetftRun {
        log,
        p0_ns,
        start_epoch_ns,
        stats,
    }
}
