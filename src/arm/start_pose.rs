//! The check every real cell makes of its first joint reading: the loop's first command
//! is the start height, so the arm must already be at the pose that height needs.

use super::kinematics::Joints;

/// How far the arm may be from the start pose when the run begins (per joint).
pub const START_TOLERANCE_RAD: f64 = 0.005;

/// The first joint reading must be the start pose: the loop's first command is its x.
pub fn check_start_pose(q: &Joints, q_start: &Joints, x_m: f64) -> Result<(), String> {
    for j in 0..q.len() {
        if !q[j].is_finite() || (q[j] - q_start[j]).abs() > START_TOLERANCE_RAD {
            return Err(format!(
                "the arm is not at the start pose: joint {} is at {:.4} rad, start.x_m = {x_m} m needs {:.4} rad; \
                 move it there first",
                j + 1,
                q[j],
                q_start[j]
            ));
        }
    }
    Ok(())
}
