//! Where the sensor sits on the flange: its frame's rotation and origin. The client turns
//! each record into the flange's frame; an emulator turns the flange's wrench back into
//! what the sensor would read.

use nalgebra::{Rotation3, Vector3};

/// Sensor frame → flange frame: rotation and origin.
#[derive(Debug, Clone, Copy)]
pub struct Mount {
    r: Rotation3<f64>,
    p_m: Vector3<f64>,
}

impl Mount {
    /// `rpy_rad` applied as Rz(yaw)·Ry(pitch)·Rx(roll) (nalgebra's from_euler_angles).
    pub fn new(rpy_rad: [f64; 3], xyz_m: [f64; 3]) -> Mount {
        Mount {
            r: Rotation3::from_euler_angles(rpy_rad[0], rpy_rad[1], rpy_rad[2]),
            p_m: Vector3::from(xyz_m),
        }
    }

    /// The same wrench about the flange's origin, in its axes.
    pub fn into_flange(self, w: [f64; 6]) -> [f64; 6] {
        let f = self.r * Vector3::new(w[0], w[1], w[2]);
        let t = self.r * Vector3::new(w[3], w[4], w[5]) + self.p_m.cross(&f);
        [f.x, f.y, f.z, t.x, t.y, t.z]
    }

    /// The inverse: a wrench about the flange's origin as the sensor reads it.
    pub fn from_flange(self, w: [f64; 6]) -> [f64; 6] {
        let f_flange = Vector3::new(w[0], w[1], w[2]);
        let t_about_sensor = Vector3::new(w[3], w[4], w[5]) - self.p_m.cross(&f_flange);
        let f = self.r.inverse() * f_flange;
        let t = self.r.inverse() * t_about_sensor;
        [f.x, f.y, f.z, t.x, t.y, t.z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_mount_is_the_identity_and_a_turned_one_rotates_and_moves_the_torque() {
        let w = [1.0, 2.0, 3.0, 0.1, 0.2, 0.3];
        assert_eq!(Mount::new([0.0; 3], [0.0; 3]).into_flange(w), w);
        // Yaw 90°: x → y, y → −x. Origin 0.1 m along z: τ += p × f.
        let m = Mount::new([0.0, 0.0, std::f64::consts::FRAC_PI_2], [0.0, 0.0, 0.1]);
        let g = m.into_flange(w);
        let f = [-2.0, 1.0, 3.0];
        // p × f = (0, 0, 0.1) × (−2, 1, 3) = (−0.1, −0.2, 0)
        let t = [-0.2 - 0.1, 0.1 - 0.2, 0.3];
        for (a, b) in g.iter().zip(f.iter().chain(&t)) {
            assert!((a - b).abs() < 1e-12, "{g:?}");
        }
    }

    #[test]
    fn from_flange_undoes_into_flange() {
        let m = Mount::new([0.3, -0.2, 1.1], [0.01, -0.02, 0.05]);
        let w = [1.0, -2.0, 3.0, 0.1, 0.2, -0.3];
        let back = m.from_flange(m.into_flange(w));
        for (a, b) in back.iter().zip(&w) {
            assert!((a - b).abs() < 1e-12, "{back:?}");
        }
    }
}
