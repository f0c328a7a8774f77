//! `saac figures` reproduces the committed `docs/figures/`, its SVG files parse as XML with
//! the series and axis labels they should have, and the figures have the paper's shape.

use crate::common_cli;

use std::collections::BTreeSet;
use std::path::Path;

use common_cli::saac;
use saac_console::cycle::ControllerKind;
use saac_console::figures::{self, cases::CASES};

fn committed() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/figures")
}

fn names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

#[test]
fn the_command_reproduces_the_committed_figures_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let out = saac(&["figures", "--out", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let made = names(dir.path());
    assert_eq!(made, names(&committed()), "the files differ: run `saac figures`");
    for n in &made {
        let ours = std::fs::read(dir.path().join(n)).unwrap();
        let theirs = std::fs::read(committed().join(n)).unwrap();
        assert!(
            ours == theirs,
            "{n} is not the committed one: run `saac figures` and commit docs/figures"
        );
    }
    // One line a file on stdout.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("wrote ")).count(),
        made.len()
    );
}

/// The texts of an SVG's `<text>` elements.
fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.descendants().filter_map(|d| d.text()).collect::<String>())
        .collect()
}

#[test]
fn each_svg_parses_and_carries_its_series_and_axis_labels() {
    let dir = committed();
    let expect: [(&str, &[&str]); 4] = [
        (
            "s1-force.svg",
            &["AAC", "SAAC", "f_d", "time, s", "force, N", "S1"],
        ),
        ("s4-force.svg", &["AAC", "SAAC", "time, s", "force, N", "S4"]),
        (
            "s1-estimates.svg",
            &["true k_e", "true x_e", "stiffness, N/m", "position, m"],
        ),
        ("s4-error.svg", &["force error, N", "time, s", "MSE"]),
    ];
    for (file, wanted) in expect {
        let svg = std::fs::read_to_string(dir.join(file)).unwrap();
        let t = texts(&svg);
        for w in wanted {
            assert!(
                t.iter().any(|s| s.contains(w)),
                "{file}: no text with {w:?} in {t:?}"
            );
        }
        // Two runs' lines at least, drawn as vector paths.
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let lines = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") || n.has_tag_name("path"))
            .count();
        assert!(lines >= 2, "{file}: {lines} lines");
    }
}

#[test]
fn the_curves_have_the_papers_shape() {
    let profiles = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let runs = figures::run_cases(&profiles).unwrap();
    for (case, runs) in CASES.iter().zip(&runs) {
        let aac = runs.iter().find(|r| r.controller == ControllerKind::Aac).unwrap();
        let saac = runs
            .iter()
            .find(|r| r.controller == ControllerKind::Saac)
            .unwrap();
        let (a, s) = (&aac.metrics, &saac.metrics);
        // SAAC touches sooner and settles sooner than AAC in every case (the paper's claim).
        assert!(
            s.t_contact_s.unwrap() < a.t_contact_s.unwrap(),
            "{}: contact",
            case.key
        );
        assert!(
            s.t_settle_s.unwrap() < a.t_settle_s.unwrap(),
            "{}: settling",
            case.key
        );
        // SAAC's error band inside AAC's over the window.
        assert!(
            s.max_abs_error_n.unwrap() < a.max_abs_error_n.unwrap(),
            "{}: max |e_f| SAAC {:?} AAC {:?}",
            case.key,
            s.max_abs_error_n,
            a.max_abs_error_n
        );
    }
    // S1 against Table I: contact 0.3 s (SAAC) and 0.9 s (AAC), within 0.1 s; settling
    // counted from the start, 2.2 s and 3.3 s, within 0.4 s.
    let s1 = &runs[0];
    let within = |v: Option<f64>, paper: f64, tol: f64| (v.unwrap() - paper).abs() <= tol;
    let (aac, saac) = (&s1[0].metrics, &s1[1].metrics);
    assert!(within(saac.t_contact_s, 0.3, 0.1), "{:?}", saac.t_contact_s);
    assert!(within(aac.t_contact_s, 0.9, 0.1), "{:?}", aac.t_contact_s);
    assert!(
        within(saac.t_settle_from_start_s, 2.2, 0.4),
        "{:?}",
        saac.t_settle_from_start_s
    );
    assert!(
        within(aac.t_settle_from_start_s, 3.3, 0.4),
        "{:?}",
        aac.t_settle_from_start_s
    );
    // S4 against Table I: MSE(10–20 s) 0.0174 N² (SAAC) and 0.0721 N² (AAC), within 30 %.
    let s4 = &runs[3];
    let (aac, saac) = (&s4[0].metrics, &s4[1].metrics);
    assert!(
        (saac.mse_n2.unwrap() / 0.0174 - 1.0).abs() < 0.3,
        "{:?}",
        saac.mse_n2
    );
    assert!(
        (aac.mse_n2.unwrap() / 0.0721 - 1.0).abs() < 0.3,
        "{:?}",
        aac.mse_n2
    );
}

#[test]
fn an_unwritable_folder_is_one_line_and_status_1() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let out = saac(&["figures", "--out", file.join("sub").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("a-file"), "{err}");
}
