//! `saac sweep`: each row is the run `saac run --headless` gives for a profile file edited
//! by hand to that point; over Δx_e with frozen estimates the steady force is the closed
//! form of the admittance at rest on a spring; the files it writes hold what it ran; and
//! a wrong axis is one line and status 2.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// CSV rows as (header, rows of fields).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect::<Vec<_>>())
        .collect();
    (head, rows)
}

fn col(head: &[String], name: &str) -> usize {
    head.iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn num(s: &str) -> Option<f64> {
    (!s.is_empty()).then(|| s.parse().unwrap())
}

#[test]
fn each_row_is_the_run_of_the_profile_edited_to_that_point() {
    let dir = tempfile::tempdir().unwrap();
    let out_csv = dir.path().join("grid.csv");
    let out = Command::new(BIN)
        .current_dir(root())
        .args(["sweep", "--controllers", "aac,saac", "--seeds", "2-3"])
        .args(["--axis", "k_p=2,4", "--axis", "k_d_s=0.1,0.3", "--duration", "6"])
        .arg("--csv")
        .arg(&out_csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (head, rows) = csv(&out_csv);
    assert_eq!(rows.len(), 2 * 2 * 4, "controllers × seeds × cells");
    let text = std::fs::read_to_string(root().join("profiles/spring-plate.toml")).unwrap();
    // Three points, each edited into the TOML text itself.
    for (ctrl, seed, k_p, k_d) in [
        ("saac", 2, "4", "0.3"),
        ("aac", 3, "2", "0.1"),
        ("saac", 3, "2", "0.3"),
    ] {
        let edited = text
            .replace("k_p = 5.0  ", &format!("k_p = {k_p}  "))
            .replace("k_d_s = 0.2  ", &format!("k_d_s = {k_d}  "))
            .replace("seed = 1  ", &format!("seed = {seed}  "));
        assert_ne!(edited, text);
        let p = dir.path().join(format!("{ctrl}-{seed}-{k_p}-{k_d}.toml"));
        std::fs::write(&p, edited).unwrap();
        let run = Command::new(BIN)
            .args([
                "run",
                "--headless",
                "--no-log",
                "--report",
                "json",
                "--duration",
                "6",
            ])
            .args(["--controller", ctrl, "--profile"])
            .arg(&p)
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        let row = rows
            .iter()
            .find(|r| {
                r[0] == ctrl
                    && r[1] == seed.to_string()
                    && r[col(&head, "k_p")] == k_p
                    && r[col(&head, "k_d_s")] == k_d
            })
            .unwrap_or_else(|| panic!("no row for {ctrl} {seed} {k_p} {k_d}"));
        let same = |c: &str, key: &str| {
            let want = report[key].as_f64();
            assert_eq!(
                num(&row[col(&head, c)]),
                want,
                "{ctrl} seed {seed} k_p {k_p} k_d {k_d}: {c}"
            );
        };
        same("contact_s", "t_contact_s");
        same("settle_s", "t_settle_s");
        same("mse_n2", "mse_n2");
        same("max_abs_error_n", "max_abs_error_n");
        assert_eq!(
            num(&row[col(&head, "true_mse_n2")]),
            report["true_force"]["mse_n2"].as_f64()
        );
    }
}

/// With the estimates frozen at k̂_e = k_e and x̂_e = x_e + d (S1's ideal spring and servo),
/// the law is an admittance at rest on a spring: k e = k_p (f_d − f) and
/// f = k_e (x_e − x_d + e) with x_d = x̂_e − f_d/k̂_e, so f = f_d − k k_e d / (k + k_p k_e),
/// down to 0 where contact is never made: d ≥ (k + k_p k_e) f_d / (k k_e), the magnitude of
/// eq. 55's lower bound, which holds for Δx_e = x_e − x̂_e = −d. Adapting, both laws settle
/// on f_d across the whole range, five times beyond that bound.
#[test]
fn frozen_estimates_give_the_closed_form_and_adapting_ones_track_far_beyond_eq_55() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("profiles/paper-s1.toml"))
        .unwrap()
        .replace("k_hat0_n_per_m = 1500.0 ", "k_hat0_n_per_m = 1000.0 ");
    let prof = dir.path().join("s1-exact.toml");
    std::fs::write(&prof, text).unwrap();
    let (k, k_e, f_d) = (1000.0, 1000.0, 10.0);
    for frozen in [true, false] {
        let out_csv = dir.path().join(format!("dx-{frozen}.csv"));
        let mut cmd = Command::new(BIN);
        cmd.args([
            "sweep",
            "--controllers",
            "aac,saac",
            "--axis",
            "dx_e_m=-0.1:0.1:11",
            "--profile",
        ])
        .arg(&prof)
        .arg("--csv")
        .arg(&out_csv);
        if frozen {
            cmd.arg("--frozen");
        }
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let (head, rows) = csv(&out_csv);
        assert_eq!(rows.len(), 22);
        for r in &rows {
            let k_p = if r[0] == "saac" { 3.0 } else { 1.0 };
            let d = num(&r[col(&head, "dx_e_m")]).unwrap();
            let contact = num(&r[col(&head, "contact_s")]);
            let mean_e = num(&r[col(&head, "mean_error_n")]).unwrap();
            let at = format!("{} frozen {frozen} d {d}", r[0]);
            if frozen {
                let limit = (k + k_p * k_e) * f_d / (k * k_e);
                let want = (f_d - k * k_e * d / (k + k_p * k_e)).max(0.0);
                assert!(
                    (f_d - mean_e - want).abs() < 0.05,
                    "{at}: force {} want {want}",
                    f_d - mean_e
                );
                // At the limit itself the force is 0 and no contact is made either.
                assert_eq!(contact.is_some(), d < limit - 1e-9, "{at}: limit {limit}");
            } else {
                assert!(num(&r[col(&head, "settle_s")]).is_some(), "{at}: never settled");
                assert!(mean_e.abs() < 0.01, "{at}: mean error {mean_e}");
            }
        }
    }
}

