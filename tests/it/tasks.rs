//! Polishing tasks closed-loop on the simulator: the shipped tasks complete without losing
//! contact, SAAC keeps the force error smaller than AAC, the path never jumps, it pauses
//! when contact is lost and resumes at the same point, and an abort retracts.

use std::path::{Path, PathBuf};

use saac_console::cycle::{ControllerKind, Cycle, Mode, TaskState};
use saac_console::engine::command::parse_command;
use saac_console::headless;
use saac_console::log::read_log;
use saac_console::metrics::Metrics;
use saac_console::pacer::Pace;
use saac_console::run_setup::{self, LogChoice, Options};

fn profiles() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
}

fn run(profile: &Path, controller: ControllerKind, commands: &[&str]) -> (Metrics, Vec<Cycle>) {
    run_task(profile, None, controller, commands)
}

/// A shipped task file with some of its text replaced, in `dir`.
fn edited_task(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(profiles().join("tasks").join(name)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{name} has no {from:?}");
        text = text.replace(from, to);
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A shipped task, edited, run with SAAC on the soft-patch simulator.
fn run_edited_task(name: &str, edits: &[(&str, &str)], commands: &[&str]) -> (Metrics, Vec<Cycle>) {
    let dir = tempfile::tempdir().unwrap();
    let task = edited_task(dir.path(), name, edits);
    let profile = profiles().join("soft-patch.toml");
    run_task(&profile, Some(&task), ControllerKind::Saac, commands)
}

/// A shipped profile, edited (its task named by an absolute path, since the copy is
/// elsewhere), then `extra` appended, in `dir`.
fn edited_profile(dir: &Path, name: &str, edits: &[(&str, &str)], extra: &str) -> PathBuf {
    let tasks = profiles().join("tasks");
    let mut text = std::fs::read_to_string(profiles().join(name))
        .unwrap()
        .replace("task = \"tasks/", &format!("task = \"{}/", tasks.display()));
    for (from, to) in edits {
        assert!(text.contains(from), "{name} has no {from:?}");
        text = text.replace(from, to);
    }
    let p = dir.join(name);
    std::fs::write(&p, text + extra).unwrap();
    p
}

fn run_task(
    profile: &Path,
    task: Option<&Path>,
    controller: ControllerKind,
    commands: &[&str],
) -> (Metrics, Vec<Cycle>) {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("task.mcap");
    let opts = Options {
        profile_path: profile.to_path_buf(),
        controller: Some(controller),
        duration_s: None,
        pace: Pace::Fast,
        log: LogChoice::File(log.clone()),
        script: commands.iter().map(|c| parse_command(c).unwrap()).collect(),
        window_s: None,
        task_path: task.map(Path::to_path_buf),
    };
    let (p, text) = run_setup::resolve_profile(&opts).unwrap();
    let r = headless::run(&opts, p, &text).unwrap();
    (r.report.metrics, read_log(&log, false).unwrap().cycles)
}

/// The profiles' `[transit]` speed (the default): the tool's fastest in free space.
const TRANSIT_M_PER_S: f64 = 0.05;

fn in_transit(c: &Cycle) -> bool {
    matches!(c.task, TaskState::Transit | TaskState::Return)
}

fn assert_path_never_jumps(cycles: &[Cycle], feed_m_per_s: f64, period_s: f64) {
    for w in cycles.windows(2) {
        let d = (w[1].lateral_x_m - w[0].lateral_x_m).hypot(w[1].lateral_y_m - w[0].lateral_y_m);
        // In free space the tool moves at the transit's speed; on the part, at the feed.
        let v = if in_transit(&w[0]) || in_transit(&w[1]) {
            TRANSIT_M_PER_S
        } else {
            feed_m_per_s
        };
        assert!(
            d <= v * period_s + 1e-12,
            "lateral jump of {d} m at period {}",
            w[1].n
        );
        assert!(
            (w[1].f_d_n - w[0].f_d_n).abs() <= 20.0 * period_s + 1e-9,
            "f_d jump at period {}",
            w[1].n
        );
        // The tool axis too: never faster than the profiles' v_max = 0.05 m/s.
        assert!(
            (w[1].x_c_m - w[0].x_c_m).abs() <= 0.05 * period_s + 1e-9,
            "x_c jump at period {}",
            w[1].n
        );
    }
}

#[test]
fn every_shipped_task_file_loads() {
    let mut n = 0;
    for e in std::fs::read_dir(profiles().join("tasks")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            saac_console::task::load(&p).unwrap();
            n += 1;
        }
    }
    assert!(n >= 2);
}

#[test]
fn saac_tracks_better_than_aac_over_the_soft_patch_and_the_waves_and_neither_loses_contact() {
    for profile in ["soft-patch.toml", "wavy-plate.toml"] {
        let (saac, cs) = run(&profiles().join(profile), ControllerKind::Saac, &[]);
        let (aac, ca) = run(&profiles().join(profile), ControllerKind::Aac, &[]);
        for (m, c, name) in [(&saac, &cs, "saac"), (&aac, &ca, "aac")] {
            assert!(m.faults.is_empty(), "{profile} {name}: {:?}", m.faults);
            assert!(!m.passes.is_empty(), "{profile} {name}: no pass ran");
            assert!(
                m.passes.iter().all(|p| p.contact_losses == 0),
                "{profile} {name}: contact lost"
            );
            assert!(
                c.iter().any(|x| x.task == TaskState::Done),
                "{profile} {name}: never finished"
            );
            assert_path_never_jumps(c, 0.01, 0.005);
        }
        assert_eq!(saac.passes.len(), aac.passes.len());
        // Over the whole path, by time spent in each pass.
        let mean = |m: &Metrics| {
            let t: f64 = m.passes.iter().map(|p| p.duration_s).sum();
            m.passes
                .iter()
                .map(|p| p.mean_abs_error_n * p.duration_s)
                .sum::<f64>()
                / t
        };
        assert!(
            mean(&saac) < mean(&aac),
            "{profile}: mean |e_f| SAAC {} vs AAC {}",
            mean(&saac),
            mean(&aac)
        );
        // Pass by pass, both the mean and the largest error; except the largest error of the
        // pass leaving the soft patch, the ~10 N edge transient neither law follows, where
        // SAAC's (on the estimate's quiet ė_f, which wins it the noisy S1: saac_beats_aac.rs)
        // may be up to 10 % above AAC's: 10.59 against 10.00 N today.
        for (s, a) in saac.passes.iter().zip(&aac.passes) {
            let edge = a.max_abs_error_n > 5.0;
            let max_ok = if edge {
                s.max_abs_error_n < 1.1 * a.max_abs_error_n
            } else {
                s.max_abs_error_n < a.max_abs_error_n
            };
            assert!(
                s.mean_abs_error_n < a.mean_abs_error_n && max_ok,
                "{profile} pass {}: mean {} vs {}, max {} vs {}",
                s.pass,
                s.mean_abs_error_n,
                a.mean_abs_error_n,
                s.max_abs_error_n,
                a.max_abs_error_n
            );
        }
    }
}

#[test]
fn the_path_waits_for_the_settling_time_in_tracking() {
    // The raster's approach.settle_s = 1.0: the path moves in the first period after 200
    // periods (1 s) of unbroken TRACKING, not before (the task steps before the force
    // loop, on the phase the last period ended in); until then the tool stays put.
    let (_, c) = run(&profiles().join("soft-patch.toml"), ControllerKind::Saac, &[]);
    let go = c.iter().position(|x| x.task == TaskState::Running).unwrap();
    let tracked_from = c[..=go]
        .iter()
        .rposition(|x| x.phase != saac_console::cycle::Phase::Tracking)
        .map_or(0, |i| i + 1);
    assert_eq!(
        go - tracked_from,
        200,
        "TRACKING from period {tracked_from}, path from {go}"
    );
    assert!(c[..go]
        .iter()
        .all(|x| x.task == TaskState::Approach && x.lateral_x_m == 0.0));
}

#[test]
fn the_path_pauses_while_contact_is_lost_and_resumes_at_the_same_point() {
    // A step edge 15 mm down (deeper than the 7 mm the pad and plate give at 10 N) at
    // x = 30 mm: the surface falls away under the tool.
    let dir = tempfile::tempdir().unwrap();
    let wavy = "kind = \"wavy\"\n\
                amplitude_m = 0.001           # height of the waves, m (±)\n\
                wavelength_m = 0.04           # wavelength along x, m";
    let edge = "kind = \"step_edge\"\nedge_x_m = 0.03\nheight_m = -0.015\nblend_m = 0.0";
    let prof = edited_profile(dir.path(), "wavy-plate.toml", &[(wavy, edge)], "");
    let (_, c) = run(&prof, ControllerKind::Saac, &[]);
    let first_pause = c
        .iter()
        .position(|x| x.task == TaskState::Paused)
        .expect("the task paused");
    let resumed = first_pause
        + c[first_pause..]
            .iter()
            .position(|x| x.task == TaskState::Running)
            .expect("it resumed");
    // Stopped where it lost contact (just past the edge) and started again from there.
    let stop_at = (c[first_pause].lateral_x_m, c[first_pause].lateral_y_m);
    for x in &c[first_pause..resumed] {
        assert!(
            (x.lateral_x_m - stop_at.0).abs() < 0.01 * 0.005 * 60.0,
            "drifted while paused at period {}",
            x.n
        );
    }
    assert!(
        c[first_pause].lateral_x_m > 0.03 && c[first_pause].lateral_x_m < 0.035,
        "{}",
        c[first_pause].lateral_x_m
    );
    assert!(
        c.iter().any(|x| x.task == TaskState::Done),
        "it finished after the pause"
    );
    assert_path_never_jumps(&c, 0.01, 0.005);
    // Off the part the tool comes down again as in the approach: at its 0.03 m/s at
    // most, and the path waits for the task's settle_s = 1 s of TRACKING again.
    for w in c[first_pause..resumed].windows(2) {
        let v = (w[1].x_c_m - w[0].x_c_m).abs() / 0.005;
        assert!(v <= 0.03 + 1e-9, "{v} m/s at period {}", w[1].n);
    }
    let tracked_from = c[..resumed]
        .iter()
        .rposition(|x| x.phase != saac_console::cycle::Phase::Tracking)
        .map_or(0, |i| i + 1);
    assert_eq!(resumed - tracked_from, 200, "resumed before it settled again");
}

#[test]
fn a_repeated_path_travels_back_to_its_start_and_never_jumps() {
    let (m, c) = run_edited_task("raster-soft-patch.toml", &[("repeat = 1 ", "repeat = 2 ")], &[]);
    // 3 lines twice, no contact lost, and done.
    let passes: Vec<u32> = m.passes.iter().map(|p| p.pass).collect();
    assert_eq!(passes, [1, 2, 3, 4, 5, 6]);
    assert!(m.passes.iter().all(|p| p.contact_losses == 0));
    assert!(c.iter().any(|x| x.task == TaskState::Done));
    // The raster ends at (60, 20) mm and starts at (0, 0): between the runs the tool
    // travels back, in contact, at the feed.
    let back = c
        .iter()
        .filter(|x| {
            x.task == TaskState::Running && x.pass == 0 && x.lateral_y_m < 0.0199 && x.lateral_y_m > 0.0001
        })
        .count();
    assert!(back > 100, "{back} periods on the way back");
    assert_path_never_jumps(&c, 0.01, 0.005);
}

#[test]
fn a_hold_in_the_dwell_stops_it_and_the_task_never_overrides_the_hold() {
    let run = |commands: &[String]| {
        let commands: Vec<&str> = commands.iter().map(String::as_str).collect();
        run_edited_task(
            "line-soft-patch.toml",
            &[("dwell_s = 0.3 ", "dwell_s = 3.0 ")],
            &commands,
        )
        .1
    };
    let plain = run(&[]);
    let dwell_s = plain.iter().find(|x| x.task == TaskState::Dwell).unwrap().t_s;
    let hold_s = dwell_s + 0.1;
    let held = run(&[format!("{hold_s}:hold")]);
    let dwell = held.iter().position(|x| x.task == TaskState::Dwell).unwrap();
    assert!(
        held[dwell].t_s < hold_s,
        "the dwell began at {} s",
        held[dwell].t_s
    );
    // Held in the dwell, to the end of the run: no lift-off, no retract.
    let after: Vec<_> = held.iter().filter(|x| x.t_s > hold_s + 0.02).collect();
    assert!(after
        .iter()
        .all(|x| x.mode == Mode::Hold && x.task == TaskState::Dwell));
    // Released after 2 s, the dwell goes on from where it stopped: it lifts 2 s late.
    let go = run(&[format!("{hold_s}:hold"), format!("{}:start", hold_s + 2.0)]);
    let lift = |c: &[Cycle]| c.iter().find(|x| x.task == TaskState::Lift).unwrap().t_s;
    let late_s = lift(&go) - lift(&plain);
    assert!((late_s - 2.0).abs() < 0.05, "lifted {late_s} s late");
}

#[test]
fn a_slow_approach_from_high_up_is_held_to_its_speed_and_is_no_fault() {
    // 40 mm above the start at 0.01 m/s: about 5 s clamped at the approach's own speed,
    // longer than the 2 s of clamping (limit_hits_to_hold) that holds a law pushing
    // against the limits.
    let (m, c) = run_edited_task(
        "line-soft-patch.toml",
        &[
            ("start_height_m = 0.0 ", "start_height_m = 0.04"),
            ("speed_max_m_per_s = 0.03", "speed_max_m_per_s = 0.01"),
        ],
        &[],
    );
    assert!(m.faults.is_empty(), "{:?}", m.faults);
    assert!(c.iter().any(|x| x.task == TaskState::Done));
    let approach: Vec<_> = c.iter().filter(|x| x.task == TaskState::Approach).collect();
    assert!(approach.len() as f64 * 0.005 > 4.0);
    for w in approach.windows(2) {
        assert!((w[1].x_c_m - w[0].x_c_m).abs() <= 0.01 * 0.005 + 1e-12);
    }
}

#[test]
fn a_task_the_profile_cannot_run_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "[[0.0, 8.0], [0.01, 10.0]]",
            "[[0.0, 8.0], [0.01, 100.0]]",
            "force.points[1] = 100 N: must be below the profile's limits.force_max_n = 40 N",
        ),
        (
            "[[0.0, 8.0], [0.01, 10.0]]",
            "[[0.0, 0.1]]",
            "force.points[0] = 0.1 N: must exceed the profile's phase.contact_n = 0.5 N",
        ),
    ];
    for (from, to, want) in cases {
        let task = edited_task(dir.path(), "line-soft-patch.toml", &[(from, to)]);
        let t = saac_console::task::load(&task).unwrap();
        let (mut p, _) = saac_console::profile::load(&profiles().join("soft-patch.toml")).unwrap();
        let Err(err) = run_setup::prepare_task(&mut p, &t) else {
            panic!("not refused: {want}");
        };
        let err = err.to_string();
        assert!(err.contains(want), "{err}");
    }
    // A task's run lasts as long as its task: a --duration (or --window) is refused.
    let (p, _) = saac_console::profile::load(&profiles().join("soft-patch.toml")).unwrap();
    let opts = Options {
        profile_path: profiles().join("soft-patch.toml"),
        controller: None,
        duration_s: Some(5.0),
        pace: Pace::Fast,
        log: LogChoice::Off,
        script: vec![],
        window_s: None,
        task_path: None,
    };
    let Err(err) = run_setup::check_task(&opts, &p) else {
        panic!("a --duration with a task was not refused");
    };
    let err = err.to_string();
    assert!(err.contains("--duration and --window do not apply"), "{err}");
}

