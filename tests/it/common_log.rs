//! Synthetic runs for the log tests.

use std::path::Path;

use saac_console::cycle::{ControllerKind, Cycle, Faults, Mode, Phase, TaskState};
use saac_console::event::{Event, EventKind, Label};
use saac_console::log::{LogWriter, RunMeta};
use saac_console::sim::rng::Rng;

pub const START_EPOCH_NS: u64 = 1_700_000_000_000_000_000;
pub const PERIOD_NS: u64 = 5_000_000;

pub const PROFILE_TEXT: &str = "# polishing a flat plate\nname = \"flat\"\n[setpoint]\nforce_n = 10.0\n";
pub const RESOLVED_TOML: &str = "name = \"flat\"\n\n[setpoint]\nforce_n = 10.0\nramp_s = 0.5\n";

pub fn sample_meta() -> RunMeta {
    RunMeta {
        program_version: "0.1.0".into(),
        profile_name: "flat".into(),
        profile_file_name: "flat.toml".into(),
        profile_text: PROFILE_TEXT.into(),
        profile_resolved_toml: RESOLVED_TOML.into(),
        backend: "sim".into(),
        controller: "saac".into(),
        pace: "fast".into(),
        period_s: 0.005,
        start_epoch_ns: START_EPOCH_NS,
        // Any text: the log carries it as it is, and the round trip must keep it.
        task_toml: Some("name = \"line\"\n[path]\nkind = \"line\"\n".into()),
    }
}

/// Values JSON round trips must keep exactly. NaN only as `f64::NAN`: the log stores
/// "NaN", which reads back as that one bit pattern.
const SPECIAL: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324, // smallest subnormal
    0.1,
    1.0 / 3.0,
    -2.5e-7,
];

fn real(rng: &mut Rng) -> f64 {
    let r = rng.next_u64();
    match r % 4 {
        0 => SPECIAL[(r >> 8) as usize % SPECIAL.len()],
        1 => {
            // Any finite bit pattern: every exponent and mantissa digit must survive.
            let v = f64::from_bits(rng.next_u64());
            if v.is_finite() {
                v
            } else {
                -1.0e300
            }
        }
        _ => 100.0 * rng.symmetric(),
    }
}

pub fn synthetic_cycles(count: usize) -> Vec<Cycle> {
    const PHASES: [Phase; 3] = [Phase::Free, Phase::Contact, Phase::Tracking];
    const MODES: [Mode; 4] = [Mode::Idle, Mode::Run, Mode::Hold, Mode::Retract];
    let mut rng = Rng::new(20_240_601);
    (0..count)
        .map(|i| {
            let bits = rng.next_u64();
            Cycle {
                n: i as u64,
                t_s: i as f64 * 0.005,
                f_d_n: real(&mut rng),
                f_e_n: real(&mut rng),
                f_hat_n: real(&mut rng),
                e_f_n: real(&mut rng),
                de_f_n_per_s: real(&mut rng),
                x_m: real(&mut rng),
                x_c_m: real(&mut rng),
                x_d_m: real(&mut rng),
                e_m: real(&mut rng),
                de_m_per_s: real(&mut rng),
                k_hat_n_per_m: real(&mut rng),
                x_hat_m: real(&mut rng),
                eps_n: real(&mut rng),
                // Every combination within 36 periods.
                phase: PHASES[i % 3],
                mode: MODES[(i / 3) % 4],
                controller: ControllerKind::ALL[(i / 12) % 3],
                faults: match bits % 5 {
                    0 => Faults((bits >> 8) as u32 & 0x1ff),
                    1 => Faults(u32::MAX),
                    _ => Faults::NONE,
                },
                limited: Faults((bits >> 32) as u32 & 0x30),
                period_error_us: real(&mut rng),
                compute_us: real(&mut rng),
                read_us: real(&mut rng),
                step_us: real(&mut rng),
                write_us: real(&mut rng),
                sensor_age_us: real(&mut rng),
                sensor_rate_hz: real(&mut rng),
                sensor_lost: rng.next_u64() % 1000,
                dropped: rng.next_u64() % 1000,
                viewer_dropped: rng.next_u64() % 1000,
                lateral_x_m: real(&mut rng),
                lateral_y_m: real(&mut rng),
                task: [
                    TaskState::None,
                    TaskState::Running,
                    TaskState::Paused,
                    TaskState::Aborted,
                ][(bits % 4) as usize],
                pass: (rng.next_u64() % 40) as u32,
                task_done_m: real(&mut rng),
                task_left_s: real(&mut rng),
                true_f_n: real(&mut rng),
                k_p: real(&mut rng),
                k_d_s: real(&mut rng),
                b_n_s_per_m: real(&mut rng),
                transit: real(&mut rng),
                q1_rad: real(&mut rng),
                q2_rad: real(&mut rng),
                q3_rad: real(&mut rng),
                q4_rad: real(&mut rng),
                q5_rad: real(&mut rng),
                q6_rad: real(&mut rng),
                q1_cmd_rad: real(&mut rng),
                q2_cmd_rad: real(&mut rng),
                q3_cmd_rad: real(&mut rng),
                q4_cmd_rad: real(&mut rng),
                q5_cmd_rad: real(&mut rng),
                q6_cmd_rad: real(&mut rng),
                tip_x_m: real(&mut rng),
                tip_y_m: real(&mut rng),
                tip_z_m: real(&mut rng),
                tilt_rad: real(&mut rng),
            }
        })
        .collect()
}

