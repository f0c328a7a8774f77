//! End to end, through a real terminal: an operator runs a short polishing task in the
//! console (the shipped 30 mm stroke across the leather patch) from Start to the end of
//! its lift-off, watching the task panel and the top view, then quits. The log must hold
//! the whole task in order, the path done to its end, and a smooth arm.

mod common_console;
mod common_tmux;

use std::path::Path;
use std::time::{Duration, Instant};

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
    // 30 mm at 10 mm/s plus the dwell: well within a minute.
    tmux.wait_for("done", 60);
    let t0 = Instant::now();
    let end = loop {
        let s = tmux.screen();
        if s.contains("done") && !s.contains("done: lifting off") {
            break s;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "never back up:\n{s}");
        std::thread::sleep(Duration::from_millis(100));
    };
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
            TaskState::Approach,
            TaskState::Running,
            TaskState::Dwell,
            TaskState::Lift,
            TaskState::Done
        ],
        "no pause: contact was never lost"
    );
    // The whole stroke, from (15, 10) to (45, 10) mm.
    let last = cycles[cycles.len() - 1];
    assert!((last.task_done_m - 0.030).abs() < 1e-9, "{}", last.task_done_m);
    assert!((last.lateral_x_m - 0.045).abs() < 1e-9 && (last.lateral_y_m - 0.01).abs() < 1e-12);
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
    for w in cycles.windows(2) {
        let d = (w[1].lateral_x_m - w[0].lateral_x_m).hypot(w[1].lateral_y_m - w[0].lateral_y_m);
        assert!(d <= 0.01 * T_S + 1e-12, "lateral step {d} m at t = {}", w[1].t_s);
    }
    // It ended up at the safe height, holding.
    assert_eq!(last.mode, Mode::Hold);
    assert!(last.x_c_m >= SAFE_X_M - 1e-9, "x_c = {}", last.x_c_m);
    assert_events_in_order(
        &back,
        &["run started", "command start", "command stop", "run ended"],
    );
}
