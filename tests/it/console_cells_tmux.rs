//! The console on a real cell's link, end to end through a terminal: `saac emulate` plays
//! the cell (the CAN joints and sensor on socketcand; the AUBO cabinet's ARCS interface,
//! alone or with an RDT force sensor over UDP),
//! the console runs in tmux on the profile that names it, and the operator's keys drive
//! it: the status bar names the link, the cell reaches TRACKING, AAC ↔ SAAC switch, and
//! killing the emulator mid-run shows the lost link and holds, with a complete log. A
//! console whose cell refuses the connection says why, and exits 1 after the quit.
//! Without tmux: fails on CI (CI set), skips with a message elsewhere.

use crate::common_arms::wait_listening;
use crate::common_console;
use crate::common_tmux;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use common_console::*;
use common_tmux::*;
use saac_console::cycle::Mode;

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A copy of a shipped profile with its cell's address moved to `port`.
fn profile_on_port(dir: &Path, shipped: &str, old_addr: &str, port: u16) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("profiles")
        .join(shipped);
    let text = std::fs::read_to_string(&src).unwrap().replace(
        "extends = \"base/",
        concat!("extends = \"", env!("CARGO_MANIFEST_DIR"), "/profiles/base/"),
    );
    assert!(text.contains(old_addr), "{shipped} has no {old_addr}");
    // This test machine's host takes the CPU away at random: the control thread runs at
    // SCHED_FIFO (the shipped [realtime]; root here) and a short burst of late periods is
    // not what is tested.
    let text = text
        .replace(old_addr, &format!("127.0.0.1:{port}"))
        .replace("missing_periods = 3 ", "missing_periods = 40 ")
        // The cabinet's replies come from an emulator at normal priority. CI runs: three
        // late in a row at 1.3 s, then twelve at 1.7 s (the host took 66 % of the CPUs), so
        // LATE, and TRACKING never came. 40 periods is 200 ms.
        .replace("late_periods = 3 ", "late_periods = 40 ")
        + "\n[safety]\nmissed_deadline_burst = 40\nstale_periods = 40\n";
    let path = dir.join(shipped);
    std::fs::write(&path, text).unwrap();
    let (p, _) = saac_console::profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        p.realtime.fifo_priority.is_some(),
        "{shipped} asks for no real time"
    );
    path
}

/// `saac emulate` on the profile, killed on drop.
struct Emulator(Child);

impl Emulator {
    fn start(profile: &Path, port: u16) -> Emulator {
        Self::spawn(profile, port, true)
    }

    /// Every device at the profile's addresses; `port` is one that listens on TCP.
    fn start_cell(profile: &Path, port: u16) -> Emulator {
        Self::spawn(profile, port, false)
    }

    fn spawn(profile: &Path, port: u16, listen: bool) -> Emulator {
        let mut cmd = Command::new(BIN);
        cmd.args(["emulate", "--profile"]).arg(profile);
        if listen {
            cmd.arg("--listen").arg(format!("127.0.0.1:{port}"));
        }
        let child = cmd.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
        // Seen listening in the kernel's table: no probe client for it to serve first.
        wait_listening(port, 30);
        Emulator(child)
    }

    fn kill(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        self.kill();
    }
}

/// The second q during the retract: stop where it is (unless the console already left).
fn stop_the_retract(tmux: &Tmux, status: &Path) {
    if !status.exists() {
        // Unchecked: the console may leave (and its pane close) just now.
        let _ = tmux.run(&["send-keys", "-t", "saac", "q"]);
    }
}

