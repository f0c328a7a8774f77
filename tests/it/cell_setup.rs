//! Setting the cell up headless (`saac cell probe | teach-frame | jog`) against `saac
//! emulate` holding a part pose the console is not given (`--part-pose`): the touch-off
//! finds the true surface, the taught frame is the true part's, on the ARCS cabinet and on
//! the CiA 402 joints; bad arguments are refused before the arm moves.

use crate::common_arms;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common_arms::{free_port, profiles, Emulator, BIN};
use serde_json::Value;

/// A shipped emulated profile in `dir` on a free port; its base found where it ships.
fn profile(dir: &Path, name: &str, addr: &str) -> (PathBuf, u16) {
    let port = free_port(false);
    let text = std::fs::read_to_string(profiles().join(name))
        .unwrap()
        .replace(
            "extends = \"base/",
            concat!("extends = \"", env!("CARGO_MANIFEST_DIR"), "/profiles/base/"),
        )
        .replace(addr, &format!("127.0.0.1:{port}"));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    (path, port)
}

/// The emulator holding the part at `part_pose`.
fn emulate(profile: &Path, port: u16, part_pose: &str) -> Emulator {
    Emulator::start_with(profile, port, &["--part-pose", part_pose])
}

fn cell(args: &[&str], profile: &Path) -> Output {
    let mut c = Command::new(BIN);
    c.arg("cell").arg(args[0]).arg("--profile").arg(profile);
    c.args(["--pace", "fast", "--report", "json"]).args(&args[1..]);
    c.output().unwrap()
}