#[test]
fn an_operator_pause_holds_the_path_and_abort_retracts() {
    let (_, c) = run(
        &profiles().join("wavy-plate.toml"),
        ControllerKind::Saac,
        &["6:pause", "8:resume", "10:abort"],
    );
    let at = |t: f64| c.iter().find(|x| x.t_s >= t).unwrap();
    // Paused at 6 s: the path brakes (0.01 m/s at 0.05 m/s² takes 0.2 s) and stays.
    let (a, b) = (at(6.5), at(7.9));
    assert_eq!((a.task, b.task), (TaskState::Paused, TaskState::Paused));
    assert_eq!(a.lateral_x_m, b.lateral_x_m);
    assert_eq!(at(8.5).task, TaskState::Running);
    assert!(at(8.5).lateral_x_m > b.lateral_x_m);
    // The abort lifts off along the normal (a transit: the force loop idles), then the
    // tool goes home.
    let ab = at(10.1);
    assert_eq!((ab.task, ab.mode), (TaskState::Lift, Mode::Idle));
    assert_eq!(
        ab.lateral_x_m,
        at(10.0).lateral_x_m,
        "the lift-off is along the normal"
    );
    assert!(c.iter().any(|x| x.task == TaskState::Return));
    // Pause, resume and abort move no set-point by a step.
    assert_path_never_jumps(&c, 0.01, 0.005);
    let last = c.last().unwrap();
    assert_eq!(last.task, TaskState::Aborted);
    assert!(
        last.x_c_m.abs() < 1e-9 && last.lateral_x_m.abs() < 1e-9 && last.lateral_y_m.abs() < 1e-9,
        "the run ends home at the start, x_c = {}, lateral ({}, {})",
        last.x_c_m,
        last.lateral_x_m,
        last.lateral_y_m
    );
}