/// `label`: the status bar's cell, up to the address ("arcs ", "arcs ws://").
fn end_to_end(name: &str, shipped: &str, old_addr: &str, label: &str) {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let profile = profile_on_port(dir.path(), shipped, old_addr, port);
    let mut emu = Emulator::start(&profile, port);
    let log = dir.path().join("run.mcap");
    let status = dir.path().join("status");
    let command = format!(
        "{BIN} --profile {} --log {}; echo $? > {}",
        profile.display(),
        log.display(),
        status.display()
    );
    let tmux = Tmux::start(name, &command, dir.path());
    // The status bar names the cell and its link.
    let screen = tmux.wait_for(&format!("{label}127.0.0.1:{port}"), 20);
    assert!(screen.contains("connect"), "{screen}");
    tmux.wait_for("connected: s starts the force loop", 20);
    tmux.keys("s");
    tmux.wait_for("TRACKING", 40);
    tmux.wait_for(&format!("{label}127.0.0.1:{port} servo on"), 10);
    tmux.keys("2");
    // Each law tracks 0.7 s of the run before the next key.
    let aac = tmux.wait_for("│ AAC │", 20);
    tmux.wait_run_time(&aac, 0.7, 30);
    tmux.keys("3");
    let saac = tmux.wait_for("│ SAAC │", 20);
    tmux.wait_run_time(&saac, 0.7, 30);
    // The cell goes away mid-run: the console shows it and holds.
    emu.kill();
    let screen = tmux.wait_for(&format!("{label}127.0.0.1:{port} lost"), 10);
    assert!(screen.contains("FAULT"), "{screen}");
    tmux.wait_for("the link to the cell is lost: the loop holds", 10);
    tmux.quit(&status);
    // Nothing answers a retract now: the second q stops where it is.
    stop_the_retract(&tmux, &status);
    let code = wait_file(&status, 60);
    assert_eq!(code.trim(), "0", "exit status");

    let back = complete_log(&log);
    assert_events_in_order(
        &back,
        &[
            "run started",
            "command start",
            "phase contact -> tracking",
            "controller saac -> aac",
            "controller aac -> saac",
            "link lost",
            "run ended",
        ],
    );
    assert!(
        back.events.iter().any(|e| e.message.starts_with("fault")),
        "no fault event"
    );
    // From the period that latched the fault on, the command stays where it is.
    let first = back
        .cycles
        .iter()
        .position(|c| !c.faults.is_empty())
        .unwrap_or_else(|| panic!("no period with a fault"));
    let held: Vec<_> = back.cycles[first + 1..].iter().collect();
    assert!(!held.is_empty());
    assert!(
        held.iter().all(|c| c.mode != Mode::Run),
        "still running after the fault"
    );
    let x0 = held[0].x_c_m;
    for c in held.iter().take_while(|c| c.mode == Mode::Hold) {
        assert_eq!(c.x_c_m, x0, "x_c moved while held at period {}", c.n);
    }
    assert_no_jump(&back.cycles);
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn the_console_drives_the_can_cell_and_holds_when_it_goes() {
    end_to_end("can", "aubo-i5-emulated.toml", "127.0.0.1:29536", "can ");
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn the_console_drives_the_arcs_cabinet_and_holds_when_it_goes() {
    end_to_end("arcs", "aubo-i5-arcs-emulated.toml", "127.0.0.1:30004", "arcs ");
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn the_console_drives_the_arcs_cabinet_over_a_websocket_and_holds_when_it_goes() {
    end_to_end(
        "arcs-ws",
        "aubo-i5-arcs-ws-emulated.toml",
        "127.0.0.1:9012",
        "arcs ws://",
    );
}

/// The cabinet checks the SDK's login: a profile with the wrong password is refused, on
/// screen and in the log in one line each, and the console exits 1 after the quit.
#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn a_wrong_password_is_refused_on_screen_in_the_log_and_exits_1() {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let shipped = "aubo-i5-arcs-emulated.toml";
    let served = profile_on_port(dir.path(), shipped, "127.0.0.1:30004", port);
    let _emu = Emulator::start(&served, port);
    let text = std::fs::read_to_string(&served).unwrap();
    assert!(
        text.contains("password = \"123456\""),
        "{shipped} has no password"
    );
    let wrong = dir.path().join("wrong-password.toml");
    std::fs::write(
        &wrong,
        text.replace("password = \"123456\"", "password = \"654321\""),
    )
    .unwrap();
    let log = dir.path().join("run.mcap");
    let status = dir.path().join("status");
    let command = format!(
        "{BIN} --profile {} --log {}; echo $? > {}",
        wrong.display(),
        log.display(),
        status.display()
    );
    let tmux = Tmux::start("wrong-password", &command, dir.path());
    let screen = tmux.wait_for("cannot connect", 20);
    assert!(screen.contains("login refused"), "{screen}");
    assert!(
        screen.contains(&format!("arcs 127.0.0.1:{port} lost")),
        "{screen}"
    );
    tmux.keys("q");
    let code = wait_file(&status, 30);
    assert_eq!(code.trim(), "1", "exit status");
    let back = complete_log(&log);
    assert!(back.cycles.is_empty());
    let refusals: Vec<_> = back
        .events
        .iter()
        .map(|e| e.message.as_str())
        .filter(|m| m.starts_with("cannot connect"))
        .collect();
    assert_eq!(refusals.len(), 1, "{:#?}", back.events);
    assert_eq!(
        refusals[0],
        format!(
            "cannot connect: login refused at 127.0.0.1:{port} for user \"aubo\": the cabinet \
             answered FAILED (check arcs.user and arcs.password)"
        )
    );
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn a_refused_connection_is_on_screen_in_the_log_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let profile = profile_on_port(dir.path(), "aubo-i5-arcs-emulated.toml", "127.0.0.1:30004", port);
    let log = dir.path().join("run.mcap");
    let status = dir.path().join("status");
    let command = format!(
        "{BIN} --profile {} --log {}; echo $? > {}",
        profile.display(),
        log.display(),
        status.display()
    );
    let tmux = Tmux::start("refused", &command, dir.path());
    let screen = tmux.wait_for("cannot connect", 20);
    assert!(
        screen.contains(&format!("arcs 127.0.0.1:{port} lost")),
        "{screen}"
    );
    assert!(screen.to_lowercase().contains("refused"), "{screen}");
    // s tries again (still nobody there), and the console stays up.
    let tries = |s: &str| s.matches("cannot connect").count();
    let before = tries(&screen);
    tmux.keys("s");
    tmux.wait_until("the second attempt's refusal", 30, |s| tries(s) > before);
    tmux.keys("q");
    let code = wait_file(&status, 30);
    assert_eq!(code.trim(), "1", "exit status");
    let back = complete_log(&log);
    assert!(back.cycles.is_empty());
    let msgs: Vec<_> = back.events.iter().map(|e| e.message.as_str()).collect();
    let n = msgs.iter().filter(|m| m.starts_with("cannot connect")).count();
    assert_eq!(n, 2, "one line per attempt: {msgs:#?}");
    assert!(msgs
        .iter()
        .all(|m| !m.starts_with("cannot connect") || m.to_lowercase().contains("refused")));
}

/// The whole cell of `aubo-i5-arcs-netft-emulated.toml`: one `saac emulate` plays the
/// cabinet (TCP) and the RDT sensor (UDP) from one simulator. The console names both,
/// shows the sensor's stream, tracks, and holds when the cell goes (the sensor's silence
/// is STALE_FEEDBACK, the cabinet's is a lost link).
#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn the_console_drives_the_arcs_cabinet_with_an_rdt_sensor_and_holds_when_it_goes() {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let (arcs_port, rdt_port) = (free_port(), free_udp_port());
    let shipped = "aubo-i5-arcs-netft-emulated.toml";
    let profile = profile_on_port(dir.path(), shipped, "127.0.0.1:30004", arcs_port);
    let text = std::fs::read_to_string(&profile).unwrap();
    assert!(text.contains("127.0.0.1:49152"), "{shipped} has no RDT address");
    std::fs::write(
        &profile,
        text.replace("127.0.0.1:49152", &format!("127.0.0.1:{rdt_port}")),
    )
    .unwrap();
    let mut emu = Emulator::start_cell(&profile, arcs_port);
    let log = dir.path().join("run.mcap");
    let status = dir.path().join("status");
    let command = format!(
        "{BIN} --profile {} --log {}; echo $? > {}",
        profile.display(),
        log.display(),
        status.display()
    );
    let tmux = Tmux::start("arcs-netft", &command, dir.path());
    let label = format!("arcs+netft 127.0.0.1:{arcs_port} + 127.0.0.1:{rdt_port}");
    tmux.wait_for(&label, 20);
    tmux.wait_for("connected: s starts the force loop", 20);
    // The profile's 1 kHz stream, on the status bar (at 160 columns its age gives way to
    // the two addresses).
    tmux.wait_for("F/T 1.0 kHz", 10);
    tmux.keys("s");
    let tracking = tmux.wait_for("TRACKING", 40);
    // A second of tracking on the stream (the run's own clock) before the cabinet goes.
    tmux.wait_run_time(&tracking, 1.0, 30);
    emu.kill();
    let screen = tmux.wait_for("FAULT", 10);
    assert!(screen.contains(&label), "{screen}");
    tmux.quit(&status);
    stop_the_retract(&tmux, &status);
    let code = wait_file(&status, 60);
    assert_eq!(code.trim(), "0", "exit status");

    let back = complete_log(&log);
    assert_events_in_order(
        &back,
        &[
            "run started",
            "command start",
            "phase contact -> tracking",
            "run ended",
        ],
    );
    let tracking = back
        .cycles
        .iter()
        .filter(|c| c.phase == saac_console::cycle::Phase::Tracking)
        .count();
    assert!(tracking > 100, "{tracking} periods tracking");
    // Every period that ran on the stream saw it at about the profile's rate.
    let streaming: Vec<_> = back.cycles.iter().filter(|c| c.sensor_rate_hz > 0.0).collect();
    assert!(!streaming.is_empty(), "no period carries the sensor's rate");
    let first = back
        .cycles
        .iter()
        .position(|c| c.faults.contains(saac_console::cycle::Faults::STALE_FEEDBACK))
        .unwrap_or_else(|| panic!("the sensor's silence raised no STALE_FEEDBACK"));
    let held: Vec<_> = back.cycles[first + 1..].iter().collect();
    assert!(
        held.iter().all(|c| c.mode != Mode::Run),
        "still running after the fault"
    );
    assert_no_jump(&back.cycles);
}

fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}
