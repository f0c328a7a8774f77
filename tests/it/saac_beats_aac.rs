//! The paper's claim, on every shipped profile whose sensor is noisy: SAAC tracks the true
//! contact force closer than AAC (true MSE over the window), on every seed 1–5. The profiles
//! of a cabinet run their simulator through servoJoint's law, as the cabinet does.

use std::path::Path;

use saac_console::cycle::ControllerKind;
use saac_console::headless;
use saac_console::profile;

fn true_mse_n2(p: &profile::Profile) -> f64 {
    let m = headless::simulate(p).unwrap_or_else(|e| panic!("{}: {e}", p.name));
    assert!(
        m.faults.is_empty(),
        "{} {}: {:?}",
        p.name,
        p.control.controller,
        m.faults
    );
    m.true_force.expect("a simulator's run has the true force").mse_n2
}

#[test]
fn saac_beats_aac_on_every_noisy_shipped_profile_and_seed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    entries.sort();
    let mut noisy = 0;
    let mut worse: Vec<String> = vec![];
    for path in entries {
        let (mut p, _) = profile::load(&path).unwrap();
        if p.sim.sensor.noise_n <= 0.0 {
            continue;
        }
        noisy += 1;
        for seed in 1..=5 {
            p.sim.seed = seed;
            p.control.controller = ControllerKind::Aac;
            let aac = true_mse_n2(&p);
            p.control.controller = ControllerKind::Saac;
            let saac = true_mse_n2(&p);
            eprintln!("{:32} seed {seed}: SAAC {saac:.3e} N², AAC {aac:.3e} N²", p.name);
            if saac >= aac {
                worse.push(format!("{} seed {seed}: SAAC {saac:e} ≥ AAC {aac:e} N²", p.name));
            }
        }
    }
    assert!(worse.is_empty(), "{worse:#?}");
    // Every shipped profile but none is noisy today; a change that drops the noise shows here.
    assert!(noisy >= 15, "only {noisy} noisy profiles");
}
