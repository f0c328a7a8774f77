//! End to end, through a real terminal: the binary in a detached tmux server of its own
//! (own socket, fixed 160×48), driven with the operator's keys. It reaches TRACKING on
//! the simulator, switches SAAC → AAC → SAAC, raises f_d, presses Space and quits; the
//! log must then hold those events and the motion must be smooth. A second test closes
//! the terminal (SIGHUP) and checks the log is complete.
//! Without tmux: fails on CI (CI set), skips with a message elsewhere.

use crate::common_console;
use crate::common_tmux;

use common_console::*;
use common_tmux::*;
use saac_console::cycle::Mode;

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn keys_drive_the_cell_and_the_log_has_it_all() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let status = dir.path().join("status");
    let command = format!(
        "{BIN} --profile {} --log {}; echo $? > {}",
        profile().display(),
        log.display(),
        status.display()
    );
    let tmux = Tmux::start("keys", &command, dir.path());
    tmux.wait_for("not started", 20);
    tmux.keys("s");
    tmux.wait_for("TRACKING", 40);
    // The rest at 80×24: the console redraws for the new size.
    let out = tmux.run(&["resize-window", "-t", "saac", "-x", "80", "-y", "24"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let small = tmux.wait_for("? help", 10);
    assert!(small.lines().count() <= 24, "{small}");
    assert!(small.contains("TRACKING"), "{small}");
    tmux.keys("2");
    // Each law tracks 0.7 s of the run before the next key.
    let aac = tmux.wait_for("│ AAC │", 20);
    tmux.wait_run_time(&aac, 0.7, 30);
    tmux.keys("3");
    let saac = tmux.wait_for("│ SAAC │", 20);
    tmux.wait_run_time(&saac, 0.7, 30);
    tmux.keys("+");
    // The profile's f_d is 10 N and a step is 1 N.
    tmux.wait_for("f_d 11.0→11.0 N", 10);
    tmux.keys("Space");
    // Held for 0.5 s of the run, so that the log shows the hold holding.
    let hold = tmux.wait_for("HOLD", 20);
    tmux.wait_run_time(&hold, 0.5, 30);
    tmux.keys("q");
    tmux.wait_for("Retract to the safe height and quit?", 10);
    tmux.keys("y");
    let code = wait_file(&status, 60);
    assert_eq!(code.trim(), "0", "exit status");

    let back = complete_log(&log);
    assert_events_in_order(
        &back,
        &[
            "run started",
            "command start",
            "phase contact -> tracking",
            "command controller_aac",
            "controller saac -> aac",
            "command controller_saac",
            "controller aac -> saac",
            "command fd=11",
            "command hold",
            "mode run -> hold",
            "command retract",
            "mode hold -> retract",
            "command stop",
            "run ended",
        ],
    );
    let cycles = &back.cycles;
    // The f_d step reached the loop: 11 N after the ramp.
    assert!(cycles.iter().any(|c| c.f_d_n == 11.0));
    assert_no_jump(cycles);
    assert_hold_holds(cycles);
    // It quit at rest at the safe height (or up to the stopping distance past it,
    // v²/2a = 0.02²/(2·0.5) = 0.4 mm, that the acceleration limit allows) and holds there.
    let n = cycles.len();
    let last = cycles[n - 1];
    assert_eq!(last.mode, Mode::Hold);
    assert!(
        last.x_c_m >= SAFE_X_M - 1e-9 && last.x_c_m <= SAFE_X_M + 0.0004 + 1e-9,
        "x_c = {}",
        last.x_c_m
    );
    assert_eq!(cycles[n - 2].x_c_m, last.x_c_m, "it left while still moving");
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn a_closed_terminal_stops_the_loop_and_leaves_a_complete_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    // exec: the pane's process is the console itself.
    let command = format!(
        "exec {BIN} --profile {} --log {}",
        profile().display(),
        log.display()
    );
    let tmux = Tmux::start("hup", &command, dir.path());
    tmux.wait_for("not started", 20);
    let pid = tmux.pane_pid();
    tmux.keys("s");
    tmux.wait_for("CONTACT", 40);
    // The terminal goes away: tmux hangs up its pane.
    drop(tmux);
    wait_until("the console's exit on SIGHUP", 30, || gone(pid));
    let back = complete_log(&log);
    assert_events_in_order(&back, &["command start", "command SIGHUP", "run ended"]);
    // The loop stopped holding, with no jump.
    assert_eq!(back.cycles.last().unwrap().mode, Mode::Hold);
    assert_no_jump(&back.cycles);
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn a_panic_of_the_ui_restores_the_terminal_and_finishes_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let status = dir.path().join("status");
    let stty = dir.path().join("stty");
    // The shell stays on after the console, so that its screen can be read.
    let command = format!(
        "SAAC_TEST_UI_PANIC=1 {BIN} --profile {} --log {}; s=$?; stty -a > {}; echo $s > {}; sleep 60",
        profile().display(),
        log.display(),
        stty.display(),
        status.display()
    );
    let tmux = Tmux::start("panic", &command, dir.path());
    let code = wait_file(&status, 30);
    assert_eq!(code.trim(), "1", "a failed run exits with 1");
    // Out of raw mode: canonical input and echo are back.
    let modes = std::fs::read_to_string(&stty).unwrap();
    assert!(modes.contains(" icanon") && modes.contains(" echo "), "{modes}");
    // Back on the normal screen, with the message readable on it.
    let alt = tmux.run(&["display-message", "-p", "-t", "saac", "#{alternate_on}"]);
    assert_eq!(String::from_utf8_lossy(&alt.stdout).trim(), "0");
    tmux.wait_for("error: the console panicked: SAAC_TEST_UI_PANIC is set", 5);
    let back = complete_log(&log);
    assert_events_in_order(&back, &["run started", "command stop", "run ended"]);
    assert!(back.cycles.iter().all(|c| c.x_c_m == 0.0), "nothing moved");
}
