//! The work frame: the part's pose in the arm's base frame. A task's path lies in its x-y
//! plane, and the force loop acts along its z, the part's normal (out of the part, so the
//! control coordinate `x` is the tool tip's height above the part's origin). The tool is
//! held along that normal, pointing into the part: its axis (the flange's z) is the
//! frame's −z, and its rotation about the axis is the frame's (tool x along part x, up to
//! the half turn about x that points it down).

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::profile::arm::ArmParams;
pub use crate::profile::arm::{rotation_from_rows, NotARotation};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkFrame {
    /// The part's origin in the base frame: the tool tip there is at `x = 0`, lateral 0.
    pub origin_m: Vector3<f64>,
    /// Base ← part.
    pub part: UnitQuaternion<f64>,
    /// Base ← tool: the part's rotation with the tool turned to point into it.
    pub tool: UnitQuaternion<f64>,
}

impl WorkFrame {
    /// The part at `origin_m`, turned by `part` (base ← part).
    pub fn new(origin_m: [f64; 3], part: Rotation3<f64>) -> WorkFrame {
        let part = UnitQuaternion::from_rotation_matrix(&part);
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        WorkFrame {
            origin_m: Vector3::from(origin_m),
            part,
            tool: part * down,
        }
    }

    /// A level part: its normal is base z, the tool points straight down.
    pub fn level(origin_m: [f64; 3]) -> WorkFrame {
        WorkFrame::new(origin_m, Rotation3::identity())
    }

    /// The profile's frame: `work_origin_m`, turned by `work_rotation` or `work_rpy_rad`
    /// (roll about base x, then pitch about base y, then yaw about base z; level without
    /// either). A rotation that is not one was refused when the profile was read; here it
    /// falls back to the nearest rotation.
    pub fn of(a: &ArmParams) -> WorkFrame {
        let r = match &a.work_rotation {
            Some(rows) => rotation_from_rows(rows)
                .unwrap_or_else(|_| Rotation3::from_matrix(&Matrix3::from_fn(|i, j| rows[i][j]))),
            None => {
                let [roll, pitch, yaw] = a.work_rpy_rad;
                Rotation3::from_euler_angles(roll, pitch, yaw)
            }
        };
        WorkFrame::new(a.work_origin_m, r)
    }

    /// The part's normal (its z) in the base frame: the force loop's axis, up positive.
    pub fn axis(&self) -> Vector3<f64> {
        self.part * Vector3::z()
    }

    /// A point of the part's frame (lateral x, y and the height x above the part) in the
    /// base frame.
    pub fn point(&self, xy_m: [f64; 2], x_m: f64) -> Vector3<f64> {
        self.origin_m + self.part * Vector3::new(xy_m[0], xy_m[1], x_m)
    }

