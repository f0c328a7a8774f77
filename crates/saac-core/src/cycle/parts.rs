//! The parts a `Cycle` is assembled from, each filled by the one that knows it: the
//! control core, the task, the backend and the loop's timing. `Cycle::assemble` is the
//! only place that builds a period's record, so no part is patched in afterwards.

use super::{ControllerKind, Cycle, Faults, Mode, Phase, TaskState};

/// The control core's part: the law, its safety layer and the gains in force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorePart {
    pub n: u64,
    pub t_s: f64,
    pub f_d_n: f64,
    pub f_e_n: f64,
    pub f_hat_n: f64,
    pub e_f_n: f64,
    pub de_f_n_per_s: f64,
    pub x_m: f64,
    pub x_c_m: f64,
    pub x_d_m: f64,
    pub e_m: f64,
    pub de_m_per_s: f64,
    pub k_hat_n_per_m: f64,
    pub x_hat_m: f64,
    pub eps_n: f64,
    pub phase: Phase,
    pub mode: Mode,
    pub controller: ControllerKind,
    pub faults: Faults,
    pub limited: Faults,
    pub k_p: f64,
    pub k_d_s: f64,
    pub b_n_s_per_m: f64,
}

/// The polishing task's part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskPart {
    pub lateral_x_m: f64,
    pub lateral_y_m: f64,
    pub task: TaskState,
    pub pass: u32,
    pub task_done_m: f64,
    pub task_left_s: f64,
    /// A transit's progress, 0 to 1; NaN when none is under way.
    pub transit: f64,
}

impl TaskPart {
    /// A run without a task.
    pub const NONE: TaskPart = TaskPart {
        lateral_x_m: 0.0,
        lateral_y_m: 0.0,
        task: TaskState::None,
        pass: 0,
        task_done_m: 0.0,
        task_left_s: 0.0,
        transit: f64::NAN,
    };
}

/// The backend's part: what the cell knows and the core does not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BackendPart {
    /// NaN unless the backend is a simulator.
    pub true_f_n: f64,
    /// 0 for a sensor asked each period.
    pub sensor_age_us: f64,
    pub sensor_rate_hz: f64,
    pub sensor_lost: u64,
    pub arm: ArmPart,
}

impl BackendPart {
    /// No backend (the core alone), or one that knows neither.
    pub const NONE: BackendPart = BackendPart {
        true_f_n: f64::NAN,
        sensor_age_us: 0.0,
        sensor_rate_hz: 0.0,
        sensor_lost: 0,
        arm: ArmPart::NONE,
    };
}

/// A joint cell's arm in the period: the measured joints, their targets, and the tool tip
/// by the FK of the measured joints in the work frame (lateral x, y and the height along
/// the part's normal) with its axis's angle to the normal. NaN for a cell without joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPart {
    pub q_rad: [f64; 6],
    pub q_cmd_rad: [f64; 6],
    pub tip_m: [f64; 3],
    pub tilt_rad: f64,
}

impl ArmPart {
    pub const NONE: ArmPart = ArmPart {
        q_rad: [f64::NAN; 6],
        q_cmd_rad: [f64::NAN; 6],
        tip_m: [f64::NAN; 3],
        tilt_rad: f64::NAN,
    };
}

/// The loop's part: the period's timing and the hand-off's losses so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingPart {
    pub period_error_us: f64,
    pub compute_us: f64,
    pub read_us: f64,
    pub step_us: f64,
    pub write_us: f64,
    pub dropped: u64,
    pub viewer_dropped: u64,
}

impl TimingPart {
    /// Not timed (the core alone, off the loop).
    pub const UNTIMED: TimingPart = TimingPart {
        period_error_us: 0.0,
        compute_us: 0.0,
        read_us: 0.0,
        step_us: 0.0,
        write_us: 0.0,
        dropped: 0,
        viewer_dropped: 0,
    };
}

impl Cycle {
    /// The period's record from its parts. Every field is named here once, without `..`,
    /// so that a field added to `Cycle` fails to compile until a part carries it.
    pub fn assemble(core: CorePart, task: TaskPart, backend: BackendPart, timing: TimingPart) -> Cycle {
        Cycle {
            n: core.n,
            t_s: core.t_s,
            f_d_n: core.f_d_n,
            f_e_n: core.f_e_n,
            f_hat_n: core.f_hat_n,
            e_f_n: core.e_f_n,
            de_f_n_per_s: core.de_f_n_per_s,
            x_m: core.x_m,
            x_c_m: core.x_c_m,
            x_d_m: core.x_d_m,
            e_m: core.e_m,
            de_m_per_s: core.de_m_per_s,
            k_hat_n_per_m: core.k_hat_n_per_m,
            x_hat_m: core.x_hat_m,
            eps_n: core.eps_n,
            phase: core.phase,
            mode: core.mode,
            controller: core.controller,
            faults: core.faults,
            limited: core.limited,
            period_error_us: timing.period_error_us,
            compute_us: timing.compute_us,
            read_us: timing.read_us,
            step_us: timing.step_us,
            write_us: timing.write_us,
            sensor_age_us: backend.sensor_age_us,
            sensor_rate_hz: backend.sensor_rate_hz,
            sensor_lost: backend.sensor_lost,
            dropped: timing.dropped,
            viewer_dropped: timing.viewer_dropped,
            lateral_x_m: task.lateral_x_m,
            lateral_y_m: task.lateral_y_m,
            task: task.task,
            pass: task.pass,
            task_done_m: task.task_done_m,
            task_left_s: task.task_left_s,
            true_f_n: backend.true_f_n,
            k_p: core.k_p,
            k_d_s: core.k_d_s,
            b_n_s_per_m: core.b_n_s_per_m,
            transit: task.transit,
            q1_rad: backend.arm.q_rad[0],
            q2_rad: backend.arm.q_rad[1],
            q3_rad: backend.arm.q_rad[2],
            q4_rad: backend.arm.q_rad[3],
            q5_rad: backend.arm.q_rad[4],
            q6_rad: backend.arm.q_rad[5],
            q1_cmd_rad: backend.arm.q_cmd_rad[0],
            q2_cmd_rad: backend.arm.q_cmd_rad[1],
            q3_cmd_rad: backend.arm.q_cmd_rad[2],
            q4_cmd_rad: backend.arm.q_cmd_rad[3],
            q5_cmd_rad: backend.arm.q_cmd_rad[4],
            q6_cmd_rad: backend.arm.q_cmd_rad[5],
            tip_x_m: backend.arm.tip_m[0],
            tip_y_m: backend.arm.tip_m[1],
            tip_z_m: backend.arm.tip_m[2],
            tilt_rad: backend.arm.tilt_rad,
        }
    }
}
