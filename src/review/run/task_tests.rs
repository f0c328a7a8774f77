//! A task run's review through `Finished::of`, on a hand-built log: here, under the run
//! that computes it, so that `review::task` needs nothing of `review::run`.

use super::Finished;
use crate::cycle::{Cycle, Phase, TaskState};
use crate::log::{LogContents, RunMeta};

/// A 20 mm line along x: 21 × 1 cells of 1 mm, centred on 0, 1, … 20 mm.
const LINE: &str = r#"
name = "line-20"
[approach]
start_height_m = 0.0
speed_max_m_per_s = 0.03
[force]
along = "distance"
shape = "step"
points = [[0.0, 10.0]]
[path]
kind = "line"
from_m = [0.0, 0.0]
to_m = [0.02, 0.0]
feed_m_per_s = 0.01
accel_max_m_per_s2 = 0.05
[finish]
dwell_s = 0.5
repeat = 1
"#;

/// f_d 10 N throughout; (task, pass, phase, x mm, y mm, f_e N) each period of 5 ms.
fn hand_log(task_toml: Option<&str>) -> LogContents {
    use Phase::{Contact, Free, Tracking};
    use TaskState::{Approach, Dwell, Lift, Paused, Running};
    let rows = [
        (Approach, 0, Contact, 0.0, 0.0, 5.0),  // coming down: not on the path
        (Running, 1, Tracking, 0.2, 0.0, 9.0),  // |e| 1, cell 0
        (Running, 1, Tracking, 0.4, 0.1, 12.0), // |e| 2, cell 0
        (Running, 1, Free, 10.3, 0.0, 0.0),     // contact lost: |e| 10, off the map
        (Paused, 1, Contact, 10.3, 0.0, 10.5),  // |e| 0.5, cell 10
        (Dwell, 0, Tracking, 20.0, 0.0, 10.0),  // |e| 0 at the far end, cell 20
        (Running, 2, Tracking, 20.0, 0.0, 7.0), // pass 2: |e| 3, cell 20
        (Lift, 0, Contact, 20.0, 0.0, 1.0),     // lifting: not on the path
    ];
    let cycles: Vec<Cycle> = rows
        .iter()
        .enumerate()
        .map(|(i, &(task, pass, phase, x, y, f_e))| Cycle {
            n: i as u64,
            t_s: i as f64 * 0.005,
            task,
            pass,
            phase,
            lateral_x_m: x * 1e-3,
            lateral_y_m: y * 1e-3,
            f_d_n: 10.0,
            f_e_n: f_e,
            ..Cycle::default()
        })
        .collect();
    let meta = RunMeta {
        program_version: "0".into(),
        profile_name: "flat".into(),
        profile_file_name: "flat.toml".into(),
        profile_text: String::new(),
        profile_resolved_toml: String::new(),
        backend: "sim".into(),
        controller: "saac".into(),
        pace: "fast".into(),
        period_s: 0.005,
        start_epoch_ns: 0,
        task_toml: task_toml.map(str::to_string),
    };
    LogContents {
        meta: Some(meta),
        cycle_log_times_ns: (0..cycles.len() as u64).map(|i| i * 5_000_000).collect(),
        cycles,
        events: Vec::new(),
        can_frames: Vec::new(),
        complete: true,
        recovered_note: None,
        report_json: None,
    }
}

fn approx(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn a_hand_built_task_log_by_hand() {
    let f = Finished::of(&hand_log(Some(LINE)));
    let t = f.task.expect("a task run");
    assert_eq!(t.plan.as_ref().map(|p| p.name.as_str()), Some("line-20"));
    assert_eq!((t.title(), t.note.clone()), (" task: line-20 ".to_string(), None));
    assert_eq!(t.map.size(), (21, 1));
    // Band: 5 % (the defaults: the profile is empty) of the 10 N on the path.
    assert!(approx(t.band_n, 0.5), "{}", t.band_n);
    let cell = |ix| t.map.cell(ix, 0).unwrap();
    assert_eq!((cell(0).count, cell(0).max_abs_n), (2, 2.0));
    assert_eq!(cell(0).mean_abs_n(), Some(1.5));
    assert_eq!((cell(10).count, cell(10).max_abs_n), (1, 0.5));
    // The dwell (0) and pass 2 (3) at the far end.
    assert_eq!((cell(20).count, cell(20).max_abs_n), (2, 3.0));
    assert_eq!(cell(20).mean_abs_n(), Some(1.5));
    assert_eq!(t.map.filled().count(), 3);
    // Pass 1: periods 1–4 (t 5 ms, 20 ms long), one contact loss; its error only
    // while pressing on the path, |e| 1, 2, 0.5: mean 3.5 / 3, max 2 (the 10 N of
    // the lost contact is left out). Pass 2: period 6 alone, |e| 3.
    let p = &t.passes;
    assert_eq!(p.len(), 2);
    assert_eq!((p[0].pass, p[0].contact_losses), (1, 1));
    assert!(approx(p[0].t_start_s, 0.005) && approx(p[0].duration_s, 0.02));
    assert!(approx(p[0].mean_abs_error_n, 3.5 / 3.0) && approx(p[0].max_abs_error_n, 2.0));
    assert_eq!((p[1].pass, p[1].contact_losses), (2, 0));
    assert!(approx(p[1].t_start_s, 0.030) && approx(p[1].duration_s, 0.005));
    assert!(approx(p[1].mean_abs_error_n, 3.0) && approx(p[1].max_abs_error_n, 3.0));
    // The very figures of the metrics (`saac report`), not a second count.
    assert_eq!(t.passes, f.metrics.passes);
    assert_eq!(
        (t.pass_index(2), t.pass_index(0), t.pass_index(7)),
        (Some(1), None, None)
    );
}

#[test]
fn without_a_task_record_the_map_spans_the_logged_positions() {
    let t = Finished::of(&hand_log(None)).task.expect("on-path periods");
    assert!(t.plan.is_none());
    assert_eq!(t.title(), " task: logged positions ");
    // On the path: x 0.2 to 20 mm, y 0 to 0.1 mm: cells of 19.8 / 20 = 0.99 mm,
    // 21 along from 0.2 − 0.495 mm, one across centred on 0.05 mm.
    assert_eq!(t.map.size(), (21, 1));
    assert!(
        near(t.map.lo_m(), [0.0002 - 0.000495, 0.00005 - 0.000495]),
        "{:?}",
        t.map.lo_m()
    );
    assert_eq!(t.map.filled().map(|(_, _, c)| c.count).sum::<u32>(), 5);
    assert_eq!(t.passes.len(), 2);
}

#[test]
fn a_task_record_that_does_not_parse_gives_no_path() {
    for bad in ["name = 3", "[[[", ""] {
        let t = Finished::of(&hand_log(Some(bad)))
            .task
            .expect("the record is there");
        assert!(t.plan.is_none(), "{bad}");
        assert_eq!(t.title(), " task: record does not parse ");
        // The error still lands on the map, over the logged positions.
        assert_eq!(t.map.filled().map(|(_, _, c)| c.count).sum::<u32>(), 5);
    }
}

fn near(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12
}
