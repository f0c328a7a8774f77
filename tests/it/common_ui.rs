//! Synthetic runs for the console's screen tests and bench: closed-form signals (no
//! clock, no random numbers), so a screen is the same on every machine.

use saac_console::cycle::{ControllerKind, Cycle, Faults, Mode, Phase};
use saac_console::engine::Record;
use saac_console::event::{Event, EventKind};
use saac_console::profile::Gains;
use saac_console::ui::{App, AppConfig};

pub const T_S: f64 = 0.005;
const F_D_N: f64 = 10.0;
const X_E_M: f64 = -0.010;
/// Pad in series with the plate springs.
const K_E_N_PER_M: f64 = 1430.0;
const START_S: f64 = 1.0;
const SPEED_M_PER_S: f64 = 0.02;
const HOLD_AT_S: f64 = 12.0;
const RETRACT_AT_S: f64 = 13.5;
const FAULT_AT_S: f64 = 10.0;

/// How the synthetic run goes on after tracking.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Story {
    /// Approach, contact, tracking.
    Track,
    /// Then a hold at 12 s.
    Hold,
    /// Then a retract at 13.5 s.
    Retract,
    /// A 60 N spike at 10 s: force limit, retract.
    Fault,
}

pub fn config() -> AppConfig {
    AppConfig {
        profile_name: "spring-plate".into(),
        backend: "sim".into(),
        period_s: T_S,
        band_frac: 0.05,
        start_x_m: 0.0,
        safe_x_m: 0.05,
        retract_speed_m_per_s: SPEED_M_PER_S,
        force_max_n: Some(40.0),
        f_d_n: F_D_N,
        f_d_step_n: 1.0,
        gains: Gains {
            m_kg: 5.0,
            b_n_s_per_m: 600.0,
            k_n_per_m: 1500.0,
            k_p: 5.0,
            k_d_s: 0.2,
            alpha: 1.0,
            beta: 1.0,
        },
        controller: ControllerKind::Saac,
        log: Some("logs/20260101T120000Z-spring-plate-saac.mcap".into()),
        task: None,
        sensor_noise: None,
        setup: None,
    }
}

/// A little sensor noise, the same every time.
fn noise(t: f64) -> f64 {
    0.04 * (2.0 * std::f64::consts::PI * 7.3 * t).sin() * (2.0 * std::f64::consts::PI * 1.1 * t).cos()
}

/// Force after contact at `s` s: a damped rise with about 8 % overshoot.
fn pressing_force(s: f64) -> f64 {
    F_D_N * (1.0 - (-s / 0.25).exp() * (2.0 * std::f64::consts::PI * 0.8 * s).cos())
}