#[test]
fn bad_task_files_are_refused_with_one_line_naming_the_key() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_tasks");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        n += 1;
        let want = std::fs::read_to_string(p.with_extension("expect")).unwrap();
        let err = saac_console::task::load(&p).expect_err(&p.display().to_string());
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with(&p.display().to_string()), "{err}");
        assert!(
            err.contains(want.trim()),
            "{}: {err:?} lacks {:?}",
            p.display(),
            want.trim()
        );
    }
    assert!(n >= 15);
}

#[test]
fn a_fault_on_the_path_stops_the_path_within_its_braking_distance_and_retracts() {
    // A 50 N spike (over the 40 N limit) at 5 s, in the middle of the raster's first line.
    let dir = tempfile::tempdir().unwrap();
    let spike = "\n[[sim.fault]]\nkind = \"spike\"\nat = 5.0\nduration = 0.05\nvalue = 50.0\n";
    let prof = edited_profile(dir.path(), "soft-patch.toml", &[], spike);
    let (m, c) = run(&prof, ControllerKind::Saac, &[]);
    assert_eq!(m.faults[0].fault, "force_limit", "{:?}", m.faults);
    let hit = c.iter().position(|x| x.mode == Mode::Retract).unwrap();
    assert!((c[hit].t_s - 5.0).abs() < 0.02, "retract at {} s", c[hit].t_s);
    // From the fault on, the path is paused, and the tool stops sideways within the
    // feed's braking distance, 0.01²/(2·0.05) = 1 mm, and stays there.
    assert!(c[hit + 1..].iter().all(|x| x.task == TaskState::Paused));
    let at = (c[hit].lateral_x_m, c[hit].lateral_y_m);
    let stop = c.last().unwrap();
    let slid = (stop.lateral_x_m - at.0).hypot(stop.lateral_y_m - at.1);
    assert!(slid <= 0.001 + 1e-9, "slid {slid} m after the fault");
    assert!(
        stop.x_c_m >= 0.05 - 1e-9,
        "not back at the safe height: {}",
        stop.x_c_m
    );
    assert_path_never_jumps(&c, 0.01, 0.005);
}

