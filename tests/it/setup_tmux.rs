//! Setting the cell up in the console, through a real terminal, on the emulated cabinet
//! holding a part the console is not given (`saac emulate --part-pose`): `j` opens the
//! jog panel, the arrows and PgDn jog the tool, `t` touches off three points, `w` saves
//! the part's frame; then a second console on a profile naming that frame runs a task on
//! it from `s` to done. The screen shows each step, and the logs hold each event.

use crate::common_arms;
use crate::common_console;
use crate::common_tmux;

use common_arms::{Arm, Cell, Emulator};
use common_console::{assert_events_in_order, complete_log};
use common_tmux::{wait_file, Tmux};

/// The true part: level, its surface 13 mm below the start (the profile's plate: 10 mm).
const SURFACE_Z_M: f64 = 0.337;

fn quit(tmux: &Tmux, status: &std::path::Path) {
    tmux.quit(status);
    let code = wait_file(status, 60);
    assert_eq!(code.trim(), "0", "exit status");
}

/// Events beginning with each of `want`, in this order.
fn events_start_in_order(log: &saac_console::log::LogContents, want: &[&str]) {
    let got: Vec<&str> = log.events.iter().map(|e| e.message.as_str()).collect();
    let mut at = 0;
    for w in want {
        match got[at..].iter().position(|g| g.starts_with(w)) {
            Some(i) => at += i + 1,
            None => panic!("{w:?} missing (or out of order) in {got:#?}"),
        }
    }
}

/// One jog step with `key`, and the screen once it has ended there (on the note line,
/// after the status: the event list keeps the earlier ones).
fn jog(tmux: &Tmux, key: &str, to: &str) {
    tmux.keys(key);
    tmux.wait_for(&format!("faults none │ jogged to ({to}"), 20);
}

fn touch(tmux: &Tmux, n: usize) -> String {
    tmux.keys("t");
    tmux.wait_for(&format!("teach point {n}"), 60)
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn jog_touch_off_three_points_save_the_frame_and_run_a_task_on_it() {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let cell = Cell::new(dir.path(), Arm::Arcs, "", "");
    let pose = format!("-0.40,-0.12,{SURFACE_Z_M},0,0,0");
    let log = dir.path().join("setup.mcap");
    let status = dir.path().join("status");
    {
        let _emu = Emulator::start_with(&cell.profile, cell.port, &["--part-pose", &pose]);
        let command = format!(
            "{} --profile {} --log {}; echo $? > {}",
            common_arms::BIN,
            cell.profile.display(),
            log.display(),
            status.display()
        );
        let tmux = Tmux::start("setup", &command, dir.path());
        tmux.wait_for("connected: s starts", 20);
        tmux.keys("j");
        let panel = tmux.wait_for("JOG  step 1 mm", 10);
        assert!(panel.contains("teach points: 0"), "{panel}");
        // 10 mm steps: down to 3 mm above the part, touch off; over +x, touch off; over +y.
        tmux.keys("Tab");
        tmux.keys("Tab");
        tmux.wait_for("JOG  step 10 mm", 10);
        jog(&tmux, "PageDown", "0.00, 0.00, -10.00");
        let first = touch(&tmux, 1);
        assert!(first.contains("touched off at (0.00, 0.00) mm"), "{first}");
        for k in 1..=4 {
            jog(&tmux, "Right", &format!("{}.00, 0.00", 10 * k));
        }
        touch(&tmux, 2);
        for k in (0..4).rev() {
            jog(&tmux, "Left", &format!("{}.00, 0.00", 10 * k));
        }
        for k in 1..=4 {
            jog(&tmux, "Up", &format!("0.00, {}.00", 10 * k));
        }
        let third = touch(&tmux, 3);
        assert!(third.contains("teach points: 3"), "{third}");
        tmux.keys("w");
        tmux.wait_for("frame saved to", 10);
        tmux.keys("Escape");
        quit(&tmux, &status);
    }
    let frame_file = dir.path().join("frames").join("aubo-i5-arcs-emulated.toml");
    let text = std::fs::read_to_string(&frame_file).unwrap();
    let frame: toml::Table = text.parse().unwrap();
    let origin: Vec<f64> = frame["origin_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_float().unwrap())
        .collect();
    assert!((origin[2] - SURFACE_Z_M).abs() < 0.3e-3, "{origin:?}");
    assert!(
        (origin[0] + 0.40).abs() < 0.3e-3 && (origin[1] + 0.12).abs() < 0.3e-3,
        "{origin:?}"
    );
    let back = complete_log(&log);
    events_start_in_order(
        &back,
        &[
            "run started",
            "command jog=0.01",
            "jogged to (0.00, 0.00, -10.00) mm",
            "command touch_off",
            "touched off at (0.00, 0.00) mm",
            "jogged to (40.00, 0.00, ",
            "touched off at (40.00, 0.00) mm",
            "jogged to (0.00, 40.00, ",
            "touched off at (0.00, 40.00) mm",
            "run ended",
        ],
    );

    // A task on the taught frame: its origin 10 mm up, where the profile has x = 0.
    let text = std::fs::read_to_string(&cell.profile).unwrap()
        + &format!(
            "\n[arm]\nwork_frame = {:?}\nwork_frame_offset_m = 0.01\n",
            frame_file.to_str().unwrap()
        );
    let on_frame = dir.path().join("on-frame.toml");
    std::fs::write(&on_frame, text).unwrap();
    let _emu = Emulator::start_with(&on_frame, cell.port, &["--part-pose", &pose]);
    let log2 = dir.path().join("task.mcap");
    let status2 = dir.path().join("status2");
    let task = common_arms::profiles().join("tasks/line-tilted.toml");
    let command = format!(
        "{} --profile {} --task {} --log {}; echo $? > {}",
        common_arms::BIN,
        on_frame.display(),
        task.display(),
        log2.display(),
        status2.display()
    );
    let tmux = Tmux::start("setup-task", &command, dir.path());
    tmux.wait_for("connected: s starts", 20);
    tmux.keys("s");
    tmux.wait_for("running", 60);
    tmux.wait_for("done", 120);
    quit(&tmux, &status2);
    let back = complete_log(&log2);
    assert_events_in_order(&back, &["run started", "command start", "run ended"]);
}
