//! The paper's case S1 (Liu & Li 2023, Table I) through the full CAN path — IK to joint
//! targets, RPDOs, socketcand over TCP loopback to the cell emulator, whose joints drive
//! the simulator, TPDOs back, FK and wrench compensation — against the same profile on the
//! simulator in process: the same phases, and metrics within 5 %.
//!
//! The S1 sensor noise is 1e-4 N, so the mapping here is finer than the shipped one
//! (1e-5 N and 1e-8 rad per count): the shipped 1e-4 N count would add its own
//! quantisation noise, q²/12 = 8e-10 N², to an MSE of 4e-9 N². Both runs print their figures.

use std::net::TcpListener;
use std::path::Path;

use saac_console::can::emulator;
use saac_console::cycle::ControllerKind;
use saac_console::pacer::Pace;
use saac_console::profile;

use crate::common_path;
use common_path::{print_figures, run_s1, s1_text, same_figures, same_phases, within, Run, S1};

fn can_table(port: u16, fine: bool, cia402: bool) -> String {
    let scaling = if fine {
        "position_rad_per_count = 1e-8\nforce_n_per_count = 1e-5\ntorque_nm_per_count = 1e-6\n"
    } else {
        ""
    };
    let protocol = if cia402 {
        "protocol = \"cia402\"\n"
    } else {
        "protocol = \"saac\"\n"
    };
    format!(
        "\n[cell]\narm = \"can\"\nsensor = \"can\"\n\n[arm]\nwork_origin_m = [-0.40, -0.12, 0.60]\n\n[can]\n\
         transport = \"socketcand\"\naddress = \"127.0.0.1:{port}\"\nemulated = true\nlog_frames = true\n{protocol}{scaling}"
    )
}

/// The S1 run on the emulator, `fine` or shipped scaling, next to the simulator's.
fn compare(controller: ControllerKind, fine: bool, cia402: bool) -> (Run, Run) {
    let dir = tempfile::tempdir().unwrap();
    let base = s1_text();
    let sim = run_s1(&base, controller, (dir.path(), "sim"), Pace::Fast, vec![]);

    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let text = base + &can_table(port, fine, cia402);
    let p = profile::parse(&text, Path::new(S1)).unwrap();
    let server = std::thread::spawn(move || emulator::run_server(&listener, &p, true, &|| false));
    let can = run_s1(&text, controller, (dir.path(), "can"), Pace::Fast, vec![]);
    let snapshot = server.join().unwrap().unwrap().unwrap();
    // CiA 402: one more at the end, which makes the drives' disable take effect.
    assert_eq!(snapshot.syncs, 4000 + u64::from(cia402), "one SYNC per period");

    let what = format!(
        "S1 {controller} ({} scaling, {})",
        if fine { "fine" } else { "shipped" },
        if cia402 { "CiA 402" } else { "saac mapping" }
    );
    print_figures(&what, "CAN", &sim.metrics, &can.metrics);
    (sim, can)
}

fn assert_same_run(sim: &Run, can: &Run) {
    assert_same_figures(sim, can, 0);
    // Every period's frames are in the log: one SYNC and six RPDOs out, nine TPDOs in.
    let tx = can.log.can_frames.iter().filter(|f| !f.rx).count();
    let tpdo = can
        .log
        .can_frames
        .iter()
        .filter(|f| f.rx && ((0x181..=0x186).contains(&f.id) || [0x190, 0x290, 0x390].contains(&f.id)))
        .count();
    assert_eq!(tx, 1 + 4000 * 7, "NMT start and 4000 × (SYNC + 6 RPDOs)");
    assert_eq!(tpdo, 4000 * 9, "nine TPDOs a period");
}

/// CiA 402: the drives are enabled at the start (shutdown, switch on, enable operation:
/// three SYNCs), so phases may start up to three periods later; the figures within 5 %.
fn assert_same_run_402(sim: &Run, can: &Run) {
    assert_same_figures(sim, can, 3);
    let count = |rx: bool, ids: &[u16]| {
        can.log
            .can_frames
            .iter()
            .filter(|f| f.rx == rx && ids.contains(&f.id))
            .count()
    };
    // SYNC without data, every period; RPDO1 {controlword, target} of six drives; TPDO1
    // {statusword, position} of six and the sensor's three.
    let syncs = can
        .log
        .can_frames
        .iter()
        .filter(|f| !f.rx && f.id == 0x080)
        .collect::<Vec<_>>();
    assert_eq!(syncs.len(), 4000);
    assert!(
        syncs.iter().all(|f| f.data.is_empty()),
        "SYNC without the counter"
    );
    assert_eq!(
        count(false, &[0x201, 0x202, 0x203, 0x204, 0x205, 0x206]),
        4000 * 6
    );
    assert_eq!(count(true, &[0x181, 0x182, 0x183, 0x184, 0x185, 0x186]), 4000 * 6);
    assert_eq!(count(true, &[0x190, 0x290, 0x390]), 4000 * 3);
}

fn assert_same_figures(sim: &Run, can: &Run, lag_periods: u64) {
    // Only the simulator in process knows the true force; the emulator's is its own.
    assert!(sim.log.cycles.iter().all(|c| c.true_f_n.is_finite()));
    assert!(can.log.cycles.iter().all(|c| c.true_f_n.is_nan()));
    let (s, c) = (&sim.metrics, &can.metrics);
    assert!(c.faults.is_empty(), "CAN run faults: {:?}", c.faults);
    assert_eq!(c.cycles, s.cycles);
    // The same phases, each starting in the same period (CiA 402: up to lag later).
    same_phases("CAN", sim, can, lag_periods, true);
    same_figures("CAN", s, c, 0.05);
}

#[test]
fn s1_saac_through_the_can_path_matches_the_simulator() {
    let (sim, can) = compare(ControllerKind::Saac, true, false);
    assert_same_run(&sim, &can);
}

#[test]
fn s1_saac_through_cia402_drives_matches_the_simulator() {
    let (sim, can) = compare(ControllerKind::Saac, true, true);
    assert_same_run_402(&sim, &can);
}

#[test]
fn s1_aac_through_the_can_path_matches_the_simulator() {
    let (sim, can) = compare(ControllerKind::Aac, true, false);
    assert_same_run(&sim, &can);
}

/// With the shipped scaling the phases and times still match; the MSE carries the 1e-4 N
/// quantisation (printed, not asserted).
#[test]
fn s1_saac_with_the_shipped_scaling_keeps_the_phases() {
    let (sim, can) = compare(ControllerKind::Saac, false, false);
    let (s, c) = (&sim.metrics, &can.metrics);
    assert!(c.faults.is_empty(), "{:?}", c.faults);
    let w =
        |name, got: Option<f64>, want: Option<f64>| within("CAN", name, got.unwrap(), want.unwrap(), 0.05);
    w("t_contact_s", c.t_contact_s, s.t_contact_s);
    w("t_settle_s", c.t_settle_s, s.t_settle_s);
}