#[test]
fn it_writes_json_and_an_svg_of_the_heat_map() {
    let dir = tempfile::tempdir().unwrap();
    let (json, svg) = (dir.path().join("t.json"), dir.path().join("t.svg"));
    let out = Command::new(BIN)
        .current_dir(root())
        .args(["sweep", "--controllers", "saac", "--duration", "4"])
        .args(["--axis", "k_p=1:5:3", "--axis", "k_d_s=0,0.2"])
        .arg("--json")
        .arg(&json)
        .arg("--svg")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("SAAC · true MSE N²"), "{stdout}");
    assert!(stdout.contains("best: k_p = "), "{stdout}");
    assert!(stdout.contains("6 runs of 4 s on spring-plate"), "{stdout}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["axes"][0]["values"], serde_json::json!([1.0, 3.0, 5.0]));
    assert_eq!(v["rows"].as_array().unwrap().len(), 6);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(s.trim_end().ends_with("</svg>"));
    assert_eq!(s.matches("<rect").count(), 6, "one cell a point");
    assert_eq!(s.matches("<text").count(), s.matches("</text>").count());
    assert!(s.contains(">k_p</text>") && s.contains(">k_d_s</text>"));
}

#[test]
fn a_wrong_axis_or_seed_is_one_line_and_status_2() {
    for args in [
        vec!["--axis", "kp=1:2:3"],
        vec!["--axis", "k_p=1:2"],
        vec!["--axis", "k_p=1:2:0"],
        vec!["--axis", "k_p=1,2", "--seeds", "5-1"],
        vec!["--axis", "k_p=1,2", "--axis", "k_p=3"],
        vec!["--axis", "k_p=1,2", "--duration", "-3"],
        vec!["--axis", "tracking.k_p=1", "--profile", "profiles/paper-s1.toml"],
    ] {
        let out = Command::new(BIN)
            .current_dir(root())
            .arg("sweep")
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let bad_point = args.contains(&"tracking.k_p=1");
        if bad_point {
            // A point the profile cannot take runs as a refused row, said at the end.
            assert!(out.status.success(), "{args:?}: {err}");
            assert!(String::from_utf8_lossy(&out.stdout).contains("points refused"));
            continue;
        }
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err:?}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