fn json_of(o: &Output) -> Value {
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{s}{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(s.trim()).unwrap_or_else(|e| panic!("{e}: {s}"))
}

fn v3(v: &Value) -> [f64; 3] {
    std::array::from_fn(|i| v[i].as_f64().unwrap())
}

/// The true part: its surface through `origin` (base frame, m) pitched `pitch_deg`.
fn pose(origin: [f64; 3], pitch_deg: f64) -> String {
    format!(
        "{},{},{},0,{},0",
        origin[0],
        origin[1],
        origin[2],
        pitch_deg.to_radians()
    )
}

/// The normal of a part pitched `pitch_deg` about base y (by hand: R_y(θ)·z).
fn normal(pitch_deg: f64) -> [f64; 3] {
    let t = pitch_deg.to_radians();
    [t.sin(), 0.0, t.cos()]
}

const ARCS: (&str, &str) = ("aubo-i5-arcs-emulated.toml", "127.0.0.1:30004");
const CIA402: (&str, &str) = ("aubo-i5-emulated.toml", "127.0.0.1:29536");

/// The shipped frames put the plate 10 mm below the start; the true part is lower.
const TRUE_ORIGIN: [f64; 3] = [-0.40, -0.12, 0.337];

#[test]
fn a_touch_off_finds_the_true_surface_within_0_2_mm_with_overtravel_under_0_5_mm() {
    let dir = tempfile::tempdir().unwrap();
    let (p, port) = profile(dir.path(), ARCS.0, ARCS.1);
    let _emu = emulate(&p, port, &pose(TRUE_ORIGIN, 0.0));
    let r = json_of(&cell(&["probe"], &p));
    let at = v3(&r["contact_base_m"]);
    eprintln!(
        "contact {at:?}, overtravel {} mm",
        r["overtravel_m"].as_f64().unwrap() * 1e3
    );
    assert!((at[2] - TRUE_ORIGIN[2]).abs() <= 0.2e-3, "{at:?}");
    let over = r["overtravel_m"].as_f64().unwrap();
    assert!((0.0..=0.5e-3).contains(&over), "overtravel {over}");
    // Backed off 5 mm above the contact (setup.backoff_m), measured by the FK.
    let tip = v3(&r["tip_m"]);
    let contact_x = r["contact_x_m"].as_f64().unwrap();
    assert!((tip[2] - (contact_x + 0.005)).abs() < 0.1e-3, "{tip:?}");
}

fn teach_on(arm: (&str, &str), pitch_deg: f64) {
    let dir = tempfile::tempdir().unwrap();
    let (p, port) = profile(dir.path(), arm.0, arm.1);
    let _emu = emulate(&p, port, &pose(TRUE_ORIGIN, pitch_deg));
    let out = dir.path().join("frames/taught.toml");
    let o = cell(
        &[
            "teach-frame",
            "--out",
            out.to_str().unwrap(),
            "--at",
            "0,0",
            "40,0",
            "0,40",
            "40,40",
        ],
        &p,
    );
    let r = json_of(&o);
    let origin = v3(&r["origin_m"]);
    let n = v3(&r["normal"]);
    let want = normal(pitch_deg);
    let off_deg = (n[0] * want[0] + n[1] * want[1] + n[2] * want[2])
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    let d: f64 = (0..3)
        .map(|i| (origin[i] - TRUE_ORIGIN[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    eprintln!(
        "{} pitched {pitch_deg}°: origin off {:.3} mm, normal off {off_deg:.4}°",
        arm.0,
        d * 1e3
    );
    assert!(d <= 0.3e-3, "origin {origin:?}: {d} m off");
    assert!(off_deg <= 0.2, "normal {n:?}: {off_deg}° off");
    // The file reads back as a profile's frame.
    let text = std::fs::read_to_string(&p).unwrap()
        + &format!("\n[arm]\nwork_frame = {:?}\n", out.to_str().unwrap());
    let with = dir.path().join("with-frame.toml");
    std::fs::write(&with, text).unwrap();
    let c = Command::new(BIN)
        .arg("check-profile")
        .arg(&with)
        .output()
        .unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
}

#[test]
fn a_level_part_is_taught_on_the_arcs_cabinet() {
    teach_on(ARCS, 0.0);
}

#[test]
fn a_part_tilted_10_degrees_is_taught_on_the_arcs_cabinet() {
    teach_on(ARCS, 10.0);
}

#[test]
fn a_level_part_is_taught_on_the_cia402_joints() {
    teach_on(CIA402, 0.0);
}

#[test]
fn a_part_tilted_10_degrees_is_taught_on_the_cia402_joints() {
    teach_on(CIA402, 10.0);
}

#[test]
fn a_touch_off_that_finds_nothing_stops_there_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let (p, port) = profile(dir.path(), ARCS.0, ARCS.1);
    let _emu = emulate(&p, port, &pose([-0.40, -0.12, 0.30], 0.0));
    let o = cell(&["probe", "--range", "10"], &p);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("no contact within 10.0 mm: stopped there"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn a_jog_moves_the_tool_by_its_step_in_the_work_frame() {
    let dir = tempfile::tempdir().unwrap();
    let (p, port) = profile(dir.path(), ARCS.0, ARCS.1);
    let _emu = emulate(&p, port, &pose(TRUE_ORIGIN, 0.0));
    let r = json_of(&cell(&["jog", "--by", "10,-5,2"], &p));
    let from = v3(&r["from_m"]);
    let tip = v3(&r["tip_m"]);
    for (i, d) in [0.010, -0.005, 0.002].iter().enumerate() {
        assert!((tip[i] - from[i] - d).abs() < 0.05e-3, "{tip:?} from {from:?}");
    }
}

#[test]
fn bad_arguments_are_refused_in_one_line_before_the_arm_moves() {
    // No emulator: a refusal that tried to connect would say so instead.
    let dir = tempfile::tempdir().unwrap();
    let (p, _) = profile(dir.path(), ARCS.0, ARCS.1);
    for (args, want) in [
        (vec!["jog", "--by", "0,0,0"], "a jog step is longer than 0"),
        (vec!["jog", "--by", "1,nan,0"], "\"nan\" is not a finite number"),
        (
            vec!["probe", "--range", "-3"],
            "--range -3: a probe range is a number of mm above 0",
        ),
        (vec!["probe", "--range", "inf"], "--range inf"),
        (
            vec!["teach-frame", "--at", "0,0", "40,0", "80,0.5"],
            "points 1, 2, 3 are collinear",
        ),
    ] {
        let o = cell(&args, &p);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
}

#[test]
fn a_frame_file_whose_rotation_is_not_one_is_refused_with_the_profile() {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    std::fs::write(
        frames.join("bent.toml"),
        "origin_m = [-0.4, -0.12, 0.34]\nrotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.2, 1.0]]\n",
    )
    .unwrap();
    let (p, _) = profile(dir.path(), ARCS.0, ARCS.1);
    let text = std::fs::read_to_string(&p).unwrap() + "\n[arm]\nwork_frame = \"frames/bent.toml\"\n";
    std::fs::write(&p, text).unwrap();
    let o = Command::new(BIN).arg("check-profile").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("arm.work_frame"), "{err}");
    assert!(
        err.contains("bent.toml: rotation is not a rotation: its rows are not orthonormal"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

/// The emulator's tool and sensor, apart from the profile's 0.8 kg at (0, 0, 50) mm.
const PAYLOAD: [f64; 4] = [1.1, 0.004, -0.003, 0.065];
const OFFSETS: [f64; 6] = [0.3, -0.2, 0.5, 0.02, -0.01, 0.015];

fn list(v: &[f64]) -> String {
    v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")
}

fn payload_on(arm: (&str, &str)) {
    let dir = tempfile::tempdir().unwrap();
    let (p, port) = profile(dir.path(), arm.0, arm.1);
    let (payload, offsets) = (list(&PAYLOAD), list(&OFFSETS));
    let _emu = Emulator::start_with(&p, port, &["--payload", &payload, "--sensor-offsets", &offsets]);
    let out = dir.path().join("tool.toml");
    let r = json_of(&cell(&["payload", "--out", out.to_str().unwrap()], &p));
    let m = r["mass_kg"].as_f64().unwrap();
    let com = v3(&r["com_m"]);
    let fo = v3(&r["force_offset_n"]);
    let to = v3(&r["torque_offset_nm"]);
    eprintln!(
        "{}: mass {m:.4} kg, com {com:?}, offsets {fo:?} N {to:?} N·m, condition {:.1}; check |F| {:.4} N |τ| {:.5} N·m",
        arm.0, r["condition"], r["check_max_force_n"], r["check_max_torque_nm"]
    );
    assert!((m - PAYLOAD[0]).abs() <= 0.02 * PAYLOAD[0], "mass {m}");
    let d: f64 = (0..3)
        .map(|i| (com[i] - PAYLOAD[1 + i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(d <= 3e-3, "com {com:?}: {d} m off");
    for i in 0..3 {
        assert!((fo[i] - OFFSETS[i]).abs() <= 0.1, "force offset {fo:?}");
        assert!((to[i] - OFFSETS[3 + i]).abs() <= 0.01, "torque offset {to:?}");
    }
    assert!(r["check_max_force_n"].as_f64().unwrap() < 0.3);
    assert!(r["check_max_torque_nm"].as_f64().unwrap() < 0.03);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("[arm.tool]\nmass_kg = "), "{text}");
    // Not replaced without --force.
    let again = cell(&["payload", "--out", out.to_str().unwrap()], &p);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("give --force to replace it"));
}

#[test]
fn the_payload_is_identified_on_the_arcs_cabinet() {
    payload_on(ARCS);
}

#[test]
fn the_payload_is_identified_on_the_cia402_joints() {
    payload_on(CIA402);
}

#[test]
fn the_log_metadata_carries_the_frame_a_run_used() {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    std::fs::write(
        frames.join("part.toml"),
        "origin_m = [-0.41, -0.11, 0.34]\nrpy_rad = [0.0, 0.1, 0.0]\n",
    )
    .unwrap();
    let (p, _) = profile(dir.path(), ARCS.0, ARCS.1);
    let text = std::fs::read_to_string(&p).unwrap()
        + "\n[arm]\nwork_frame = \"frames/part.toml\"\nwork_frame_offset_m = 0.01\n";
    std::fs::write(&p, &text).unwrap();
    let (prof, merged) = saac_console::profile::load(&p).unwrap();
    // The frame file's origin, 10 mm up its normal (by hand: R_y(0.1)·z = (sin 0.1, 0, cos 0.1)).
    let want = [-0.41 + 0.01 * 0.1f64.sin(), -0.11, 0.34 + 0.01 * 0.1f64.cos()];
    for (got, w) in prof.arm.work_origin_m.iter().zip(want) {
        assert!((got - w).abs() < 1e-12, "{:?}", prof.arm.work_origin_m);
    }
    let meta = saac_console::run_setup::run_meta(
        &prof,
        &p,
        &merged,
        "arcs",
        saac_console::pacer::Pace::Realtime,
        0,
        None,
    );
    let resolved = &meta.profile_resolved_toml;
    assert!(
        resolved.contains("work_frame = \"frames/part.toml\""),
        "{resolved}"
    );
    assert!(resolved.contains("work_rotation = "), "{resolved}");
    assert!(resolved.contains("work_origin_m = [-0.40900"), "{resolved}");
}
