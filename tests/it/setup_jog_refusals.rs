//! A jog the cell cannot make is refused before it moves, with its reason: outside the
//! workspace box, out of the arm's reach (through the one joint cell's IK), while the
//! force loop runs, or while another move is under way. Nothing moved.

use std::path::Path;

use saac_console::backend::Backend;
use saac_console::control::{ControlCore, CoreCommand, Refused};
use saac_console::cycle::Mode;
use saac_console::engine::setup_moves::SetupMoves;
use saac_console::profile::{self, Profile};

fn load() -> Profile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"");
    profile::parse(&text, &path).unwrap()
}

fn setup(p: &Profile) -> SetupMoves {
    let s = &p.setup;
    let probe = s.probe(p.control.period_s, s.probe_range_m);
    SetupMoves::new(s.jog_limits(), probe, p.control.period_s).unwrap()
}

#[test]
fn jogs_the_cell_cannot_make_are_refused_with_their_reason() {
    let p = load();
    let bus = saac_console::can::emulator::spawn_inproc(&p).unwrap();
    let mut b = saac_console::cell::open_can::connect(bus, &p, true).unwrap();
    let _ = b.read();
    let mut s = setup(&p);
    let mut core = ControlCore::new(&p.core_params(), Mode::Idle);
    let x0 = core.x_c_m();
    // The box of the cell's base: [-0.05, 0.1] m on the height.
    let e = s.jog([0.0, 0.0, 0.2], &core, &b, false).unwrap_err();
    assert_eq!(e, Refused::Invalid("outside the workspace box (limits.box_m)"));
    // 2 m sideways: beyond the AUBO-i5's reach (it stretches out to a singularity first,
    // or runs out of reach, or a joint out of its range: each named).
    let e = s.jog([2.0, 0.0, 0.0], &core, &b, false).unwrap_err();
    let why = [
        "the jog leaves the arm's reach",
        "the jog passes too near a singularity (arm.min_singular_value)",
        "the jog takes a joint past its range",
    ];
    assert!(why.iter().any(|w| e == Refused::Invalid(w)), "{e}");
    eprintln!("2 m sideways: {e}");
    let e = s.jog([f64::NAN, 0.0, 0.0], &core, &b, false).unwrap_err();
    assert_eq!(e, Refused::Invalid("a jog step that is not finite"));
    // A task moving, then the loop running: only while idle.
    let e = s.jog([0.001, 0.0, 0.0], &core, &b, true).unwrap_err();
    assert_eq!(e, Refused::Invalid("only while the force loop is idle"));
    core.command(CoreCommand::Start).unwrap();
    let e = s.touch(&core, false).unwrap_err();
    assert_eq!(e, Refused::Invalid("only while the force loop is idle"));
    assert!(!s.is_moving() && core.x_c_m() == x0, "nothing moved");
    // One jog at a time.
    let mut core = ControlCore::new(&p.core_params(), Mode::Idle);
    s.jog([0.005, 0.0, 0.0], &core, &b, false).unwrap();
    let e = s.jog([0.005, 0.0, 0.0], &core, &b, false).unwrap_err();
    assert_eq!(
        e,
        Refused::Invalid("a jog or a touch-off is moving: wait, or hold")
    );
    let _ = core.command(CoreCommand::Hold);
    let _ = b.take_faults();
}
