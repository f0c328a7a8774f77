//! End to end, through a real terminal: an operator runs a short polishing task in the
//! console (the shipped 30 mm stroke across the leather patch) from Start to the end of
//! its lift-off, watching the task panel and the top view, then quits. The log must hold
//! the whole task in order, the path done to its end, and a smooth arm.

use crate::common_console;
use crate::common_tmux;

use std::path::Path;

use common_console::*;
use common_tmux::*;
use saac_console::cycle::{Mode, TaskState};

fn shipped(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(rel)
        .display()
        .to_string()
}

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn a_short_task_runs_to_completion_in_the_console() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("task.mcap");
    let status = dir.path().join("status");
    let command = format!(
        "{BIN} --profile {} --task {} --log {}; echo $? > {}",
        shipped("profiles/soft-patch.toml"),
        shipped("profiles/tasks/line-soft-patch.toml"),
        log.display(),
        status.display()
    );
    let tmux = Tmux::start("task", &command, dir.path());
    let first = tmux.wait_for("ready: s starts", 20);
    assert!(first.contains("task: line-soft-patch"), "{first}");
    assert!(first.contains("path (top view)"), "{first}");
    tmux.keys("s");
    // The path moves only once the force is tracked.
    let running = tmux.wait_for("running", 40);
    assert!(running.contains("TRACKING"), "{running}");
    assert!(running.contains("pass 1/1"), "{running}");
    assert!(running.contains('◆'), "the tool is on the map:\n{running}");
    // 30 mm at 10 mm/s plus the dwell, the lift-off and the way home: well within a
    // minute. The panel says "done" once the tool is home.
    tmux.wait_for("going home", 60);
    let end = tmux.wait_for("done", 30);
    assert!(end.contains("100 %"), "{end}");
    assert!(end.contains("30/30 mm"), "{end}");
    tmux.keys("q");
    let code = wait_file(&status, 30);
    assert_eq!(code.trim(), "0", "exit status");

    let back = complete_log(&log);
    let cycles = &back.cycles;
    // The task's states come in order, each at least once.
    let mut order = vec![];
    for c in cycles {
        if order.last() != Some(&c.task) {
            order.push(c.task);
        }
    }
    assert_eq!(
        order,
        [
            TaskState::Transit,
            TaskState::Approach,
            TaskState::Running,
            TaskState::Dwell,
            TaskState::Lift,
            TaskState::Return,
            TaskState::Done
        ],
        "no pause: contact was never lost"
    );
    // The whole stroke, from (15, 10) to (45, 10) mm, and home to (0, 0) after it.
    let last = cycles[cycles.len() - 1];
    assert!((last.task_done_m - 0.030).abs() < 1e-9, "{}", last.task_done_m);
    let ended = cycles.iter().rfind(|c| c.task == TaskState::Lift).unwrap();
    assert!((ended.lateral_x_m - 0.045).abs() < 1e-9 && (ended.lateral_y_m - 0.01).abs() < 1e-12);
    assert!(last.lateral_x_m.abs() < 1e-9 && last.lateral_y_m.abs() < 1e-9);
    // The schedule: 8 N on the approach and at the start of the path, then linear in the
    // distance done to 10 N at 10 mm, 10 N from there on.
    for c in cycles.iter().filter(|c| c.task == TaskState::Running) {
        let want = 8.0 + 2.0 * (c.task_done_m / 0.01).min(1.0);
        assert!(
            (c.f_d_n - want).abs() < 1e-6,
            "f_d {} at {} m",
            c.f_d_n,
            c.task_done_m
        );
    }
    assert_no_jump(cycles);
    // Lateral set-point: never faster than the feed (plus rounding).
    assert_lateral_steps(cycles, 0.01);
    // It ended up home at the start height, and the quit held it there.
    assert_eq!(last.mode, Mode::Hold);
    assert!(last.x_c_m.abs() < 1e-9, "x_c = {}", last.x_c_m);
    let top = cycles.iter().map(|c| c.x_c_m).fold(f64::MIN, f64::max);
    assert!(
        top >= SAFE_X_M - 1e-9,
        "it went home at the safe height: top {top}"
    );
    assert_events_in_order(
        &back,
        &["run started", "command start", "command stop", "run ended"],
    );
}
