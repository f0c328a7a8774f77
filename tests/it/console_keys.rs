//! The console driven by a key file, off-screen: no terminal, no tmux, so it runs
//! everywhere. The same keys as tests/it/console_tmux.rs; the log must hold the same events.
//! Also: what the console refuses before it starts.

use crate::common_console;

use std::path::Path;
use std::process::{Command, Stdio};

use common_console::*;
use saac_console::cycle::Mode;

fn console(args: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// The console on `profile`, logging to `log`, driven by the key file `keys` off-screen.
fn keyed(profile: &Path, log: &Path, keys: &Path, size: &str) -> std::process::Output {
    let (p, l, k) = (profile.as_os_str(), log.as_os_str(), keys.as_os_str());
    let args = [
        "--profile".as_ref(),
        p,
        "--log".as_ref(),
        l,
        "--keys".as_ref(),
        k,
        "--offscreen".as_ref(),
        size.as_ref(),
    ];
    Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn a_key_file_drives_the_console_off_screen() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let out = keyed(&profile(), &log, &keys("track-switch.keys"), "80x24");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The last frame, 80 columns wide, then the report.
    let frame: Vec<&str> = stdout.lines().take(24).collect();
    // Columns as drawn: the accent of k̂ takes none.
    assert!(frame.iter().all(|l| ratatui::text::Line::from(*l).width() <= 80));
    assert!(
        frame.iter().any(|l| l.contains("spring-plate │ sim │ SAAC")),
        "{stdout}"
    );
    assert!(stdout.contains("switches               saac→aac at"), "{stdout}");

    let back = complete_log(&log);
    assert_events_in_order(
        &back,
        &[
            "command start",
            "phase contact -> tracking",
            "controller saac -> aac",
            "controller aac -> saac",
            "command fd=11",
            "command hold",
            "command retract",
            "command stop",
            "run ended",
        ],
    );
    assert_no_jump(&back.cycles);
    assert_hold_holds(&back.cycles);
    assert_eq!(back.cycles.last().unwrap().mode, Mode::Hold);
}

#[test]
fn a_refused_gain_is_not_sent_and_a_good_one_is() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let script = dir.path().join("gains.keys");
    // m = 0 is refused by the form (m must be > 0); then k_p = 4 is sent. Not started:
    // the quit needs no retract.
    std::fs::write(
        &script,
        "g\ntype=0\nenter\ndown\ndown\ndown\ntype=4\nenter\nesc\nwait=0.3\nq\n",
    )
    .unwrap();
    let out = keyed(&profile(), &log, &script, "80x24");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let back = complete_log(&log);
    let msgs: Vec<&str> = back.events.iter().map(|e| e.message.as_str()).collect();
    assert!(msgs.contains(&"command kp=4"), "{msgs:?}");
    assert!(
        !msgs
            .iter()
            .any(|m| m.starts_with("command m=") || m.starts_with("refused")),
        "{msgs:?}"
    );
    // Never started: the arm stayed at its start height, 0 m.
    assert!(back.cycles.iter().all(|c| c.x_c_m == 0.0));
}