/// The run up to `until_s`, as the viewer ring would hand it over.
pub fn records(story: Story, until_s: f64) -> Vec<Record> {
    let mut out = vec![Record::Event {
        event: Event {
            t_s: 0.0,
            kind: EventKind::RunStarted,
        },
        log_time_ns: 0,
    }];
    let contact_s = START_S + (-X_E_M) / SPEED_M_PER_S;
    let mut phase = Phase::Free;
    let mut in_band_s = 0.0;
    let mut faults = Faults::NONE;
    let mut mode = Mode::Idle;
    let mut retract_from: Option<(f64, f64)> = None;
    let n_end = (until_s / T_S).round() as u64;
    for n in 0..=n_end {
        let t = n as f64 * T_S;
        let command = |name| Record::Event {
            event: Event {
                t_s: t,
                kind: EventKind::Command { name, value: None },
            },
            log_time_ns: 0,
        };
        if n == (START_S / T_S).round() as u64 {
            mode = Mode::Run;
            out.push(command("start"));
        }
        if matches!(story, Story::Hold | Story::Retract) && n == (HOLD_AT_S / T_S).round() as u64 {
            mode = Mode::Hold;
            out.push(command("hold"));
        }
        if story == Story::Retract && n == (RETRACT_AT_S / T_S).round() as u64 {
            mode = Mode::Retract;
            out.push(command("retract"));
        }
        // Where the tool is and what it feels.
        let mut f_e = 0.0;
        let mut x = 0.0;
        if mode == Mode::Run || mode == Mode::Hold || mode == Mode::Retract {
            let s_contact = t - contact_s;
            if s_contact < 0.0 {
                x = -SPEED_M_PER_S * (t - START_S);
            } else {
                // A hold freezes the command: the force stays where it was.
                let s = if mode == Mode::Run {
                    s_contact
                } else {
                    HOLD_AT_S - contact_s
                };
                f_e = pressing_force(s).max(0.0);
                x = X_E_M - f_e / K_E_N_PER_M;
            }
        }
        if mode == Mode::Retract {
            let (t0, x0) = *retract_from.get_or_insert((t, x));
            x = (x0 + SPEED_M_PER_S * (t - t0)).min(0.05);
            f_e = (K_E_N_PER_M * (X_E_M - x)).max(0.0);
        }
        if story == Story::Fault && (FAULT_AT_S..FAULT_AT_S + 2.0 * T_S).contains(&t) {
            f_e += 50.0;
            faults.insert(Faults::FORCE_LIMIT);
            mode = Mode::Retract;
        }
        if f_e > 0.0 {
            f_e += noise(t);
        }
        // The phase detector: contact above 0.5 N, tracking after 0.5 s in the ±5 % band.
        let in_band = (F_D_N - f_e).abs() <= 0.05 * F_D_N;
        in_band_s = if in_band { in_band_s + T_S } else { 0.0 };
        phase = match phase {
            Phase::Free if f_e > 0.5 => Phase::Contact,
            Phase::Contact | Phase::Tracking if f_e < 0.2 => Phase::Free,
            Phase::Contact if in_band_s >= 0.5 => Phase::Tracking,
            Phase::Tracking if !in_band => Phase::Contact,
            p => p,
        };
        // Estimates converge after contact.
        let s = (t - contact_s).max(0.0);
        let k_hat = K_E_N_PER_M + (2000.0 - K_E_N_PER_M) * (-s).exp();
        let x_hat = if t < contact_s {
            x.min(0.0)
        } else {
            X_E_M * (1.0 - (-2.0 * s).exp())
        };
        let f_hat = k_hat * (x_hat - x);
        let x_d = x_hat - F_D_N / k_hat;
        let x_c = if mode == Mode::Idle { 0.0 } else { x - 0.0003 };
        out.push(Record::Cycle {
            cycle: Cycle {
                n,
                t_s: t,
                f_d_n: F_D_N,
                f_e_n: f_e,
                f_hat_n: f_hat,
                e_f_n: F_D_N - f_e,
                x_m: x,
                x_c_m: x_c,
                x_d_m: x_d,
                e_m: x_d - x_c,
                k_hat_n_per_m: k_hat,
                x_hat_m: x_hat,
                eps_n: f_hat - f_e,
                phase,
                mode,
                controller: ControllerKind::Saac,
                faults,
                period_error_us: 40.0 + 13.0 * (n % 11) as f64,
                compute_us: 5.0 + (n % 3) as f64,
                // The profile's gains in force, as the core logs them.
                k_p: 5.0,
                k_d_s: 0.2,
                b_n_s_per_m: 600.0,
                ..Cycle::default()
            },
            log_time_ns: 0,
        });
    }
    out
}

/// An app that has seen the run up to `until_s`.
pub fn app(story: Story, until_s: f64) -> App {
    let mut app = App::new(config());
    for r in records(story, until_s) {
        app.ingest(&r);
    }
    app.set_log_size(Some(1_234_567));
    app
}

/// The shipped raster over the soft patch, as the console is given it.
pub fn task_plan() -> saac_console::task::plan::Plan {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/tasks/raster-soft-patch.toml");
    saac_console::task::plan::Plan::of(&saac_console::task::load(&p).unwrap()).unwrap()
}

/// The tracking story with a polishing task on it: the path starts at TRACKING and moves
/// at the task's feed (10 mm/s, 0.05 m/s²), and the force error grows on the patch at
/// (30, 10) mm (a closed form, so the map has every level).
pub fn task_records(until_s: f64) -> Vec<Record> {
    use saac_console::cycle::TaskState;
    use saac_console::task::motion::Motion;
    let plan = task_plan();
    let mut motion = Motion::new(plan.strokes.clone(), 0.01, 0.05, 1);
    let mut running = false;
    let mut out = records(Story::Track, until_s);
    for r in out.iter_mut() {
        let Record::Cycle { cycle: c, .. } = r else {
            continue;
        };
        running |= c.phase == Phase::Tracking;
        let p = if running {
            motion.step(T_S, true)
        } else {
            motion.progress()
        };
        c.task = if running {
            TaskState::Running
        } else {
            TaskState::Approach
        };
        c.pass = if running {
            p.pass.map_or(0, |i| i as u32 + 1)
        } else {
            0
        };
        [c.lateral_x_m, c.lateral_y_m] = p.lateral_m;
        c.task_done_m = p.done_m;
        c.task_left_s = motion.time_left_s();
        if running {
            let d2 = (p.lateral_m[0] - 0.03).powi(2) + (p.lateral_m[1] - 0.01).powi(2);
            c.f_e_n -= 1.6 * (-d2 / 0.008f64.powi(2)).exp();
            c.e_f_n = c.f_d_n - c.f_e_n;
        }
    }
    out
}

/// An app with the task loaded that has seen the task run up to `until_s`.
pub fn task_app(until_s: f64) -> App {
    let mut cfg = config();
    cfg.profile_name = "soft-patch".into();
    cfg.task = Some(task_plan());
    let mut app = App::new(cfg);
    for r in task_records(until_s) {
        app.ingest(&r);
    }
    app.set_log_size(Some(1_234_567));
    app
}
