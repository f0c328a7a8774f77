//! AUBO-i5 kinematics: forward (joints → tool pose), the geometric Jacobian, and inverse
//! (tool pose → joints) by damped least squares from a seed, refusing singular poses.
//!
//! The DH parameters are AUBO's own, from the AUBO ROS package `aubo_robot`
//! (github.com/AuboRobot/aubo_robot, `aubo_kinematics/src/kinematics.cpp`,
//! `AUBO_I5_PARAMS`): d1 = 0.122, d2 = 0.1215, a2 = 0.408, a3 = 0.376, d5 = 0.1025,
//! d6 = 0.094 m; the same lengths are the joint origins of its URDF
//! (`aubo_description/urdf/aubo_i5.urdf`). They are arranged as a standard DH table
//! (θ offset, d, a, α), the arrangement AUBO's MATLAB model uses; a test checks this table
//! against AUBO's closed-form forward kinematics (`aubo_forward` in the same file).

use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

use std::f64::consts::{FRAC_PI_2, PI};

pub const D1_M: f64 = 0.122;
pub const D2_M: f64 = 0.1215;
pub const A2_M: f64 = 0.408;
pub const A3_M: f64 = 0.376;
pub const D5_M: f64 = 0.1025;
pub const D6_M: f64 = 0.094;

/// One row of a standard DH table: `Rz(q + offset) · Tz(d) · Tx(a) · Rx(alpha)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dh {
    pub offset_rad: f64,
    pub d_m: f64,
    pub a_m: f64,
    pub alpha_rad: f64,
}

const fn dh(offset_rad: f64, d_m: f64, a_m: f64, alpha_rad: f64) -> Dh {
    Dh {
        offset_rad,
        d_m,
        a_m,
        alpha_rad,
    }
}

/// The AUBO-i5, base to flange.
pub const AUBO_I5_DH: [Dh; 6] = [
    dh(PI, D1_M, 0.0, -FRAC_PI_2),
    dh(-FRAC_PI_2, D2_M, A2_M, PI),
    dh(0.0, 0.0, A3_M, PI),
    dh(-FRAC_PI_2, 0.0, 0.0, -FRAC_PI_2),
    dh(0.0, D5_M, 0.0, FRAC_PI_2),
    dh(0.0, D6_M, 0.0, 0.0),
];

pub type Joints = [f64; 6];

#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IkError {
    #[error("the pose or the seed is not finite")]
    NotFinite,
    #[error("singular pose: smallest singular value {sigma_min:.2e} of the Jacobian")]
    Singular { sigma_min: f64 },
    #[error("pose not reached: {position_m:.2e} m, {rotation_rad:.2e} rad off")]
    NotReached { position_m: f64, rotation_rad: f64 },
    #[error("joint {joint} would go to {q_rad:.3} rad, outside its range")]
    JointLimit { joint: usize, q_rad: f64 },
}

/// Iterations of the IK; from a seed one period away it needs two or three.
const IK_ITERATIONS: usize = 64;
/// Reached: well below what the position scaling can even express.
const IK_TOLERANCE: f64 = 1e-11;
/// Damping of the least squares: small enough to be Newton's step away from singularities.
const IK_DAMPING: f64 = 1e-6;
/// Largest joint step of one iteration, so a far seed cannot jump to another branch.
const IK_MAX_STEP_RAD: f64 = 0.2;

#[derive(Debug, Clone)]
pub struct Arm {
    dh: [Dh; 6],
    /// Flange to tool tip.
    tool: Isometry3<f64>,
    joint_limit_rad: f64,
    min_singular_value: f64,
}

fn dh_transform(row: &Dh, q: f64) -> Isometry3<f64> {
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q + row.offset_rad);
    let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), row.alpha_rad);
    Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), rz)
        * Isometry3::from_parts(Translation3::new(row.a_m, 0.0, row.d_m), rx)
}

