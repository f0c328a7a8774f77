//! The paper's case S1 through the whole ARCS path: the console's ARCS client (JSON-RPC
//! over TCP on loopback, servo mode, one servoJoint a period, the newest state) against
//! `saac emulate`'s cabinet, whose time runs by servoJoint, next to the same profile on
//! the in-process simulator. The phases must change in the same periods and every figure
//! must be within 5 %; the emulator must have taken one servoJoint a period.

use std::net::TcpListener;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use saac_console::arcs::emulator::server::{CellSetup, Emulator};
use saac_console::cycle::{ControllerKind, Phase};
use saac_console::pacer::Pace;
use saac_console::profile;

use crate::common_path;
use common_path::{print_figures, run_s1, s1_text, same_figures, same_phases, Run, S1};

/// The S1 cell behind an emulated cabinet on `port`; the work origin is raised so that
/// the start pose (x = 0, 0.2 m above the plate of S1) is inside the arm's reach.
fn arcs_tables(port: u16) -> String {
    arcs_tables_on(port, "tcp")
}

fn arcs_tables_on(port: u16, transport: &str) -> String {
    format!(
        "\n[cell]\narm = \"arcs\"\nsensor = \"arcs\"\n\n[arm]\nwork_origin_m = [-0.40, -0.12, 0.60]\n\n\
         [arcs]\ntransport = \"{transport}\"\naddress = \"127.0.0.1:{port}\"\nemulated = true\n"
    )
}

/// S1 through an emulated cabinet on `transport`, and its servoJoints.
fn through_the_cabinet(controller: ControllerKind, pace: Pace, transport: &str, dir: &Path) -> (Run, u64) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let text = s1_text() + &arcs_tables_on(port, transport);
    let p = profile::parse(&text, Path::new(S1)).unwrap();
    let cell = CellSetup::new(&p, p.arcs.as_ref().unwrap(), &p.arm);
    let emu = Emulator::start(listener, cell, true, Arc::new(AtomicBool::new(false))).unwrap();
    let arcs = run_s1(&text, controller, (dir, transport), pace, vec![]);
    let end = emu.wait().unwrap().expect("the console was served");
    (arcs, end.servo_periods)
}

fn compare(controller: ControllerKind, pace: Pace) -> (Run, Run, u64) {
    let dir = tempfile::tempdir().unwrap();
    // The simulator of a profile with a cabinet has the cabinet's servoJoint law in front
    // of its servo (the [arcs] table's lookahead and gain), as the emulated cabinet has
    // in front of each joint's.
    let twin = s1_text() + "\n[arcs]\nemulated = true\n";
    let sim = run_s1(&twin, controller, (dir.path(), "sim"), Pace::Fast, vec![]);
    let (arcs, servo_periods) = through_the_cabinet(controller, pace, "tcp", dir.path());
    print_figures(
        &format!("S1 {controller} at {pace:?} pace ({servo_periods} servoJoints)"),
        "ARCS",
        &sim.metrics,
        &arcs.metrics,
    );
    (sim, arcs, servo_periods)
}

fn assert_same_run(sim: &Run, arcs: &Run) {
    let (s, c) = (&sim.metrics, &arcs.metrics);
    assert!(c.faults.is_empty(), "ARCS run faults: {:?}", c.faults);
    assert_eq!(c.cycles, s.cycles);
    same_phases("ARCS", sim, arcs, 1, false);
    same_figures("ARCS", s, c, 0.05);
    let msgs: Vec<_> = arcs.log.events.iter().map(|e| e.message.as_str()).collect();
    assert!(msgs.contains(&"link servo on"), "{msgs:#?}");
}

#[test]
fn s1_saac_through_the_arcs_path_matches_the_simulator() {
    let (sim, arcs, servo) = compare(ControllerKind::Saac, Pace::Fast);
    assert_same_run(&sim, &arcs);
    // One a period; the last period's target may still be on its way when the run
    // closes the connection.
    assert!(
        (3999..=4000).contains(&servo),
        "{servo} servoJoints for 4000 periods"
    );
}

