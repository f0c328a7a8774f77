//! Every shipped profile loads, and the paper's profiles carry the paper's numbers.

use std::path::{Path, PathBuf};

use saac_console::cycle::ControllerKind;
use saac_console::profile::{self, Environment, Profile, Servo, StiffnessSchedule};

fn profiles_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
}

fn shipped() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(profiles_dir())
        .expect("profiles/ is readable")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn load(name: &str) -> Profile {
    let path = profiles_dir().join(format!("{name}.toml"));
    match profile::load(&path) {
        Ok((p, _)) => p,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn every_shipped_profile_loads() {
    let all = shipped();
    for name in [
        "paper-s1",
        "paper-s2",
        "paper-s3",
        "paper-s4",
        "paper-experiment",
        "spring-plate",
    ] {
        let path = profiles_dir().join(format!("{name}.toml"));
        assert!(all.contains(&path), "{} is missing", path.display());
    }
    for path in all {
        let (p, text) = profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
        // The file name is the profile's name, so logs and files match up.
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        assert_eq!(p.name, stem, "{}", path.display());
        assert!(!p.description.is_empty(), "{}: no description", path.display());
        // Shipped profiles are commented: a header first.
        assert!(text.starts_with('#'), "{}: no header comment", path.display());
    }
}

/// Table I values common to S1–S4.
fn assert_table_1(p: &Profile) {
    let c = &p.control;
    let g = &c.gains;
    assert_eq!(
        (
            g.m_kg,
            g.b_n_s_per_m,
            g.k_n_per_m,
            g.k_p,
            g.k_d_s,
            g.alpha,
            g.beta
        ),
        (5.0, 600.0, 1000.0, 3.0, 0.1, 1.0, 1.0),
        "{}",
        p.name
    );
    assert_eq!(c.period_s, 0.005);
    assert_eq!(c.controller, ControllerKind::Saac);
    assert_eq!(c.k_hat0_n_per_m, 1500.0);
    assert_eq!(c.x_hat0_m, -0.25);
    assert_eq!(c.de_f_cutoff_hz, None);
    assert_eq!(p.start.x_m, -0.25);
    assert_eq!(p.sim.x_e_m, -0.27);
    assert_eq!(p.sim.environment, Environment::Ideal);
    assert_eq!(p.sim.servo, Servo::Ideal { delay_periods: 0 });
    assert_eq!(p.sim.sensor.noise_n, 1e-4);
    assert_eq!(p.sim.sensor.bias_n, 0.0);
    assert_eq!(p.sim.sensor.cutoff_hz, None);
    assert_eq!(
        p.limits,
        profile::Limits::default(),
        "{}: the paper has no limits",
        p.name
    );
    assert_eq!(p.set_point.f_d_rate_n_per_s, None);
    assert_eq!(p.metrics.window, [10.0, 20.0]);
    assert_eq!(p.metrics.duration_s, 20.0);
    // The clamps must never act in the paper's cases.
    assert!(c.k_hat_range_n_per_m[0] <= 1.0 && c.k_hat_range_n_per_m[1] >= 1e6);
    assert!(c.x_hat_range_m[0] <= -2.0 && c.x_hat_range_m[1] >= 2.0);
}

#[test]
fn paper_s1_to_s4_match_table_1() {
    let cases = [
        ("paper-s1", 10.0, [1000.0, 1000.0, 1000.0]),
        ("paper-s2", 10.0, [2000.0, 2000.0, 2000.0]),
        ("paper-s3", 20.0, [1000.0, 1000.0, 1000.0]),
        // S4: 1000 + 50 sin(π t / 4) at t = 0, 2 and 6 s.
        ("paper-s4", 20.0, [1000.0, 1050.0, 950.0]),
    ];
    for (name, f_d, k_e) in cases {
        let p = load(name);
        assert_table_1(&p);
        assert_eq!(p.set_point.f_d_n, f_d, "{name}");
        for (t, k) in [0.0, 2.0, 6.0].into_iter().zip(k_e) {
            let got = p.sim.stiffness.at(t);
            assert!((got - k).abs() < 1e-9, "{name}: k_e({t}) = {got}, want {k}");
        }
    }
}

#[test]
fn paper_s1_ac_reference_is_deliberately_wrong() {
    let p = load("paper-s1");
    // The right reference (eq. 8) is x_e - f_d / k_e = -0.28 m.
    assert_eq!(p.control.ac_x_d_m, Some(-0.275));
    assert!((p.sim.x_e_m - p.set_point.f_d_n / p.sim.stiffness.at(0.0) - (-0.28)).abs() < 1e-12);
}

#[test]
fn paper_s4_is_the_time_varying_reading() {
    let p = load("paper-s4");
    assert_eq!(
        p.sim.stiffness,
        StiffnessSchedule::Sinusoid {
            k0_n_per_m: 1000.0,
            amplitude_n_per_m: 50.0,
            omega_rad_per_s: std::f64::consts::FRAC_PI_4,
        }
    );
}

#[test]
fn paper_experiment_matches_table_2() {
    let p = load("paper-experiment");
    let c = &p.control;
    let g = &c.gains;
    assert_eq!(
        (
            g.m_kg,
            g.b_n_s_per_m,
            g.k_n_per_m,
            g.k_p,
            g.k_d_s,
            g.alpha,
            g.beta
        ),
        (5.0, 600.0, 1500.0, 5.0, 0.2, 1.0, 1.0)
    );
    assert_eq!(c.period_s, 0.005);
    assert_eq!(c.k_hat0_n_per_m, 2000.0);
    assert_eq!(c.x_hat0_m, 0.0);
    assert_eq!(p.metrics.window, [8.0, 20.0]);
    assert!(matches!(p.sim.environment, Environment::SpringPlate { .. }));
    assert!(matches!(p.sim.servo, Servo::SecondOrder { .. }));
    // The surface is below the start and inside SAAC's robustness window (eq. 55, with
    // Δx_e = x_e − x̂_e(0), the sign docs/robustness.md measured): −10 mm inside
    // (−(k + k_p k_e) f_d / (k k_e), k_p f_d / k) = (−38.3, +33.3) mm at k_e = 2000 N/m.
    let dx = p.sim.x_e_m - c.x_hat0_m;
    assert!(p.start.x_m > p.sim.x_e_m);
    let (lo, hi) = saac_console::control::robustness::window_m(g.k_n_per_m, g.k_p, 2000.0, p.set_point.f_d_n);
    assert!(
        (lo + 0.038_333).abs() < 1e-6 && (hi - 0.033_333).abs() < 1e-6,
        "{lo} {hi}"
    );
    assert!(dx < 0.0 && lo < dx && dx < hi);
}

#[test]
fn spring_plate_has_limits_on() {
    let p = load("spring-plate");
    let l = &p.limits;
    let b = l.box_m.expect("a workspace box");
    for x in [p.start.x_m, p.safe_x_m()] {
        assert!(b[0] <= x && x <= b[1]);
    }
    assert!(p.safe_x_m() > p.start.x_m);
    assert!(l.v_max_m_per_s.is_some() && l.a_max_m_per_s2.is_some());
    assert!(l.force_max_n.is_some_and(|f| f > p.set_point.f_d_n));
    assert!(l.sensor_range_n.is_some() && l.position_range_m.is_some());
    assert!(p.set_point.f_d_rate_n_per_s.is_some());
    assert!(p.control.de_f_cutoff_hz.is_some());
    assert!(p.sim.sensor.cutoff_hz.is_some());
}

#[test]
fn shipped_profiles_round_trip_through_toml_and_json() {
    // Logs and the console write profiles back out; what they write must read back in.
    for path in shipped() {
        let (p, _) = profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let text = toml::to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let back = profile::parse(&text, &path).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back, p, "{}", path.display());
        let json = serde_json::to_string(&p).expect("profile to JSON");
        let back: Profile = serde_json::from_str(&json).expect("profile from JSON");
        assert_eq!(back, p, "{}", path.display());
    }
}

#[test]
fn every_shipped_profile_asks_for_real_time() {
    // Issue 12: a run on a live cell, in the console or of the paper gets the floor's
    // timing, not the normal scheduler's (see `saac timing`).
    for path in shipped() {
        let (p, _) = profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let rt = p.realtime;
        assert_eq!(rt.fifo_priority, Some(80), "{}", path.display());
        assert!(rt.lock_memory, "{}", path.display());
        assert_eq!(rt.cpu, Some(1), "{}", path.display());
    }
}

/// No shipped profile loads with a warning; a cabinet profile's servoJoint lookahead warns
/// just below 0.82/sqrt(gain) s and not just above it (0.82/sqrt(150) = 0.0670 s by hand).
#[test]
fn shipped_profiles_have_no_warnings_and_a_short_lookahead_warns() {
    for path in shipped() {
        let (p, _) = profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.warnings(), Vec::<&str>::new(), "{}", path.display());
    }
    let mut p = load("aubo-i5-arcs-emulated");
    let a = p.arcs.as_mut().expect("an [arcs] table");
    a.gain = 150.0;
    a.lookahead_time_s = 0.0671;
    assert!(p.warnings().is_empty());
    p.arcs.as_mut().expect("an [arcs] table").lookahead_time_s = 0.0669;
    let w = p.warnings();
    assert_eq!(w.len(), 1);
    assert!(w[0].contains("lookahead_time_s"), "{w:?}");
}
