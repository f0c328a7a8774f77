//! A lost link in the middle of a task's path, on the emulated cabinet: the cabinet drops
//! the connection while the tool presses along `line-soft-patch`. The loop holds at once,
//! never runs on, and the log says where on the path it stopped (the pass, the distance
//! along it, and the tool's x, y in the work frame), in one line.

use crate::common_arms;

use std::process::Command;

use common_arms::{Arm, Cell, Emulator, BIN};
use saac_console::cycle::{Faults, Mode, TaskState};
use saac_console::log::read_log;

#[test]
fn a_link_lost_on_the_path_holds_and_says_where() {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let cell = Cell::new(dir.path(), Arm::Arcs, "soft-patch.toml", "");
    let task = "line-soft-patch.toml";
    // Where the path runs, from a clean run (the cabinet's clock starts with the console's
    // first servoJoint, so the two clocks agree to a period).
    let clean = cell.run_emulated(task);
    let on_path: Vec<f64> = clean
        .cycles
        .iter()
        .filter(|c| c.task == TaskState::Running)
        .map(|c| c.t_s)
        .collect();
    let (first, last) = (on_path[0], on_path[on_path.len() - 1]);
    let at_s = (first + last) / 2.0;
    // The same run with the cabinet dropping the connection half-way along the path.
    let mut text = std::fs::read_to_string(&cell.profile).unwrap();
    text.push_str(&format!("\n[[arcs.fault]]\nkind = \"drop\"\nat = {at_s:.3}\n"));
    std::fs::write(&cell.profile, text).unwrap();
    let _emu = Emulator::start(&cell.profile, cell.port);
    let log = dir.path().join("lost.mcap");
    let out = Command::new(BIN)
        .args(["run", "--headless", "--pace", "fast", "--profile"])
        .arg(&cell.profile)
        .arg("--task")
        .arg(common_arms::profiles().join("tasks").join(task))
        .arg("--log")
        .arg(&log)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let back = read_log(&log, false).unwrap_or_else(|e| panic!("{e}: {stderr}"));
    let c = &back.cycles;
    let lost = c
        .iter()
        .position(|x| x.faults.contains(Faults::LINK_LOST))
        .unwrap_or_else(|| panic!("no lost link: {stderr}"));
    // On the path when it went (the period that latches it pauses the path).
    assert_eq!(c[lost - 1].task, TaskState::Running, "lost at {} s", c[lost].t_s);
    assert!(
        (c[lost].t_s - at_s).abs() < 0.1,
        "lost at {} s, dropped at {at_s} s",
        c[lost].t_s
    );
    // The hold from that period on; the command stays where it was.
    for x in &c[lost + 1..] {
        assert_ne!(x.mode, Mode::Run, "running at {} s after the lost link", x.t_s);
    }
    let held: Vec<_> = c[lost + 1..]
        .iter()
        .take_while(|x| x.mode == Mode::Hold)
        .collect();
    assert!(held.len() > 10, "{} periods held", held.len());
    assert!(
        held.iter().all(|x| x.x_c_m == held[0].x_c_m),
        "x_c moved while held"
    );
    // One line says where: the pass, the distance along the path, the tool's x, y.
    let where_: Vec<_> = back.events.iter().filter(|e| e.name == "task_held").collect();
    assert_eq!(where_.len(), 1, "{:#?}", back.events);
    let done_mm = c[lost].task_done_m * 1e3;
    assert!(done_mm > 5.0 && done_mm < 25.0, "{done_mm} mm along");
    let m = &where_[0].message;
    assert!(m.starts_with("task held on pass 1 at "), "{m}");
    assert!(m.contains(&format!("{done_mm:.1} mm along the path")), "{m}");
    assert!(m.contains("x ") && m.contains("y "), "{m}");
}
