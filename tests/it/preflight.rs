//! The pre-flight of a task on an arm: refused before the run (no cell is opened, no
//! emulator is needed), in one line that names the point (its path distance and x, y in
//! the work frame), the joint and the limit, with exit status 2. And the bad inputs of a
//! full-pose work frame: a tilt that puts the start pose out of reach.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn profiles() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
}

/// `line-tilted` with its stroke from `from` to `to` (work frame, m), in `dir`.
fn line_task(dir: &Path, from: [f64; 2], to: [f64; 2]) -> PathBuf {
    let text = std::fs::read_to_string(profiles().join("tasks/line-tilted.toml"))
        .unwrap()
        .replace(
            "from_m = [0.0, 0.0]",
            &format!("from_m = [{:?}, {:?}]", from[0], from[1]),
        )
        .replace(
            "to_m = [0.08, 0.0]",
            &format!("to_m = [{:?}, {:?}]", to[0], to[1]),
        );
    let p = dir.join("line.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The emulated cabinet's profile with `arm` (lines of its `[arm]` table) on top, in `dir`.
fn arm_profile(dir: &Path, arm: &str) -> PathBuf {
    let text = format!(
        "extends = {:?}\n[arm]\n{arm}\n",
        profiles()
            .join("aubo-i5-arcs-emulated.toml")
            .display()
            .to_string()
    );
    let p = dir.join("arm.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// `saac run --headless` on them: its exit status and its one line on stderr.
fn refused(profile: &Path, task: Option<&Path>) -> (Option<i32>, String) {
    let mut cmd = Command::new(BIN);
    cmd.args(["run", "--headless", "--no-log", "--profile"])
        .arg(profile);
    if let Some(t) = task {
        cmd.arg("--task").arg(t);
    }
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    (out.status.code(), err)
}

#[test]
fn a_path_point_out_of_reach_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    // The work origin is 0.42 m from the base's axis; 0.6 m further out is past the
    // AUBO-i5's 0.886 m. Approached along a line, the stretched arm's singularity comes
    // first at the shipped margin: with a margin of 1e-4 the reach is what stops it.
    let profile = arm_profile(dir.path(), "min_singular_value = 0.0001");
    let task = line_task(dir.path(), [0.0, 0.0], [-0.6, 0.0]);
    let (code, err) = refused(&profile, Some(&task));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("task line-tilted: pre-flight: the path at "),
        "{err}"
    );
    assert!(err.contains("in the work frame), at its contact height"), "{err}");
    assert!(err.contains("out of the arm's reach"), "{err}");
    // Between the origin and 0.6 m out; its distance along the path is its -x.
    let at = err
        .split("the path at ")
        .nth(1)
        .and_then(|r| r.split(" m (x ").next())
        .and_then(|d| d.parse::<f64>().ok())
        .expect("a distance");
    assert!(at > 0.05 && at < 0.6, "{err}");
    assert!(
        err.contains(&format!("(x {:.4}, y 0.0000 m in the work frame)", -at)),
        "{err}"
    );
}

#[test]
fn a_path_past_a_joint_limit_is_refused_naming_the_joint_and_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    // Joint 1 turns with the path around the base: a range of ±1 rad holds the start
    // (joint 1 at −0.004 rad) but not a point 0.5 m to the side.
    let profile = arm_profile(dir.path(), "joint_limit_rad = 1.9");
    let task = line_task(dir.path(), [0.0, 0.0], [0.0, -0.45]);
    let (code, err) = refused(&profile, Some(&task));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("task line-tilted: pre-flight: "), "{err}");
    assert!(
        err.contains("past its range ±1.900 rad (arm.joint_limit_rad)"),
        "{err}"
    );
    assert!(err.contains("joint "), "{err}");
}

#[test]
fn a_path_through_a_singularity_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    // Straight over the base's axis (x = 0.40, y = 0.12 in the work frame): the wrist on
    // joint 1's axis is a singularity.
    let task = line_task(dir.path(), [0.30, 0.12], [0.50, 0.12]);
    let (code, err) = refused(&profiles().join("aubo-i5-arcs-emulated.toml"), Some(&task));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("task line-tilted: pre-flight: "), "{err}");
    assert!(err.contains("too near a singularity"), "{err}");
    assert!(err.contains("arm.min_singular_value = 0.02"), "{err}");
}

#[test]
fn a_tilt_that_puts_the_start_pose_out_of_reach_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    // A part turned upside down: the tool would point up from below it.
    let profile = arm_profile(dir.path(), "work_rpy_rad = [3.14159, 0.0, 0.0]");
    let (code, err) = refused(&profile, None);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("arm.work_rpy_rad"), "{err}");
    assert!(err.contains("the start pose"), "{err}");
}
