//! The shipped SAAC setting of the realistic profiles (`spring-plate`, `paper-experiment`:
//! the derivative on f_d − f̂_e and gains scheduled by phase) against the shipped AAC on the
//! same profile, seed by seed over seeds 1–5: earlier contact, earlier settling, a lower
//! steady MSE against the simulator's true force, and a sensed MSE no worse. Each run is
//! the whole engine, in-process; AAC is the same file with `controller = "aac"`.

use std::path::Path;

use saac_console::cycle::ControllerKind;
use saac_console::metrics::Metrics;
use saac_console::profile::{self, DerivativeInput};

fn figures(name: &str, controller: ControllerKind, seed: u64) -> Metrics {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("profiles/{name}.toml"));
    let (mut p, _) = profile::load(&path).unwrap();
    p.control.controller = controller;
    p.sim.seed = seed;
    saac_console::headless::simulate(&p).unwrap()
}

#[test]
fn the_shipped_saac_beats_the_shipped_aac_on_every_seed() {
    for name in ["spring-plate", "paper-experiment"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("profiles/{name}.toml"));
        let (p, _) = profile::load(&path).unwrap();
        assert_eq!(p.control.controller, ControllerKind::Saac, "{name}");
        assert_eq!(p.control.de_f_input, DerivativeInput::Estimate, "{name}");
        assert!(p.control.tracking.is_some(), "{name}");
        for seed in 1..=5 {
            let s = figures(name, ControllerKind::Saac, seed);
            let a = figures(name, ControllerKind::Aac, seed);
            let at = format!("{name} seed {seed}");
            assert!(
                s.faults.is_empty() && a.faults.is_empty(),
                "{at}: {:?} {:?}",
                s.faults,
                a.faults
            );
            let (sc, ac) = (s.t_contact_s.unwrap(), a.t_contact_s.unwrap());
            assert!(sc < ac, "{at}: contact SAAC {sc} s, AAC {ac} s");
            let (ss, as_) = (s.t_settle_s.unwrap(), a.t_settle_s.unwrap());
            assert!(ss < as_, "{at}: settle SAAC {ss} s, AAC {as_} s");
            let (st, at_) = (s.true_force.unwrap().mse_n2, a.true_force.unwrap().mse_n2);
            assert!(st < at_, "{at}: true-force MSE SAAC {st}, AAC {at_}");
            let (sm, am) = (s.mse_n2.unwrap(), a.mse_n2.unwrap());
            assert!(sm <= am, "{at}: sensed MSE SAAC {sm}, AAC {am}");
            // The sensed MSE cannot go below what the sensor adds to a perfectly held force.
            let floor = s.true_force.unwrap().sensor_mse_n2;
            assert!(
                sm > 0.8 * floor,
                "{at}: sensed MSE {sm} below the sensor's {floor}"
            );
        }
    }
}

#[test]
fn the_tracking_gains_are_in_force_over_the_window() {
    // Settled near 0.9 s, TRACKING from about 1.4 s, the ramp done by about 3 s: the whole
    // 8–20 s window runs on the tracking gains.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let (p, _) = profile::load(&path).unwrap();
    let t = p.control.tracking.unwrap();
    let mut core = saac_console::control::ControlCore::new(&p.core_params(), saac_console::cycle::Mode::Run);
    let mut sim = saac_console::sim::Simulator::new(&p.sim, p.control.period_s, p.start.x_m);
    let mut last = None;
    for n in 0..4000u64 {
        let fb = sim.measure();
        let c = core.step(n as f64 * p.control.period_s, fb);
        sim.advance(c.x_c_m);
        if c.t_s >= 8.0 {
            assert_eq!(
                (c.k_p, c.k_d_s),
                (t.k_p.unwrap(), t.k_d_s.unwrap()),
                "at {} s",
                c.t_s
            );
        }
        last = Some(c);
    }
    assert!(last.is_some());
}

#[test]
fn a_gain_edit_while_tracking_keeps_the_gains_in_force() {
    // At 6 s the tracking gains (k_p 0.5, k_d 0.4) are in force; the operator sets α. The
    // loop applies the edit to the gains in force, so k_p and k_d stay where they are
    // (no jump back to the approach's 5 and 0.2), and the schedule ends there.
    use saac_console::engine::command::parse_command;
    use saac_console::headless;
    use saac_console::run_setup::{LogChoice, Options};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let p = profile::parse(&text, &path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("edit.mcap");
    let opts = Options {
        profile_path: path,
        controller: None,
        duration_s: Some(10.0),
        pace: saac_console::pacer::Pace::Fast,
        log: LogChoice::File(log.clone()),
        script: vec![parse_command("6:alpha=1.5").unwrap()],
        window_s: None,
        task_path: None,
    };
    headless::run(&opts, p, &text).unwrap();
    let back = saac_console::log::read_log(&log, false).unwrap();
    let after: Vec<_> = back.cycles.iter().filter(|c| c.t_s > 6.0).collect();
    assert!(after.len() > 700);
    assert!(
        after.iter().all(|c| c.k_p == 0.5 && c.k_d_s == 0.4),
        "k_p, k_d moved"
    );
    assert!(
        back.events
            .iter()
            .any(|e| e.name == "command" && e.message.contains("alpha")),
        "the edit is logged"
    );
}