/// One event of every kind.
pub fn synthetic_events() -> Vec<Event> {
    let kinds = [
        EventKind::RunStarted,
        EventKind::PhaseChanged {
            from: Phase::Free,
            to: Phase::Contact,
        },
        EventKind::ModeChanged {
            from: Mode::Run,
            to: Mode::Hold,
        },
        EventKind::ControllerSwitched {
            from: ControllerKind::Saac,
            to: ControllerKind::Aac,
        },
        EventKind::FaultRaised(Faults(Faults::FORCE_LIMIT.0 | Faults::BAD_FORCE.0)),
        EventKind::FaultRaised(Faults::SPEED_LIMIT),
        EventKind::FaultsCleared,
        EventKind::Command {
            name: "setpoint",
            value: Some(12.5),
        },
        EventKind::Command {
            name: "hold",
            value: None,
        },
        EventKind::Refused { name: "switch" },
        EventKind::Mark(Label::new("pass 2 — \"edge\"")),
        EventKind::Warning("SCHED_FIFO refused"),
        EventKind::RunEnded,
    ];
    kinds
        .into_iter()
        .enumerate()
        .map(|(i, kind)| Event { t_s: i as f64, kind })
        .collect()
}

pub fn cycle_time_ns(i: usize) -> u64 {
    START_EPOCH_NS + i as u64 * PERIOD_NS
}

/// Where event `j` of `events` goes among `cycles` periods (before that period).
pub fn event_slot(j: usize, events: usize, cycles: usize) -> usize {
    j * cycles / events.max(1)
}

/// Writes cycles and interleaved events, flushing after every `flush_every` periods.
pub fn write_run(path: &Path, cycles: &[Cycle], events: &[Event], flush_every: usize) -> LogWriter {
    let mut w = LogWriter::create(path, &sample_meta()).unwrap();
    let mut next_event = 0;
    for (i, c) in cycles.iter().enumerate() {
        while next_event < events.len() && event_slot(next_event, events.len(), cycles.len()) == i {
            w.write_event(&events[next_event], cycle_time_ns(i)).unwrap();
            next_event += 1;
        }
        w.write_cycle(c, cycle_time_ns(i)).unwrap();
        if flush_every > 0 && (i + 1) % flush_every == 0 {
            w.flush().unwrap();
        }
    }
    for e in &events[next_event..] {
        w.write_event(e, cycle_time_ns(cycles.len())).unwrap();
    }
    w
}

