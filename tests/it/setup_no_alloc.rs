//! Setting the cell up from the console runs on the control thread: once built, its jogs
//! and touch-offs (the command's checks, the transit, the probe, the events) allocate
//! nothing, on the simulator and on a joint cell (the CiA 402 joints in process, whose
//! jog check puts the line through the IK).

use crate::common_alloc;

use std::path::Path;

use common_alloc::allocations;
use saac_console::backend::Backend;
use saac_console::control::{ControlCore, CoreCommand};
use saac_console::cycle::Mode;
use saac_console::engine::setup_moves::SetupMoves;
use saac_console::event::EventKind;
use saac_console::profile::{self, Profile};
use saac_console::sim::Simulator;

fn load(name: &str, edits: &[(&str, &str)]) -> Profile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles").join(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (a, b) in edits {
        text = text.replace(a, b);
    }
    profile::parse(&text, &path).unwrap()
}

/// Two jogs, a touch-off and a held jog, as the loop runs them: the events that ended them.
fn moves(p: &Profile, b: &mut dyn Backend) -> (u64, Vec<EventKind>) {
    let s = &p.setup;
    let probe = s.probe(p.control.period_s, s.probe_range_m);
    let mut setup = SetupMoves::new(s.jog_limits(), probe, p.control.period_s).unwrap();
    let mut core = ControlCore::new(&p.core_params(), Mode::Idle);
    let mut ends = Vec::with_capacity(8);
    let mut fb = b.read().ok().flatten().unwrap();
    b.mode(Mode::Run, false);
    let (n, ()) = allocations(|| {
        for k in 0..6000u64 {
            let ask = match k {
                1 => setup.jog([0.0, 0.0, -0.005], &core, &*b, false).is_ok(),
                800 => setup.jog([0.01, 0.0, 0.0], &core, &*b, false).is_ok(),
                1600 => setup.touch(&core, false).is_ok(),
                5000 => setup.jog([0.0, 0.01, 0.0], &core, &*b, false).is_ok(),
                _ => true,
            };
            assert!(ask, "period {k}: refused");
            if k == 5050 {
                let _ = core.command(CoreCommand::Hold);
            }
            if let Ok(Some(f)) = b.read() {
                fb = f;
            }
            if let Some(e) = setup.step(&mut core, b, &fb) {
                ends.push(e);
            }
            let c = core.step(k as f64 * p.control.period_s, fb);
            let _ = b.write(c.x_c_m);
            let _ = b.take_faults();
        }
    });
    (n, ends)
}

fn check(what: &str, n: u64, ends: &[EventKind]) {
    assert_eq!(n, 0, "{what}: {n} allocations");
    assert!(matches!(ends[0], EventKind::Jogged { .. }), "{what}: {ends:?}");
    assert!(matches!(ends[1], EventKind::Jogged { .. }), "{what}: {ends:?}");
    assert!(matches!(ends[2], EventKind::Touched { .. }), "{what}: {ends:?}");
}

#[test]
fn jogs_and_a_touch_off_on_the_simulator_do_not_allocate() {
    let p = load("spring-plate.toml", &[]);
    let mut sim = Simulator::new(&p.sim, p.control.period_s, p.start.x_m);
    let (n, ends) = moves(&p, &mut sim);
    check("simulator", n, &ends);
}

#[test]
fn jogs_and_a_touch_off_on_the_cia402_joints_do_not_allocate() {
    let p = load(
        "aubo-i5-emulated.toml",
        &[("transport = \"socketcand\"", "transport = \"inproc\"")],
    );
    let bus = saac_console::can::emulator::spawn_inproc(&p).unwrap();
    let mut b = saac_console::cell::open_can::connect(bus, &p, true).unwrap();
    let (n, ends) = moves(&p, &mut b);
    check("CiA 402", n, &ends);
}
