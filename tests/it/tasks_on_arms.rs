//! Every shipped task on every emulated arm, headless against `saac emulate`, beside the
//! same profile on the simulator in process: the ARCS cabinet with an RDT sensor, CiA 402
//! joints with their F/T node, AUBO's joint registers with an RDT sensor. Per pass the mean
//! and max |e_f| are within 5 % (or 0.005 N) of the simulator's, the contact losses are the
//! same (with an RDT sensor, whose noise is a draw of its own in every record: within the
//! simulator's range over seeds 1-5, widened by 10 %), the tool tip's lateral path, by the
//! FK of the logged joints, stays within 0.5 mm of the task's path, and the task ends home
//! (Done). The figures go to stderr for docs/tasks.md.

use crate::common_arms;

use common_arms::*;
use saac_console::cycle::TaskState;

/// One test per arm and shipped task (`TASKS`' order), so that the real-time ones share
/// the binary's real-time slots with the rest rather than run one long test.
macro_rules! tasks_on {
    ($arm:ident: $($name:ident = $k:expr),+ $(,)?) => {
        $(
            #[test]
            fn $name() {
                task_on(Arm::$arm, &TASKS[$k]);
            }
        )+
    };
}

tasks_on!(Cia402:
    line_soft_patch_on_the_cia402_joints_matches_the_simulator = 0,
    line_step_edge_on_the_cia402_joints_matches_the_simulator = 1,
    line_tilted_on_the_cia402_joints_matches_the_simulator = 2,
    line_wavy_on_the_cia402_joints_matches_the_simulator = 3,
    raster_soft_patch_on_the_cia402_joints_matches_the_simulator = 4,
);
tasks_on!(ArcsRdt:
    line_soft_patch_on_the_arcs_cabinet_with_rdt_matches_the_simulator = 0,
    line_step_edge_on_the_arcs_cabinet_with_rdt_matches_the_simulator = 1,
    line_tilted_on_the_arcs_cabinet_with_rdt_matches_the_simulator = 2,
    line_wavy_on_the_arcs_cabinet_with_rdt_matches_the_simulator = 3,
    raster_soft_patch_on_the_arcs_cabinet_with_rdt_matches_the_simulator = 4,
);
tasks_on!(AuboRdt:
    line_soft_patch_on_aubos_joint_registers_with_rdt_matches_the_simulator = 0,
    line_step_edge_on_aubos_joint_registers_with_rdt_matches_the_simulator = 1,
    line_tilted_on_aubos_joint_registers_with_rdt_matches_the_simulator = 2,
    line_wavy_on_aubos_joint_registers_with_rdt_matches_the_simulator = 3,
    raster_soft_patch_on_aubos_joint_registers_with_rdt_matches_the_simulator = 4,
);