    /// The tool tip's pose at lateral `xy_m` and height `x_m`, along the normal.
    pub fn pose_at(&self, xy_m: [f64; 2], x_m: f64) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.point(xy_m, x_m)), self.tool)
    }

    /// The tool tip's pose over the origin at height `x_m`.
    pub fn pose(&self, x_m: f64) -> Isometry3<f64> {
        self.pose_at([0.0, 0.0], x_m)
    }

    /// A base-frame point in the part's frame: (lateral x, lateral y, height).
    pub fn local(&self, p_m: &Vector3<f64>) -> Vector3<f64> {
        self.part.inverse() * (p_m - self.origin_m)
    }

    /// The control coordinate of a tool tip pose: its height above the part.
    pub fn x_m(&self, tcp: &Isometry3<f64>) -> f64 {
        (tcp.translation.vector - self.origin_m).dot(&self.axis())
    }

    /// Where a tool tip pose is over the part (lateral x, y in the part's frame).
    pub fn lateral_m(&self, tcp: &Isometry3<f64>) -> [f64; 2] {
        let l = self.local(&tcp.translation.vector);
        [l.x, l.y]
    }

    /// The angle of a tool tip pose's axis to the part's normal (0: the tool points
    /// straight into the part).
    pub fn tilt_rad(&self, tcp: &Isometry3<f64>) -> f64 {
        let tool_axis = tcp.rotation * Vector3::z();
        tool_axis.angle(&-self.axis())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::kinematics::Arm;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn a_level_frame_is_the_old_one_tool_axis_base_z() {
        let w = WorkFrame::level([-0.4, -0.12, 0.35]);
        assert!((w.axis() - Vector3::z()).amax() < 1e-15);
        let p = w.pose_at([0.01, -0.02], 0.03);
        assert!((p.translation.vector - Vector3::new(-0.39, -0.14, 0.38)).amax() < 1e-15);
        // Tool z points down.
        assert!((p.rotation * Vector3::z() + Vector3::z()).amax() < 1e-15);
        assert!((w.x_m(&p) - 0.03).abs() < 1e-15);
        assert_eq!(w.lateral_m(&p).map(|v| (v * 1e12).round() / 1e12), [0.01, -0.02]);
        assert!(w.tilt_rad(&p) < 1e-12);
    }

    #[test]
    fn a_part_pitched_10_degrees_tilts_the_normal_and_the_path_by_hand() {
        let pitch = 10f64.to_radians();
        let w = WorkFrame::new([0.0, 0.0, 0.0], Rotation3::from_euler_angles(0.0, pitch, 0.0));
        // Ry(θ) takes z to (sin θ, 0, cos θ) and x to (cos θ, 0, −sin θ).
        let (s, c) = pitch.sin_cos();
        assert!((w.axis() - Vector3::new(s, 0.0, c)).amax() < 1e-15);
        let p = w.pose_at([0.1, 0.0], 0.02);
        let want = Vector3::new(0.1 * c + 0.02 * s, 0.0, -0.1 * s + 0.02 * c);
        assert!((p.translation.vector - want).amax() < 1e-15);
        assert!((w.x_m(&p) - 0.02).abs() < 1e-15);
        assert!(w.tilt_rad(&p) < 1e-12);
        // A tool that points straight down over that part is 10° off its normal.
        let down = WorkFrame::level([0.0; 3]).pose(0.0);
        assert!((w.tilt_rad(&down) - pitch).abs() < 1e-12);
    }

    #[test]
    fn rows_that_are_not_a_rotation_are_refused() {
        let r = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
        let rows: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]));
        assert!((rotation_from_rows(&rows).unwrap().matrix() - r.matrix()).amax() < 1e-15);
        let mut scaled = rows;
        scaled[0] = scaled[0].map(|v| v * 1.01);
        assert!(matches!(
            rotation_from_rows(&scaled),
            Err(NotARotation::NotOrthonormal { .. })
        ));
        let mirror = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
        assert!(matches!(
            rotation_from_rows(&mirror),
            Err(NotARotation::Reflection { .. })
        ));
        let mut nan = rows;
        nan[1][1] = f64::NAN;
        assert_eq!(rotation_from_rows(&nan), Err(NotARotation::NotFinite));
        // A quarter turn about z, written out.
        let z90 = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let q = rotation_from_rows(&z90).unwrap();
        let want = Rotation3::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2);
        assert!((q.matrix() - want.matrix()).amax() < 1e-15);
    }

    // The profile's default work frame and seed, on the core's kinematics.
    #[test]
    fn the_default_work_frame_is_reachable_and_regular() {
        let c = ArmParams::default();
        let a = Arm::aubo_i5(c.tool.tcp_m, c.joint_limit_rad, c.min_singular_value);
        let w = WorkFrame::of(&c);
        let mut seed = c.q_seed_rad;
        // The polishing stroke: 5 cm below to 10 cm above the origin, in 5 mm steps.
        for i in -10..=20 {
            let x = f64::from(i) * 0.005;
            let q = a.ik(&w.pose(x), &seed).unwrap_or_else(|e| panic!("x = {x}: {e}"));
            let back = a.tcp(&q);
            assert!((w.x_m(&back) - x).abs() < 1e-10);
            assert!(a.sigma_min(&q) > 0.05, "x = {x}: σ_min {}", a.sigma_min(&q));
            seed = q;
        }
        // The seed is the IK solution at x = 0 (to 1e-3 rad), so the arm starts on its branch.
        let q0 = a.ik(&w.pose(0.0), &c.q_seed_rad).unwrap();
        for (s, q) in c.q_seed_rad.iter().zip(q0) {
            assert!((s - q).abs() < 1e-3, "seed {s} vs {q}");
        }
    }

    /// Prints the IK solution at the default work origin, to choose `q_seed_rad`.
    #[test]
    #[ignore]
    fn print_the_default_seed() {
        let c = ArmParams::default();
        let a = Arm::aubo_i5(c.tool.tcp_m, c.joint_limit_rad, 0.0);
        let w = WorkFrame::of(&c);
        let r = a.ik(&w.pose(0.0), &c.q_seed_rad);
        println!("{r:?}");
        if let Ok(q) = r {
            println!("sigma_min {}", a.sigma_min(&q));
        }
    }
}
