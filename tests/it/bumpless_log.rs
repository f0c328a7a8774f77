//! Bumpless switching, checked on the log of a real run: at each switch between laws
//! while tracking, x_c moves no more than it does in the periods around the switch.

use std::path::Path;
use std::process::Command;

use saac_console::cycle::{Cycle, Phase};
use saac_console::log::read_log;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn run_with_switches(profile: &str, dir: &Path) -> Vec<Cycle> {
    let log = dir.join(format!("{profile}.mcap"));
    let prof = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("profiles")
        .join(format!("{profile}.toml"));
    let out = Command::new(BIN)
        .args([
            "run",
            "--headless",
            "--controller",
            "saac",
            "--switch",
            "5:aac",
            "--switch",
            "8:saac",
        ])
        .args([
            "--switch",
            "11:ac",
            "--switch",
            "14:saac",
            "--switch",
            "17:aac",
            "--report",
            "json",
            "--profile",
        ])
        .arg(prof)
        .arg("--log")
        .arg(&log)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    read_log(&log, false).unwrap().cycles
}

fn check_switches(cycles: &[Cycle], profile: &str) {
    let mut switches = 0;
    for i in 11..cycles.len() - 11 {
        if cycles[i].controller == cycles[i - 1].controller {
            continue;
        }
        switches += 1;
        assert_eq!(
            cycles[i - 1].phase,
            Phase::Tracking,
            "{profile}: switch at {} s not while tracking",
            cycles[i].t_s
        );
        let step = |j: usize| (cycles[j].x_c_m - cycles[j - 1].x_c_m).abs();
        let around = (i - 10..i).chain(i + 1..=i + 10).map(step).fold(0.0, f64::max);
        let at = step(i);
        assert!(
            at <= 1.5 * around + 1e-9,
            "{profile}: {} -> {} at {} s moved x_c {at:e} m, the periods around it at most {around:e} m",
            cycles[i - 1].controller,
            cycles[i].controller,
            cycles[i].t_s
        );
    }
    assert_eq!(switches, 5, "{profile}");
}

#[test]
fn switching_laws_while_tracking_is_bumpless_on_the_paper_spring() {
    let dir = tempfile::tempdir().unwrap();
    check_switches(&run_with_switches("paper-s1", dir.path()), "paper-s1");
}

#[test]
fn switching_laws_while_tracking_is_bumpless_on_the_spring_plate() {
    let dir = tempfile::tempdir().unwrap();
    check_switches(&run_with_switches("spring-plate", dir.path()), "spring-plate");
}