/// Bit-for-bit equality, NaN included; the destructuring makes a new field a compile
/// error here until it is compared.
pub fn assert_same_cycle(got: &Cycle, want: &Cycle) {
    let Cycle {
        n,
        t_s,
        f_d_n,
        f_e_n,
        f_hat_n,
        e_f_n,
        de_f_n_per_s,
        x_m,
        x_c_m,
        x_d_m,
        e_m,
        de_m_per_s,
        k_hat_n_per_m,
        x_hat_m,
        eps_n,
        phase,
        mode,
        controller,
        faults,
        limited,
        period_error_us,
        compute_us,
        read_us,
        step_us,
        write_us,
        sensor_age_us,
        sensor_rate_hz,
        sensor_lost,
        dropped,
        viewer_dropped,
        lateral_x_m,
        lateral_y_m,
        task,
        pass,
        task_done_m,
        task_left_s,
        true_f_n,
        k_p,
        k_d_s,
        b_n_s_per_m,
        transit,
        q1_rad,
        q2_rad,
        q3_rad,
        q4_rad,
        q5_rad,
        q6_rad,
        q1_cmd_rad,
        q2_cmd_rad,
        q3_cmd_rad,
        q4_cmd_rad,
        q5_cmd_rad,
        q6_cmd_rad,
        tip_x_m,
        tip_y_m,
        tip_z_m,
        tilt_rad,
    } = *want;
    let reals = [
        ("t_s", got.t_s, t_s),
        ("f_d_n", got.f_d_n, f_d_n),
        ("f_e_n", got.f_e_n, f_e_n),
        ("f_hat_n", got.f_hat_n, f_hat_n),
        ("e_f_n", got.e_f_n, e_f_n),
        ("de_f_n_per_s", got.de_f_n_per_s, de_f_n_per_s),
        ("x_m", got.x_m, x_m),
        ("x_c_m", got.x_c_m, x_c_m),
        ("x_d_m", got.x_d_m, x_d_m),
        ("e_m", got.e_m, e_m),
        ("de_m_per_s", got.de_m_per_s, de_m_per_s),
        ("k_hat_n_per_m", got.k_hat_n_per_m, k_hat_n_per_m),
        ("x_hat_m", got.x_hat_m, x_hat_m),
        ("eps_n", got.eps_n, eps_n),
        ("period_error_us", got.period_error_us, period_error_us),
        ("compute_us", got.compute_us, compute_us),
        ("read_us", got.read_us, read_us),
        ("step_us", got.step_us, step_us),
        ("write_us", got.write_us, write_us),
        ("sensor_age_us", got.sensor_age_us, sensor_age_us),
        ("sensor_rate_hz", got.sensor_rate_hz, sensor_rate_hz),
        ("lateral_x_m", got.lateral_x_m, lateral_x_m),
        ("k_p", got.k_p, k_p),
        ("k_d_s", got.k_d_s, k_d_s),
        ("b_n_s_per_m", got.b_n_s_per_m, b_n_s_per_m),
        ("lateral_y_m", got.lateral_y_m, lateral_y_m),
        ("true_f_n", got.true_f_n, true_f_n),
        ("task_done_m", got.task_done_m, task_done_m),
        ("task_left_s", got.task_left_s, task_left_s),
        ("transit", got.transit, transit),
        ("q1_rad", got.q1_rad, q1_rad),
        ("q2_rad", got.q2_rad, q2_rad),
        ("q3_rad", got.q3_rad, q3_rad),
        ("q4_rad", got.q4_rad, q4_rad),
        ("q5_rad", got.q5_rad, q5_rad),
        ("q6_rad", got.q6_rad, q6_rad),
        ("q1_cmd_rad", got.q1_cmd_rad, q1_cmd_rad),
        ("q2_cmd_rad", got.q2_cmd_rad, q2_cmd_rad),
        ("q3_cmd_rad", got.q3_cmd_rad, q3_cmd_rad),
        ("q4_cmd_rad", got.q4_cmd_rad, q4_cmd_rad),
        ("q5_cmd_rad", got.q5_cmd_rad, q5_cmd_rad),
        ("q6_cmd_rad", got.q6_cmd_rad, q6_cmd_rad),
        ("tip_x_m", got.tip_x_m, tip_x_m),
        ("tip_y_m", got.tip_y_m, tip_y_m),
        ("tip_z_m", got.tip_z_m, tip_z_m),
        ("tilt_rad", got.tilt_rad, tilt_rad),
    ];
    for (name, g, w) in reals {
        assert_eq!(g.to_bits(), w.to_bits(), "period {n}: {name} {g:e} != {w:e}");
    }
    assert_eq!(got.n, n);
    assert_eq!(got.dropped, dropped, "period {n}");
    assert_eq!(got.sensor_lost, sensor_lost, "period {n}");
    assert_eq!(got.viewer_dropped, viewer_dropped, "period {n}");
    assert_eq!((got.task, got.pass), (task, pass), "period {n}");
    assert_eq!(got.phase, phase, "period {n}");
    assert_eq!(got.mode, mode, "period {n}");
    assert_eq!(got.controller, controller, "period {n}");
    assert_eq!(got.faults, faults, "period {n}");
    assert_eq!(got.limited, limited, "period {n}");
}

/// `got` is the first `got.len()` of `want`, bit for bit.
pub fn assert_prefix(got: &[Cycle], want: &[Cycle]) {
    assert!(got.len() <= want.len(), "{} > {}", got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert_same_cycle(g, w);
    }
}