/// Position and rotation error `target − current` as one 6-vector (m, rad).
fn pose_error(target: &Isometry3<f64>, current: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

impl Arm {
    /// The AUBO-i5 with its tool tip at `tcp_m` in the flange frame.
    pub fn aubo_i5(tcp_m: [f64; 3], joint_limit_rad: f64, min_singular_value: f64) -> Arm {
        Arm {
            dh: AUBO_I5_DH,
            tool: Isometry3::translation(tcp_m[0], tcp_m[1], tcp_m[2]),
            joint_limit_rad,
            min_singular_value,
        }
    }

    /// Base to each joint's frame: `[0]` is the base, `[6]` the flange.
    fn frames(&self, q: &Joints) -> [Isometry3<f64>; 7] {
        let mut f = [Isometry3::identity(); 7];
        for i in 0..6 {
            f[i + 1] = f[i] * dh_transform(&self.dh[i], q[i]);
        }
        f
    }

    /// Base to flange (where the F/T sensor sits).
    pub fn flange(&self, q: &Joints) -> Isometry3<f64> {
        self.frames(q)[6]
    }

    /// Base to tool tip.
    pub fn tcp(&self, q: &Joints) -> Isometry3<f64> {
        self.flange(q) * self.tool
    }

    /// Geometric Jacobian of the tool tip: rows 0–2 linear velocity, 3–5 angular.
    pub fn jacobian(&self, q: &Joints) -> Matrix6<f64> {
        let f = self.frames(q);
        let tip = (f[6] * self.tool).translation.vector;
        let mut j = Matrix6::zeros();
        for (i, frame) in f.iter().take(6).enumerate() {
            // Joint i turns about the z axis of frame i.
            let z = frame.rotation * Vector3::z();
            let lin = z.cross(&(tip - frame.translation.vector));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        j
    }

    /// The smallest singular value of the Jacobian: 0 at a singularity.
    pub fn sigma_min(&self, q: &Joints) -> f64 {
        self.jacobian(q).singular_values().min()
    }

    /// Refuses a configuration near a singularity.
    pub fn check_singularity(&self, q: &Joints) -> Result<(), IkError> {
        let sigma_min = self.sigma_min(q);
        if sigma_min.is_finite() && sigma_min >= self.min_singular_value {
            Ok(())
        } else {
            Err(IkError::Singular { sigma_min })
        }
    }

    /// The joints that put the tool tip at `target`, from `seed` (the branch nearest it).
    /// Refused if singular, not reached or outside the joint range; the caller then keeps
    /// its last targets.
    pub fn ik(&self, target: &Isometry3<f64>, seed: &Joints) -> Result<Joints, IkError> {
        let finite = target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.coords.iter().all(|v| v.is_finite())
            && seed.iter().all(|v| v.is_finite());
        if !finite {
            return Err(IkError::NotFinite);
        }
        let mut q = *seed;
        let mut e = pose_error(target, &self.tcp(&q));
        for _ in 0..IK_ITERATIONS {
            if e.norm() < IK_TOLERANCE {
                break;
            }
            let j = self.jacobian(&q);
            let jjt = j * j.transpose() + Matrix6::identity() * (IK_DAMPING * IK_DAMPING);
            let Some(y) = jjt.lu().solve(&e) else {
                return Err(IkError::Singular { sigma_min: 0.0 });
            };
            let mut dq = j.transpose() * y;
            let big = dq.amax();
            if big > IK_MAX_STEP_RAD {
                dq *= IK_MAX_STEP_RAD / big;
            }
            for (qi, d) in q.iter_mut().zip(dq.iter()) {
                *qi += d;
            }
            e = pose_error(target, &self.tcp(&q));
        }
        let position_m = e.fixed_rows::<3>(0).norm();
        let rotation_rad = e.fixed_rows::<3>(3).norm();
        if !(position_m < 1e-9 && rotation_rad < 1e-9) {
            return Err(IkError::NotReached {
                position_m,
                rotation_rad,
            });
        }
        if let Some((joint, q_rad)) = q
            .iter()
            .copied()
            .enumerate()
            .find(|(_, v)| v.abs() > self.joint_limit_rad)
        {
            return Err(IkError::JointLimit { joint, q_rad });
        }
        self.check_singularity(&q)?;
        Ok(q)
    }
}

#[cfg(test)]
mod tests;
