//! An independent peer: PyPI `websockets` as a Foxglove WebSocket client of a real-time
//! headless run's live view (tests/python/live_peer.py). One client checks serverInfo
//! and the advertised channels and reads /saac/cycle and /saac/event to the end; its
//! cycles must be the log's (PyPI `mcap`), byte for byte, by log time. One offering only
//! `foxglove.sdk.v1` gets that subprotocol and the same channels. A further client
//! stops reading: the server must drop it (its line on stderr names it), while the run
//! loses nothing: no log period dropped, no viewer record dropped, no missed deadline.
//!
//! This VM's host takes the CPUs away for several ms at random (tests/it/netft_full_path.rs
//! measures it). A bare probe thread on the control thread's CPU measures those stalls in
//! the same run, with their wall-clock time: every missed deadline of the run (a period
//! in the log that woke more than a period late) must have a stall of the probe at the
//! same time (within 50 ms) at least as long (less 1 ms), or the test fails. Ignored where python3 could not import websockets,
//! mcap and zstandard when it was built (build.rs), except on CI, where that fails.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

use saac_console::pacer::{monotonic_ns, sleep_until_ns};
use saac_console::timefmt::now_epoch_ns;
use serde_json::Value;

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/live_peer.py");
/// Long enough for the stuck client's 1 MiB queue to fill (about 4 s) after it connects.
const DURATION_S: u32 = 12;
const PERIODS: u64 = DURATION_S as u64 * 200;

/// spring-plate's `[realtime] cpu` and `fifo_priority`.
const CONTROL_CPU: usize = 1;
const CONTROL_FIFO: i32 = 80;
const PROBE_TICK_NS: u64 = 250_000;
/// A period this late (one period) is a missed deadline.
const MISSED_US: f64 = 5000.0;
/// The probe keeps the stalls over 1 ms.
const STALL_NS: u64 = 1_000_000;

/// A bare absolute-deadline loop on the control CPU at a SCHED_FIFO priority just below
/// the control thread's: nothing but the control thread (some 20 µs a period), the
/// kernel's own and the host delay it, so its lateness is the time the host took that
/// CPU away: (wall-clock ns when it woke, ns late) of each stall.
struct Probe {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<Vec<(u64, u64)>>,
}

impl Probe {
    fn start() -> Probe {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            // SAFETY: a zeroed cpu_set_t is empty; the CPU index is below CPU_SETSIZE.
            unsafe {
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                libc::CPU_SET(CONTROL_CPU, &mut set);
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
            }
            // Refused (no privilege): the control thread is refused it too, and the probe's
            // stalls then include the other processes' time slices.
            let _ = saac_console::io::runtime::set_fifo(CONTROL_FIFO - 1);
            let mut stalls = Vec::new();
            let mut deadline = monotonic_ns();
            while !flag.load(Ordering::Relaxed) {
                deadline += PROBE_TICK_NS;
                sleep_until_ns(deadline);
                let late = monotonic_ns().saturating_sub(deadline);
                if late > STALL_NS {
                    stalls.push((now_epoch_ns(), late));
                    deadline = monotonic_ns();
                }
            }
            stalls
        });
        Probe { stop, thread }
    }

    fn stalls(self) -> Vec<(u64, u64)> {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

fn python(args: &[&str]) -> (bool, String) {
    let o = Command::new("python3").arg(SCRIPT).args(args).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.success(), text)
}

/// The run's missed deadlines from its log: (log time, µs late).
fn missed_deadlines(log: &Path) -> Vec<(u64, f64)> {
    let bytes = std::fs::read(log).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/saac/cycle")
        .filter_map(|m| {
            let c: Value = serde_json::from_slice(&m.data).unwrap();
            let late = c["period_error_us"].as_f64().unwrap_or(0.0);
            (late > MISSED_US).then_some((m.log_time, late))
        })
        .collect()
}

