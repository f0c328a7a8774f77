//! An independent peer: PyPI `websockets` as a Foxglove WebSocket client of a real-time
//! headless run's live view (tests/python/live_peer.py). One client checks serverInfo
//! and the advertised channels and reads /saac/cycle and /saac/event to the end; its
//! cycles must be the log's (PyPI `mcap`), byte for byte, by log time. A second client
//! stops reading: the server must drop it (its line on stderr names it), while the run
//! loses nothing: no log period dropped, no viewer record dropped, no missed deadline.
//!
//! This VM's host takes the CPUs away for several ms at random (tests/netft_full_path.rs
//! measures it): a run with a missed deadline is run again, three times at most; every
//! other check holds on every run. Ignored where python3 could not import websockets,
//! mcap and zstandard when it was built (build.rs), except on CI, where that fails.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

use serde_json::Value;

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/live_peer.py");
const DURATION_S: u32 = 10;
const PERIODS: u64 = DURATION_S as u64 * 200;

fn python(args: &[&str]) -> (bool, String) {
    let o = Command::new("python3").arg(SCRIPT).args(args).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.success(), text)
}

/// One run with both clients; returns the report's timing.
fn attempt(dir: &Path, k: u32) -> Value {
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
    t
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
    for k in 0..3 {
        let t = attempt(dir.path(), k);
        let missed = t["missed_deadlines"].as_u64().unwrap();
        if missed == 0 {
            return;
        }
        eprintln!(
            "attempt {}: {missed} missed deadlines (worst {} µs late): the host took the CPU; run again",
            k + 1,
            t["period_error_max_us"]
        );
    }
    panic!("a missed deadline in each of 3 runs");
}
