//! A polishing task runs on the 200 Hz thread too: once built, its runner must not
//! allocate, neither in its periods (transit, approach, path, pauses, dwell, lift, the way
//! home, whose transit is planned there) nor in the operator's commands.

use crate::common_alloc;

use common_alloc::allocations;
use saac_console::control::ControlCore;
use saac_console::cycle::{Mode, TaskState};
use saac_console::engine::task_runner::{TaskCommand, TaskOutput, TaskRunner};
use saac_console::sim::Simulator;

/// The raster task on the soft-patch simulator, closed loop, as the engine runs it.
struct Cell {
    runner: TaskRunner,
    core: ControlCore,
    sim: Simulator,
    period_s: f64,
}

impl Cell {
    /// Built before the run, as the engine does (this allocates).
    fn new() -> Cell {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
        let (mut p, _) = saac_console::profile::load(&root.join("soft-patch.toml")).unwrap();
        let task = saac_console::task::load(&root.join("tasks/raster-soft-patch.toml")).unwrap();
        let runner = saac_console::run_setup::prepare_task(&mut p, &task).unwrap();
        Cell {
            runner,
            core: ControlCore::new(&p.core_params(), Mode::Run),
            sim: Simulator::new(&p.sim, p.control.period_s, p.start.x_m),
            period_s: p.control.period_s,
        }
    }

    fn command(&mut self, c: TaskCommand) -> bool {
        self.runner.command(c, &mut self.core)
    }

    /// Period `k`: the task, then the force loop on the simulator.
    fn period(&mut self, k: u64) -> TaskOutput {
        let out = self.runner.step(&mut self.core, self.period_s);
        self.sim.set_lateral(out.lateral_m);
        let c = self.core.step(k as f64 * self.period_s, self.sim.measure());
        self.sim.advance(c.x_c_m);
        out
    }
}

#[test]
fn a_whole_task_with_every_command_does_not_allocate() {
    let mut cell = Cell::new();
    let mut states = [false; 11];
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
                cell.command(c);
            }
            states[cell.period(k).state as usize] = true;
        }
        cell.command(TaskCommand::Abort)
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
    let mut cell = Cell::new();
    let (n, (accepted, state)) = allocations(|| {
        let mut accepted = false;
        let mut state = TaskState::None;
        for k in 0..4000u64 {
            // 10 s in: on the second line.
            if k == 2000 {
                accepted = cell.command(TaskCommand::Abort);
            }
            state = cell.period(k).state;
        }
        (accepted, state)
    });
    assert_eq!(n, 0, "{n} allocations around an abort");
    // Lifted off, then home by a transit planned on the way: the loop idles there.
    assert!(accepted && state == TaskState::Aborted && cell.core.mode() == Mode::Idle);
}