/// One run with both clients; returns the report's timing and the log.
fn attempt(dir: &Path, k: u32) -> (Value, std::path::PathBuf) {
    let log = dir.join(format!("live-{k}.mcap"));
    let out = dir.join(format!("live-{k}.json"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_saac"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "--headless", "--profile", "profiles/spring-plate.toml"])
        .args(["--pace", "realtime", "--duration", &DURATION_S.to_string()])
        .args(["--live", "127.0.0.1:0", "--report", "json", "--log"])
        .arg(&log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let lines = Arc::new(Mutex::new(Vec::<String>::new()));
    let (url_tx, url_rx) = mpsc::channel();
    let keep = lines.clone();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(url) = line.strip_prefix("live: ws://") {
                let _ = url_tx.send(format!("ws://{url}"));
            }
            keep.lock().unwrap().push(line);
        }
    });
    let url = url_rx
        .recv_timeout(Duration::from_secs(30))
        .unwrap_or_else(|_| panic!("no `live: ws://` line: {:?}", lines.lock().unwrap()));
    let (ok, collected) = python(&["collect", &url, out.to_str().unwrap()]);
    let run = child.wait_with_output().unwrap();
    reader.join().unwrap();
    let stderr = lines.lock().unwrap().join("\n");
    assert!(ok, "collect: {collected}\nsaac: {stderr}");
    assert!(run.status.success(), "saac: {stderr}");
    eprintln!("attempt {}: {}", k + 1, collected.trim());

    let live: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    // The stuck client was dropped by the server, and said so, naming it.
    let stuck = live["stuck_addr"].as_str().unwrap();
    let drops: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("live: dropped client"))
        .collect();
    assert_eq!(drops.len(), 1, "{stderr}");
    assert!(
        drops[0].starts_with(&format!("live: dropped client {stuck}: ")),
        "{stderr}"
    );
    assert_eq!(live["stuck_closed"], true, "the stuck client's connection ended");
    // A client offering only foxglove.sdk.v1 got it, and the same channels.
    assert_eq!(live["sdk_client"]["subprotocol"], "foxglove.sdk.v1");
    assert_eq!(live["sdk_client"]["channels"], live["channels"]);
    let cycles = live["cycles"].as_array().unwrap();
    let stuck_n = live["stuck_received"].as_u64().unwrap();
    assert!(
        stuck_n < cycles.len() as u64 / 2,
        "the stuck client got {stuck_n} messages, the reading one {} cycles",
        cycles.len()
    );
    // The reading one got every period from its subscription to the run's last.
    let last: Value = serde_json::from_str(cycles.last().unwrap()[1].as_str().unwrap()).unwrap();
    assert_eq!(
        last["n"].as_u64(),
        Some(PERIODS - 1),
        "the last period reached the client"
    );
    assert!(cycles.len() as u64 >= PERIODS / 2, "{} cycles", cycles.len());
    assert_eq!(live["server_info"]["metadata"]["profile_name"], "spring-plate");

    let (same, compared) = python(&["compare", out.to_str().unwrap(), log.to_str().unwrap()]);
    assert!(same, "{compared}");
    assert!(compared.starts_with("ok "), "{compared}");
    eprintln!("attempt {}: {}", k + 1, compared.trim());

    let report: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["cycles"].as_u64(), Some(PERIODS));
    let t = report["timing"].clone();
    assert_eq!(t["dropped"], 0, "no log period dropped: {t}");
    assert_eq!(t["viewer_dropped"], 0, "the live ring never filled: {t}");
    (t, log)
}

#[test]
#[cfg_attr(
    not(saac_peer_websockets),
    ignore = "needs python3 with websockets, mcap and zstandard (pip install websockets mcap zstandard); then touch build.rs"
)]
fn pypi_websockets_sees_the_logs_cycles_live_and_a_stuck_client_is_dropped() {
    let ok = Command::new("python3")
        .args(["-c", "import websockets.asyncio.client, mcap.reader, zstandard"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "python3 cannot import websockets, mcap, zstandard (pip install websockets mcap zstandard)"
    );
    let dir = tempfile::tempdir().unwrap();
    let probe = Probe::start();
    let (t, log) = attempt(dir.path(), 0);
    let stalls = probe.stalls();
    let missed = missed_deadlines(&log);
    assert_eq!(
        missed.len() as u64,
        t["missed_deadlines"].as_u64().unwrap(),
        "{t}"
    );
    let worst_stall_us = stalls.iter().map(|s| s.1).max().unwrap_or(0) / 1000;
    eprintln!(
        "{} missed deadlines (worst {} µs late); {} stalls of the control CPU over 1 ms, the longest {worst_stall_us} µs",
        missed.len(),
        t["period_error_max_us"],
        stalls.len()
    );
    for (at, late_us) in missed {
        let explained = stalls.iter().any(|&(when, stall)| {
            when.abs_diff(at) <= 50_000_000 && stall as f64 / 1000.0 >= late_us - 1000.0
        });
        assert!(
            explained,
            "a missed deadline at log time {at} ({late_us:.0} µs late) without the host stopping the control CPU then: {stalls:?}"
        );
    }
}
