//! The taught frame and the identified payload in use: `line-tilted`'s stroke on a flat
//! part pitched 10° that the emulator holds apart from the profile (`--part-pose`,
//! `--payload`; flat, because a frame taught on a sloped face is that face's plane: on
//! the shipped tilted plate, whose 1:20 slope lies in its frame, the teach finds 7.14°,
//! rightly, and the task then runs along the face, not up its slope), run
//! with the frame `saac cell teach-frame` taught and the `[arm.tool]` `saac cell payload`
//! identified, gives per-pass figures within 5 % (or 0.005 N) of the run given the true
//! frame and payload, with the same contact losses; on the ARCS cabinet.

use crate::common_arms;

use std::process::Command;

use common_arms::*;
use serde_json::Value;

/// The true tool, apart from the profile's 0.8 kg at (0, 0, 50) mm.
const PAYLOAD: [f64; 4] = [1.1, 0.004, -0.003, 0.065];
/// The true part: the cell's work frame (its origin 10 mm above the plate) pitched 10°.
const ORIGIN: [f64; 3] = [-0.40, -0.12, 0.35];
const PITCH_RAD: f64 = 0.17453292519943295;

fn cell_json(args: &[&str], profile: &std::path::Path) -> Value {
    let o = Command::new(BIN)
        .arg("cell")
        .arg(args[0])
        .arg("--profile")
        .arg(profile)
        .args(["--pace", "fast", "--report", "json"])
        .args(&args[1..])
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{s}{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(s.trim()).unwrap()
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")
}

#[test]
fn a_taught_frame_and_an_identified_payload_polish_as_the_true_ones_do() {
    let task = "line-tilted.toml";
    // The part's surface: the plate rests 10 mm below the frame's origin along its normal.
    let n = [PITCH_RAD.sin(), 0.0, PITCH_RAD.cos()];
    let surface: Vec<f64> = (0..3).map(|i| ORIGIN[i] - 0.01 * n[i]).collect();
    let part_pose = format!("{},0,{PITCH_RAD},0", list(&surface));
    let payload = list(&PAYLOAD);
    let truth = ["--part-pose", part_pose.as_str(), "--payload", payload.as_str()];

    // Taught on the nominal (level) profile, against the hidden part and tool.
    let dir = tempfile::tempdir().unwrap();
    let nominal = Cell::new(dir.path(), Arm::Arcs, "", "");
    let frame = dir.path().join("taught.toml");
    let tool = dir.path().join("tool.toml");
    let taught = {
        let _emu = Emulator::start_with(&nominal.profile, nominal.port, &truth);
        let f = cell_json(
            &[
                "teach-frame",
                "--out",
                frame.to_str().unwrap(),
                "--at",
                "0,0",
                "40,0",
                "0,40",
                "40,40",
            ],
            &nominal.profile,
        );
        let p = cell_json(&["payload", "--out", tool.to_str().unwrap()], &nominal.profile);
        (f, p)
    };
    let (f, p) = taught;
    eprintln!(
        "taught origin {} rpy {}; payload {} kg at {}",
        f["origin_m"], f["rpy_rad"], p["mass_kg"], p["com_m"]
    );
    let com = &p["com_m"];

    // The run with the true frame and payload: the profile says them.
    let tdir = tempfile::tempdir().unwrap();
    let true_extra = format!(
        "[arm] work_rpy_rad = [0.0, {PITCH_RAD}, 0.0]\n[arm.tool] mass_kg = {}\n[arm.tool] com_m = [{}]",
        PAYLOAD[0],
        list(&PAYLOAD[1..])
    );
    let with_truth = Cell::new(tdir.path(), Arm::Arcs, "", &true_extra);
    let want = with_truth.run_emulated_on(task, &[], &["--payload", payload.as_str()]);

    // The run with what was taught: the frame file 10 mm up, the identified tool.
    let udir = tempfile::tempdir().unwrap();
    let used_extra = format!(
        "[arm] work_frame = {:?}\n[arm] work_frame_offset_m = 0.01\n[arm.tool] mass_kg = {}\n[arm.tool] com_m = [{}, {}, {}]",
        frame.to_str().unwrap(),
        p["mass_kg"],
        com[0],
        com[1],
        com[2]
    );
    let with_taught = Cell::new(udir.path(), Arm::Arcs, "", &used_extra);
    let got = with_taught.run_emulated_on(task, &[], &truth);

    print_passes(Arm::Arcs, "line-tilted.toml, true / taught", &want, &got);
    assert_same_passes(Arm::Arcs, task, &want, &got);
    let end = got.cycles.last().map(|c| c.task);
    assert_eq!(end, Some(saac_console::cycle::TaskState::Done));
}