/// Every task of `TASKS` has its three tests above.
#[test]
fn the_shipped_tasks_are_the_five_tested() {
    let mut shipped: Vec<String> = std::fs::read_dir(profiles().join("tasks"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    shipped.sort();
    let tested: Vec<&str> = TASKS.iter().map(|t| t.file).collect();
    assert_eq!(shipped, tested, "a shipped task without its tests on the arms");
}

/// `line-tilted` on a part pitched 10° (the work frame turned, the emulator's part with
/// it): the tool is held normal to it (its axis within 0.1° of the part's normal
/// throughout, by the FK of the measured joints), through the same IK, and the pass's
/// figures are the level part's within 5 %.
#[test]
fn a_part_pitched_10_degrees_is_polished_with_the_tool_normal_to_it() {
    let _slot = crate::realtime::slot();
    let task = "line-tilted.toml";
    let runs = ["", "[arm] work_rpy_rad = [0.0, 0.17453292519943295, 0.0]"].map(|extra| {
        let dir = tempfile::tempdir().unwrap();
        let cell = Cell::new(dir.path(), Arm::Arcs, "tilted-plate.toml", extra);
        let r = cell.run_emulated(task);
        (dir, r)
    });
    let (level, tilted) = (&runs[0].1, &runs[1].1);
    print_passes(Arm::Arcs, "line-tilted.toml, level / pitched 10°", level, tilted);
    assert_same_passes(Arm::Arcs, task, level, tilted);
    assert_tip_on_the_path(Arm::Arcs, task, tilted, 0.5e-3);
    let worst = tilted.cycles.iter().map(|c| c.tilt_rad).fold(0.0f64, |a, t| {
        assert!(t.is_finite(), "a period without the tool's tilt");
        a.max(t)
    });
    eprintln!(
        "pitched 10°: the tool axis at most {:.4}° off the part's normal",
        worst.to_degrees()
    );
    assert!(
        worst.to_degrees() < 0.1,
        "the tool axis {:.3}° off the normal",
        worst.to_degrees()
    );
    // It really was tilted: by the FK of its measured joints, the tool axis is 10° off
    // the base's vertical throughout (the level run's: 0°).
    let arm = saac_console::arm::kinematics::Arm::aubo_i5([0.0, 0.0, 0.12], 3.0543, 0.02);
    let off_vertical_deg = |c: &saac_console::cycle::Cycle| {
        let q = [c.q1_rad, c.q2_rad, c.q3_rad, c.q4_rad, c.q5_rad, c.q6_rad];
        let axis = arm.tcp(&q).rotation * nalgebra::Vector3::z();
        axis.angle(&-nalgebra::Vector3::z()).to_degrees()
    };
    for (run, want) in [(level, 0.0), (tilted, 10.0)] {
        for c in &run.cycles {
            let d = off_vertical_deg(c);
            assert!(
                (d - want).abs() < 0.1,
                "period {}: the tool {d:.3}° off vertical, want {want}°",
                c.n
            );
        }
    }
}

fn task_on(arm: Arm, task: &ShippedTask) {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let cell = Cell::new(dir.path(), arm, task.surface_of, "");
    let sim = cell.run_on_the_simulator(task.file);
    let on_arm = cell.run_emulated(task.file);
    print_passes(arm, task.file, &sim, &on_arm);
    // Home at the end: the lift-off and the way back ran on the arm too.
    let end = on_arm.cycles.last().map(|c| c.task);
    assert_eq!(
        end,
        Some(TaskState::Done),
        "{arm:?} {}: the task's end",
        task.file
    );
    if arm.realtime() {
        // The RDT sensor draws fresh noise in every record: the simulator's spread
        // over seeds 1-5 is the measure.
        let mut sims = vec![sim];
        sims.extend((2..=5).map(|seed| cell.run_on_the_simulator_seeded(task.file, seed)));
        assert_passes_within_seeds(arm, task.file, &sims, &on_arm);
    } else {
        assert_same_passes(arm, task.file, &sim, &on_arm);
    }
    assert_tip_on_the_path(arm, task.file, &on_arm, 0.5e-3);
}

/// The joint targets of the periods in `states`, in order.
fn targets(cycles: &[saac_console::cycle::Cycle], states: &[TaskState]) -> Vec<[f64; 6]> {
    cycles
        .iter()
        .filter(|c| states.contains(&c.task))
        .map(|c| {
            [
                c.q1_cmd_rad,
                c.q2_cmd_rad,
                c.q3_cmd_rad,
                c.q4_cmd_rad,
                c.q5_cmd_rad,
                c.q6_cmd_rad,
            ]
        })
        .collect()
}

/// The largest |k-th difference| / T^k of each joint over `q` (k = 1, 2, 3: speed,
/// acceleration, jerk).
fn peak(q: &[[f64; 6]], k: usize, t_s: f64) -> f64 {
    let mut m: f64 = 0.0;
    for j in 0..6 {
        let mut d: Vec<f64> = q.iter().map(|x| x[j]).collect();
        for _ in 0..k {
            d = d.windows(2).map(|w| w[1] - w[0]).collect();
        }
        for v in d {
            m = m.max(v.abs() / t_s.powi(k as i32));
        }
    }
    m
}

/// A transit of 80 mm (`line-tilted` run backwards: its path starts where a forward run
/// ends) on the emulated cabinet: the joint targets never step by more than the joints'
/// transit speed × a period, and their peak speed, acceleration and jerk (finite
/// differences of the logged targets) stay within `[transit]`'s. A Space (hold) in its
/// cruise stops it within the jerk-limited stopping distance, v (v/a + a/j) / 2 for a stop
/// from the cruise speed, with no jump; Start goes on from there.
#[test]
fn transits_keep_the_joint_limits_and_a_hold_stops_one_within_its_stopping_distance() {
    use saac_console::cycle::Mode;
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(profiles().join("tasks/line-tilted.toml"))
        .unwrap()
        .replace("from_m = [0.0, 0.0]", "from_m = [0.08, 0.0]")
        .replace("to_m = [0.08, 0.0]", "to_m = [0.0, 0.0]");
    let task = dir.path().join("backwards.toml");
    std::fs::write(&task, text).unwrap();
    let cell = Cell::new(dir.path(), Arm::Arcs, "tilted-plate.toml", "");
    let p = saac_console::profile::load(&cell.profile).unwrap().0;
    let route = saac_console::cell::preflight::check(&p, &saac_console::task::load(&task).unwrap()).unwrap();
    let (v, a, j) = (
        route.limits.speed_m_per_s,
        route.limits.accel_m_per_s2,
        route.limits.jerk_m_per_s3,
    );
    let t = &p.transit;
    let period = p.control.period_s;

    let plain = cell.run_emulated(task.to_str().unwrap());
    let q = targets(&plain.cycles, &[TaskState::Transit]);
    assert!(q.len() > 200, "{} periods of transit", q.len());
    let (sp, ac, je) = (peak(&q, 1, period), peak(&q, 2, period), peak(&q, 3, period));
    eprintln!(
        "transit: the tool at {v} m/s, {a} m/s², {j} m/s³; joints peak {sp:.4} rad/s ({}), {ac:.4} rad/s² ({}), {je:.4} rad/s³ ({})",
        t.joint_speed_rad_per_s, t.joint_accel_rad_per_s2, t.joint_jerk_rad_per_s3
    );
    assert!(sp <= t.joint_speed_rad_per_s, "joint speed {sp}");
    assert!(ac <= t.joint_accel_rad_per_s2, "joint acceleration {ac}");
    assert!(je <= t.joint_jerk_rad_per_s3, "joint jerk {je}");
    // The lift-off and the way home: one transit too.
    let back = targets(&plain.cycles, &[TaskState::Lift, TaskState::Return]);
    eprintln!(
        "lift-off and home: joints peak {:.4} rad/s, {:.4} rad/s², {:.4} rad/s³",
        peak(&back, 1, period),
        peak(&back, 2, period),
        peak(&back, 3, period)
    );
    assert!(peak(&back, 1, period) <= t.joint_speed_rad_per_s);
    assert!(peak(&back, 2, period) <= t.joint_accel_rad_per_s2);
    assert!(peak(&back, 3, period) <= t.joint_jerk_rad_per_s3);

    // Held in its cruise: at least a period at the cruise speed before and after.
    let moving: Vec<_> = plain
        .cycles
        .iter()
        .filter(|c| c.task == TaskState::Transit)
        .collect();
    let cruise = moving
        .windows(3)
        .position(|w| {
            ((w[1].lateral_x_m - w[0].lateral_x_m).abs() / period - v).abs() < 1e-9
                && ((w[2].lateral_x_m - w[1].lateral_x_m).abs() / period - v).abs() < 1e-9
        })
        .map(|i| moving[i + 1].t_s + 0.1)
        .expect("the transit reaches its cruise");
    let held = cell.run_emulated_with(
        task.to_str().unwrap(),
        &[format!("{cruise}:hold"), format!("{}:start", cruise + 2.0)],
    );
    let k = held
        .cycles
        .iter()
        .position(|c| c.mode == Mode::Hold)
        .expect("held");
    let x0 = held.cycles[k].lateral_x_m;
    let rest = held.cycles[k..]
        .iter()
        .take_while(|c| c.mode == Mode::Hold)
        .last()
        .unwrap();
    let stopped_m = (rest.lateral_x_m - x0).abs();
    let predicted_m = v * (v / a + a / j) / 2.0;
    eprintln!(
        "transit held in its cruise: stopped in {:.3} mm, the stopping distance {:.3} mm",
        stopped_m * 1e3,
        predicted_m * 1e3
    );
    assert!(
        stopped_m <= predicted_m + v * period,
        "{stopped_m} m past the hold, {predicted_m} m predicted"
    );
    assert!(
        stopped_m >= predicted_m - 2.0 * v * period,
        "stopped short: {stopped_m} m of {predicted_m} m"
    );
    // No jump: every lateral step within the cruise speed × a period, before, in and after
    // the hold; the task went on to its end after the Start.
    for w in held.cycles.windows(2) {
        let d = (w[1].lateral_x_m - w[0].lateral_x_m).hypot(w[1].lateral_y_m - w[0].lateral_y_m);
        assert!(d <= v * period + 1e-12, "lateral step {d} m at period {}", w[1].n);
    }
    let q = targets(&held.cycles, &[TaskState::Transit]);
    assert!(peak(&q, 1, period) <= t.joint_speed_rad_per_s);
    assert_eq!(held.cycles.last().unwrap().task, TaskState::Done);
}