#[test]
fn s1_aac_through_the_arcs_path_matches_the_simulator() {
    let (sim, arcs, servo) = compare(ControllerKind::Aac, Pace::Fast);
    assert_same_run(&sim, &arcs);
    // One a period; the last period's target may still be on its way when the run
    // closes the connection.
    assert!(
        (3999..=4000).contains(&servo),
        "{servo} servoJoints for 4000 periods"
    );
}

/// The same S1 over AUBO's WebSocket transport: the same phases in the same periods, and
/// every figure within 1 % of the TCP transport's.
#[test]
fn s1_over_the_websocket_matches_the_tcp_transport() {
    let dir = tempfile::tempdir().unwrap();
    let (tcp, _) = through_the_cabinet(ControllerKind::Saac, Pace::Fast, "tcp", dir.path());
    let (ws, servo) = through_the_cabinet(ControllerKind::Saac, Pace::Fast, "websocket", dir.path());
    print_figures("S1 saac, TCP / WebSocket", "WebSocket", &tcp.metrics, &ws.metrics);
    assert!(ws.metrics.faults.is_empty(), "{:?}", ws.metrics.faults);
    assert_eq!(ws.metrics.cycles, tcp.metrics.cycles);
    same_phases("WebSocket", &tcp, &ws, 0, false);
    same_figures("WebSocket", &tcp.metrics, &ws.metrics, 0.01);
    assert!(
        (3999..=4000).contains(&servo),
        "{servo} servoJoints for 4000 periods"
    );
    let msgs: Vec<_> = ws.log.events.iter().map(|e| e.message.as_str()).collect();
    assert!(msgs.contains(&"link servo on"), "{msgs:#?}");
}

/// The cabinet refuses a servoJoint (−13, as after a protective stop) at 3 s: the loop
/// holds on `device_error` and the client turns servo mode off. Once the operator clears
/// the fault and starts again, servo mode goes back on and the run tracks to its end.
#[test]
fn a_cleared_device_error_puts_servo_mode_back_on() {
    use saac_console::engine::command::parse_command;
    let dir = tempfile::tempdir().unwrap();
    let base = s1_text();
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let text =
        base + &arcs_tables(port) + "\n[[arcs.fault]]\nkind = \"not_servo\"\nat = 3.0\nduration = 0.005\n";
    let p = profile::parse(&text, Path::new(S1)).unwrap();
    let cell = CellSetup::new(&p, p.arcs.as_ref().unwrap(), &p.arm);
    let emu = Emulator::start(listener, cell, true, Arc::new(AtomicBool::new(false))).unwrap();
    let script = vec![
        parse_command("5:clear").unwrap(),
        parse_command("5.5:start").unwrap(),
    ];
    let r = run_s1(
        &text,
        ControllerKind::Saac,
        (dir.path(), "rearm"),
        Pace::Fast,
        script,
    );
    let end = emu.wait().unwrap().expect("the console was served");
    let msgs: Vec<_> = r.log.events.iter().map(|e| e.message.as_str()).collect();
    let pos = |m: &str| {
        msgs.iter()
            .position(|x| x.starts_with(m))
            .unwrap_or_else(|| panic!("{m:?} not in {msgs:#?}"))
    };
    assert!(pos("fault device_error") < pos("faults cleared"), "{msgs:#?}");
    assert!(end.refused >= 1, "the cabinet refused no servoJoint");
    // The emulator's time runs by accepted servoJoints: off from the fault (3 s) to the
    // restart (5.5 s) and on again after it, about 4000 − 500 of 4000 periods.
    assert!(
        (3300..=3700).contains(&end.servo_periods),
        "{} servoJoints advanced the cabinet",
        end.servo_periods
    );
    // Held from the fault to the restart, then tracking again to the end, fault-free.
    let c = &r.log.cycles;
    let at = |t: f64| &c[(t / 0.005) as usize];
    assert!(at(4.0).mode != saac_console::cycle::Mode::Run);
    let last = c.last().unwrap();
    assert!(last.faults.is_empty(), "{:?}", last.faults);
    assert_eq!(last.phase, Phase::Tracking);
    assert!((last.f_e_n - last.f_d_n).abs() < 0.05 * last.f_d_n);
}