#[test]
fn sigterm_stops_the_console_with_a_complete_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let script = dir.path().join("wait.keys");
    std::fs::write(&script, "s\nuntil=contact timeout=30\nwait=60\n").unwrap();
    let child = Command::new(BIN)
        .arg("--profile")
        .arg(profile())
        .arg("--log")
        .arg(&log)
        .arg("--keys")
        .arg(&script)
        .args(["--offscreen", "80x24"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Once the flushed log shows the run under way: the start, and a period running.
    wait_until("the started run in the log", 30, || {
        live_log(&log).is_some_and(|l| {
            l.events.iter().any(|e| e.message == "command start")
                && l.cycles.iter().any(|c| c.mode == Mode::Run)
        })
    });
    // SAFETY: a plain syscall on our own child.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) }, 0);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(128 + libc::SIGTERM), "{stderr}");
    assert!(
        stderr.contains("stopped by SIGTERM; the log is complete"),
        "{stderr}"
    );
    let back = complete_log(&log);
    assert_events_in_order(&back, &["command start", "command SIGTERM", "run ended"]);
    assert_eq!(back.cycles.last().unwrap().mode, Mode::Hold);
}

#[test]
fn an_until_that_times_out_quits_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("never.keys");
    // Not started, so it never tracks.
    std::fs::write(&script, "until=tracking timeout=0.5\n").unwrap();
    let out = Command::new(BIN)
        .arg("--profile")
        .arg(profile())
        .arg("--no-log")
        .arg("--keys")
        .arg(&script)
        .args(["--offscreen", "80x24"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("until=tracking timed out after"), "{stderr}");
}

#[test]
fn what_the_console_refuses_before_it_starts() {
    let p = profile();
    let p = p.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let bad_keys = dir.path().join("bad.keys");
    std::fs::write(&bad_keys, "s\nfrobnicate\n").unwrap();
    let bad_keys = bad_keys.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        // No terminal (stdout is a pipe here) and no --offscreen.
        (&["--profile", p, "--no-log"], "the console needs a terminal"),
        (
            &["run", "--profile", p, "--pace", "fast"],
            "--pace is for headless runs",
        ),
        (
            &["run", "--profile", p, "--duration", "5"],
            "--duration is for headless runs",
        ),
        (
            &["run", "--headless", "--profile", p, "--keys", bad_keys],
            "--keys is for the console",
        ),
        (
            &["--profile", p, "--keys", bad_keys, "--offscreen", "80x24"],
            "line 2: \"frobnicate\" is not a key name",
        ),
        (
            &["--profile", p, "--keys", bad_keys, "--offscreen", "8x2"],
            "--offscreen \"8x2\"",
        ),
    ];
    for (args, want) in cases {
        let out = console(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    }
}

#[test]
fn task_keys_pause_resume_skip_and_abort_the_task() {
    use saac_console::cycle::TaskState;
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("task.mcap");
    let soft_patch = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/soft-patch.toml");
    let script = keys("task-pause-resume-abort.keys");
    let out = keyed(&soft_patch, &log, &script, "100x30");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("task: raster-soft-patch"), "{stdout}");
    assert!(stdout.contains("aborted"), "{stdout}");

    let back = complete_log(&log);
    assert_events_in_order(
        &back,
        &[
            "command start",
            "phase contact -> tracking",
            "command task_pause",
            "command task_resume",
            "command task_skip",
            "command task_abort",
            "mode run -> idle",
            "command stop",
        ],
    );
    let cycles = &back.cycles;
    let at = |name: &str| {
        let e = back
            .events
            .iter()
            .find(|e| e.message == format!("command {name}"))
            .unwrap();
        // The period the command applied at carries the event's log time.
        back.cycle_log_times_ns
            .iter()
            .position(|t| *t >= e.log_time_ns)
            .unwrap()
    };
    let (pause, resume, skip, abort) = (
        at("task_pause"),
        at("task_resume"),
        at("task_skip"),
        at("task_abort"),
    );
    // Paused by the operator: the path brakes at its acceleration limit (10 mm/s at
    // 0.05 m/s² stops in 0.2 s, 1 mm) and then stands still until the resume.
    let stop = pause + (0.25 / T_S) as usize;
    assert!(stop < resume);
    let held = &cycles[stop..resume];
    assert!(held.iter().all(|c| c.task == TaskState::Paused));
    assert!(held
        .iter()
        .all(|c| c.lateral_x_m == held[0].lateral_x_m && c.lateral_y_m == held[0].lateral_y_m));
    let braked = (cycles[stop].task_done_m - cycles[pause].task_done_m).abs();
    assert!(braked <= 0.001 + 1e-9, "braked over {braked} m");
    // It goes on from where it stood, in pass 1.
    assert!(cycles[resume..skip]
        .iter()
        .any(|c| c.task == TaskState::Running && c.pass == 1));
    // The skip: the tool is in pass 2 (or on its way there) before the abort, never back in pass 1.
    assert!(
        cycles[skip..abort].iter().any(|c| c.pass == 2),
        "the skip never reached pass 2"
    );
    // It brakes in pass 1 (0.2 s), then leaves it for good.
    let left = skip + cycles[skip..].iter().position(|c| c.pass != 1).unwrap();
    assert!(
        left - skip <= (0.25 / T_S) as usize,
        "{} periods to brake",
        left - skip
    );
    assert!(cycles[left..].iter().all(|c| c.pass != 1));
    // The abort ends the task: it lifts off along the normal (the path stands still),
    // then goes home by a transit, and ends aborted.
    assert!(cycles[abort + 1..].iter().all(|c| c.mode != Mode::Run));
    let lifting: Vec<_> = cycles[abort..]
        .iter()
        .take_while(|c| c.task == TaskState::Lift)
        .collect();
    assert!(!lifting.is_empty(), "no lift-off after the abort");
    for c in &lifting {
        assert!(
            (c.lateral_x_m - lifting[0].lateral_x_m).abs() < 1e-12
                && (c.lateral_y_m - lifting[0].lateral_y_m).abs() < 1e-12,
            "the lift-off moved sideways at period {}: ({}, {}) from ({}, {})",
            c.n,
            c.lateral_x_m,
            c.lateral_y_m,
            lifting[0].lateral_x_m,
            lifting[0].lateral_y_m
        );
    }
    let rest = &cycles[abort + lifting.len()..];
    assert!(rest
        .iter()
        .all(|c| matches!(c.task, TaskState::Return | TaskState::Aborted)));
    // Lateral set-point: never faster than the feed, through every command.
    assert_lateral_steps(cycles, 0.01);
    assert_no_jump(cycles);
}