#[test]
fn a_schedule_over_time_sets_the_force_by_the_time_on_the_path() {
    // 8 N ramping to 12 N over the first 2 s the path moves, then held.
    let (_, c) = run_edited_task(
        "line-soft-patch.toml",
        &[
            ("along = \"distance\"", "along = \"time\""),
            ("[[0.0, 8.0], [0.01, 10.0]]", "[[0.0, 8.0], [2.0, 12.0]]"),
        ],
        &[],
    );
    let go = c.iter().position(|x| x.task == TaskState::Running).unwrap();
    // The time on the path is the periods it has moved; the core ramps f_d at most
    // 20 N/s, faster than this 2 N/s, so f_d is the schedule's value a period late.
    let mut moved = 0;
    for x in &c[go..] {
        if x.task != TaskState::Running {
            break;
        }
        moved += 1;
        let t_s = (moved - 1) as f64 * 0.005;
        let want = if t_s < 2.0 { 8.0 + 2.0 * t_s } else { 12.0 };
        assert!(
            (x.f_d_n - want).abs() <= 0.011,
            "f_d {} N at {t_s} s on the path, want {want}",
            x.f_d_n
        );
    }
    assert!(
        moved as f64 * 0.005 > 2.5,
        "the path took {} s",
        moved as f64 * 0.005
    );
}

