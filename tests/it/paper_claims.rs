//! The paper's claims (Liu & Li 2023, section 4), checked closed-loop with this code on
//! the shipped paper profiles. The reference figures are in the design note.

use std::path::Path;

use saac_console::cycle::ControllerKind;
use saac_console::headless;
use saac_console::metrics::Metrics;
use saac_console::profile::{self, Profile};

fn profile(name: &str) -> Profile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles").join(name);
    profile::load(&path).unwrap().0
}

fn run(p: &Profile, controller: ControllerKind) -> Metrics {
    let mut p = p.clone();
    p.control.controller = controller;
    headless::simulate(&p).unwrap()
}

fn contact(m: &Metrics) -> f64 {
    m.t_contact_s.expect("never reached contact")
}

fn settle(m: &Metrics) -> f64 {
    m.t_settle_s.expect("never settled")
}

#[test]
fn saac_reaches_contact_and_settles_sooner_than_aac_in_s1_s2_s3() {
    for case in ["paper-s1.toml", "paper-s2.toml", "paper-s3.toml"] {
        let p = profile(case);
        let saac = run(&p, ControllerKind::Saac);
        let aac = run(&p, ControllerKind::Aac);
        assert!(
            contact(&saac) < contact(&aac),
            "{case}: contact SAAC {} vs AAC {}",
            contact(&saac),
            contact(&aac)
        );
        assert!(
            settle(&saac) < settle(&aac),
            "{case}: settling SAAC {} vs AAC {}",
            settle(&saac),
            settle(&aac)
        );
        assert!(saac.faults.is_empty() && aac.faults.is_empty(), "{case}: faults");
    }
}

#[test]
fn stiffer_surface_and_larger_force_settle_faster_than_s1() {
    for c in [ControllerKind::Saac, ControllerKind::Aac] {
        let s1 = run(&profile("paper-s1.toml"), c);
        let s2 = run(&profile("paper-s2.toml"), c);
        let s3 = run(&profile("paper-s3.toml"), c);
        assert!(
            settle(&s2) < settle(&s1),
            "{c}: S2 {} vs S1 {}",
            settle(&s2),
            settle(&s1)
        );
        assert!(
            settle(&s3) < settle(&s1),
            "{c}: S3 {} vs S1 {}",
            settle(&s3),
            settle(&s1)
        );
        // The paper: k_e does not affect free-space motion, so contact comes as in S1; only the
        // 0.5 N threshold is crossed a little sooner on the stiffer surface.
        assert!(
            (contact(&s2) - contact(&s1)).abs() <= 0.05 * contact(&s1),
            "{c}: contact S2 {} vs S1 {}",
            contact(&s2),
            contact(&s1)
        );
        // A larger f_d drives the reference down faster: contact comes sooner.
        assert!(contact(&s3) < contact(&s1));
    }
}

#[test]
fn s4_saac_mse_is_at_least_60_percent_below_aac() {
    let p = profile("paper-s4.toml");
    let saac = run(&p, ControllerKind::Saac);
    let aac = run(&p, ControllerKind::Aac);
    let (ms, ma) = (saac.mse_n2.unwrap(), aac.mse_n2.unwrap());
    assert_eq!(saac.window_s, [10.0, 20.0]);
    assert!(ms <= 0.4 * ma, "MSE SAAC {ms} vs AAC {ma}");
    // Same order of magnitude as the paper's 0.0174 and 0.0721 N².
    assert!((0.005..0.05).contains(&ms), "SAAC MSE {ms}");
    assert!((0.02..0.2).contains(&ma), "AAC MSE {ma}");
}

#[test]
fn ac_with_a_wrong_reference_keeps_a_steady_error_and_the_adaptive_laws_do_not() {
    let p = profile("paper-s1.toml");
    let x_d = p.ac_x_d_m();
    let k_e = 1000.0;
    let (k, f_d, x_e) = (p.control.gains.k_n_per_m, p.set_point.f_d_n, p.sim.x_e_m);
    // Eq. (7): steady e_f = k (k_e (x_d − x_e) + f_d) / (k + k_e); the right x_d (eq. 8) is x_e − f_d/k_e.
    let expected = k * (k_e * (x_d - x_e) + f_d) / (k + k_e);
    assert!(
        (x_d - (x_e - f_d / k_e)).abs() > 1e-3,
        "the profile's AC reference must be wrong on purpose"
    );
    assert!(expected.abs() > 1.0);
    let ac = run(&p, ControllerKind::Ac);
    let mean_abs = ac.mean_abs_error_n.unwrap();
    assert!(
        (mean_abs - expected.abs()).abs() < 0.01,
        "AC steady |e_f| {mean_abs} vs eq. (7) {expected}"
    );
    for c in [ControllerKind::Aac, ControllerKind::Saac] {
        let m = run(&p, c);
        assert!(
            m.mean_abs_error_n.unwrap() < 0.01,
            "{c}: {}",
            m.mean_abs_error_n.unwrap()
        );
    }
}

#[test]
fn a_run_is_reproducible_bit_for_bit() {
    let p = profile("paper-s4.toml");
    let a = run(&p, ControllerKind::Saac);
    let b = run(&p, ControllerKind::Saac);
    assert_eq!(a.mse_n2.unwrap().to_bits(), b.mse_n2.unwrap().to_bits());
    assert_eq!(a.k_hat_final.to_bits(), b.k_hat_final.to_bits());
}
