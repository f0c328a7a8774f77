//! A polishing task runs on the 200 Hz thread too: once built, its runner must not
//! allocate, neither in its periods (approach, path, pauses, dwell, lift) nor in the
//! operator's commands.

#[path = "common_alloc/mod.rs"]
mod common_alloc;

use common_alloc::allocations;
use saac_console::control::ControlCore;
use saac_console::cycle::{Mode, TaskState};
use saac_console::engine::task_runner::TaskCommand;
use saac_console::sim::Simulator;

#[test]
fn a_whole_task_with_every_command_does_not_allocate() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let (mut p, _) = saac_console::profile::load(&root.join("soft-patch.toml")).unwrap();
    let task = saac_console::task::load(&root.join("tasks/raster-soft-patch.toml")).unwrap();
    // Built before the run, as the engine does (this allocates).
    let mut runner = saac_console::headless::prepare_task(&mut p, &task).unwrap();
    let mut core = ControlCore::new(&p, Mode::Run);
    let mut sim = Simulator::new(&p);
    let period_s = p.control.period_s;
    let mut states = [false; 9];
    let (n, done) = allocations(|| {
        for k in 0..12_000u64 {
            // Operator commands at fixed periods, each in a state it applies to.
            let cmd = match k {
                1500 => Some(TaskCommand::Pause),
                1800 => Some(TaskCommand::Resume),
                2500 => Some(TaskCommand::Skip),
                _ => None,
            };
            if let Some(c) = cmd {
                runner.command(c, &mut core);
            }
            let out = runner.step(&mut core, period_s);
            states[out.state as usize] = true;
            sim.set_lateral(out.lateral_m);
            let fb = sim.measure();
            let c = core.step(k as f64 * period_s, fb);
            sim.advance(c.x_c_m);
        }
        runner.command(TaskCommand::Abort, &mut core)
    });
    assert_eq!(n, 0, "{n} allocations in a whole task");
    // It really went through the task: ran, paused, and reached its end before the abort.
    assert!(states[TaskState::Running as usize] && states[TaskState::Paused as usize]);
    assert!(states[TaskState::Done as usize], "the task never finished");
    // The task was over, so the abort was refused (without allocating).
    assert!(!done);
}

#[test]
fn an_abort_in_the_middle_of_a_pass_does_not_allocate() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let (mut p, _) = saac_console::profile::load(&root.join("soft-patch.toml")).unwrap();
    let task = saac_console::task::load(&root.join("tasks/raster-soft-patch.toml")).unwrap();
    let mut runner = saac_console::headless::prepare_task(&mut p, &task).unwrap();
    let mut core = ControlCore::new(&p, Mode::Run);
    let mut sim = Simulator::new(&p);
    let period_s = p.control.period_s;
    let (n, (accepted, state)) = allocations(|| {
        let mut accepted = false;
        let mut state = TaskState::None;
        for k in 0..4000u64 {
            // 10 s in: on the second line.
            if k == 2000 {
                accepted = runner.command(TaskCommand::Abort, &mut core);
            }
            let out = runner.step(&mut core, period_s);
            state = out.state;
            sim.set_lateral(out.lateral_m);
            let c = core.step(k as f64 * period_s, sim.measure());
            sim.advance(c.x_c_m);
        }
        (accepted, state)
    });
    assert_eq!(n, 0, "{n} allocations around an abort");
    assert!(accepted && state == TaskState::Aborted && core.mode() == Mode::Retract);
}