#[test]
fn the_tilted_plate_and_the_step_edge_examples_run_to_the_end() {
    // Up a 1:20 slope: no contact lost, and SAAC follows the rising surface more closely.
    let tilted = profiles().join("tilted-plate.toml");
    let (saac, c) = run(&tilted, ControllerKind::Saac, &[]);
    let (aac, _) = run(&tilted, ControllerKind::Aac, &[]);
    assert!(c.iter().any(|x| x.task == TaskState::Done));
    let (s, a) = (&saac.passes[0], &aac.passes[0]);
    assert_eq!((s.contact_losses, a.contact_losses), (0, 0));
    assert!(s.mean_abs_error_n < a.mean_abs_error_n && s.max_abs_error_n < a.max_abs_error_n);
    assert_path_never_jumps(&c, 0.01, 0.005);
    // Over a 15 mm step down: contact is lost once, the path waits, and the task ends.
    // The drop is deeper than the 7 mm the pad and springs give at 10 N, so every law
    // loses contact there and its largest error is f_d less the sensor's noise: the max
    // compares noise, not laws. The mean over the pass is SAAC's to win.
    let mut means = Vec::new();
    for law in [ControllerKind::Saac, ControllerKind::Aac] {
        let (m, c) = run(&profiles().join("step-edge.toml"), law, &[]);
        assert_eq!(m.passes.len(), 1);
        assert_eq!(m.passes[0].contact_losses, 1, "{law}");
        assert!(m.passes[0].max_abs_error_n > 10.0 - 0.1, "{law}");
        assert!(m.faults.is_empty(), "{law}: {:?}", m.faults);
        assert!(c.iter().any(|x| x.task == TaskState::Done), "{law}");
        assert_path_never_jumps(&c, 0.01, 0.005);
        means.push(m.passes[0].mean_abs_error_n);
    }
    assert!(
        means[0] < means[1],
        "step edge: mean |e_f| SAAC {} vs AAC {}",
        means[0],
        means[1]
    );
}
