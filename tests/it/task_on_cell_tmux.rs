//! End to end, through a real terminal, on an emulated cell: `saac emulate` plays the AUBO
//! cabinet (ARCS) and an RDT sensor over the soft patch, the console runs the shipped
//! `line-soft-patch` task on them in tmux, and the operator's `s` takes it through the
//! transit, the approach, the pass, the lift-off and the way home to done. The log holds
//! it all, with the measured joints and the tool tip of every period.

use crate::common_arms;
use crate::common_console;
use crate::common_tmux;

use common_arms::{Arm, Cell, Emulator};
use common_console::{assert_events_in_order, assert_no_jump, complete_log};
use common_tmux::{wait_file, Tmux};
use saac_console::cycle::TaskState;

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn line_soft_patch_runs_on_the_emulated_cabinet_and_rdt_sensor_from_s_to_done() {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let cell = Cell::new(dir.path(), Arm::ArcsRdt, "soft-patch.toml", "");
    let _emu = Emulator::start(&cell.profile, cell.port);
    let log = dir.path().join("task.mcap");
    let status = dir.path().join("status");
    let task = common_arms::profiles().join("tasks/line-soft-patch.toml");
    let command = format!(
        "{} --profile {} --task {} --log {}; echo $? > {}",
        common_arms::BIN,
        cell.profile.display(),
        task.display(),
        log.display(),
        status.display()
    );
    let tmux = Tmux::start("task-cell", &command, dir.path());
    let first = tmux.wait_for("connected: s starts", 20);
    assert!(first.contains("task: line-soft-patch"), "{first}");
    assert!(first.contains("arcs+netft"), "{first}");
    tmux.keys("s");
    tmux.wait_for("transit to the path", 20);
    let running = tmux.wait_for("running", 60);
    assert!(running.contains("TRACKING"), "{running}");
    assert!(running.contains("pass 1/1"), "{running}");
    tmux.wait_for("going home", 90);
    let end = tmux.wait_for("done", 60);
    assert!(end.contains("100 %"), "{end}");
    assert!(end.contains("30/30 mm"), "{end}");
    tmux.quit(&status);
    let code = wait_file(&status, 60);
    assert_eq!(code.trim(), "0", "exit status");

    let back = complete_log(&log);
    let cycles = &back.cycles;
    // The task's states in order (a pause on the soft patch may come between).
    let mut order = vec![];
    for c in cycles {
        if order.last() != Some(&c.task) {
            order.push(c.task);
        }
    }
    let want = [
        TaskState::Transit,
        TaskState::Approach,
        TaskState::Running,
        TaskState::Lift,
        TaskState::Return,
        TaskState::Done,
    ];
    let mut rest = order.iter();
    for w in want {
        assert!(
            rest.any(|s| *s == w),
            "{w:?} missing or out of order in {order:?}"
        );
    }
    // Every period of the force loop on the arm carries the measured joints and the tip.
    let pressed: Vec<_> = cycles.iter().filter(|c| c.task == TaskState::Running).collect();
    assert!(pressed.len() > 100, "{} periods on the path", pressed.len());
    for c in &pressed {
        let q = [c.q1_rad, c.q2_rad, c.q3_rad, c.q4_rad, c.q5_rad, c.q6_rad];
        let tip = [c.tip_x_m, c.tip_y_m, c.tip_z_m, c.tilt_rad];
        assert!(
            q.iter().chain(&tip).all(|v| v.is_finite()),
            "period {}: {q:?} {tip:?}",
            c.n
        );
    }
    assert_no_jump(cycles);
    assert_events_in_order(&back, &["run started", "command start", "run ended"]);
}
