//! The surface the tool presses on: the paper's massless spring, or a plate of mass
//! `m_p` on springs with a stiff one-sided tool contact.

use super::params::Environment as EnvParams;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Environment {
    params: EnvParams,
    x_e_m: f64,
    /// Plate position and speed (spring plate only; the ideal spring has no state).
    pub plate_m: f64,
    pub plate_v_m_per_s: f64,
    /// Contact force of the last sub-step.
    pub force_n: f64,
}

/// Regularisation speed of the Coulomb friction: `μ · tanh(v / V)` has no stick-slip
/// discontinuity for the explicit integrator to chatter on.
const FRICTION_SPEED_M_PER_S: f64 = 1e-4;

impl Environment {
    pub fn new(params: EnvParams, x_e_m: f64) -> Self {
        Environment {
            params,
            x_e_m,
            plate_m: x_e_m,
            plate_v_m_per_s: 0.0,
            force_n: 0.0,
        }
    }

    /// The surface's rest position under the tool (it moves as the tool crosses the part).
    pub fn set_rest(&mut self, x_e_m: f64) {
        self.x_e_m = x_e_m;
    }

    /// Advance one sub-step `h_s` with the tool at `x_m` moving at `v_m_per_s`, stiffness `k_e`.
    pub fn substep(&mut self, x_m: f64, v_m_per_s: f64, k_e_n_per_m: f64, h_s: f64) {
        match self.params {
            EnvParams::Ideal => {
                self.force_n = if x_m < self.x_e_m {
                    k_e_n_per_m * (self.x_e_m - x_m)
                } else {
                    0.0
                };
            }
            EnvParams::SpringPlate {
                plate_mass_kg,
                plate_damping_n_s_per_m,
                friction_n,
                contact_stiffness_n_per_m,
                contact_damping_n_s_per_m,
            } => {
                let pen_m = self.plate_m - x_m;
                self.force_n = if pen_m > 0.0 {
                    // One-sided: the contact pushes and never pulls, also while separating fast.
                    (contact_stiffness_n_per_m * pen_m
                        + contact_damping_n_s_per_m * (self.plate_v_m_per_s - v_m_per_s))
                        .max(0.0)
                } else {
                    0.0
                };
                let spring_n = -k_e_n_per_m * (self.plate_m - self.x_e_m);
                let damper_n = -plate_damping_n_s_per_m * self.plate_v_m_per_s;
                let friction = -friction_n * (self.plate_v_m_per_s / FRICTION_SPEED_M_PER_S).tanh();
                let a = (spring_n + damper_n + friction - self.force_n) / plate_mass_kg;
                self.plate_v_m_per_s += h_s * a;
                self.plate_m += h_s * self.plate_v_m_per_s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_spring_by_hand() {
        let mut e = Environment::new(EnvParams::Ideal, -0.27);
        e.substep(-0.28, 0.0, 1000.0, 0.001);
        assert!((e.force_n - 10.0).abs() < 1e-9);
        e.substep(-0.26, 0.0, 1000.0, 0.001);
        assert_eq!(e.force_n, 0.0);
    }

    #[test]
    fn plate_settles_at_the_series_stiffness() {
        // k_e = 1000, k_c = 1e5 in series: k = 1/(1/1000 + 1/1e5) = 990.099 N/m.
        // Tool held 10 mm below the rest position → f = 9.90099 N.
        let p = EnvParams::SpringPlate {
            plate_mass_kg: 2.0,
            plate_damping_n_s_per_m: 100.0,
            friction_n: 0.0,
            contact_stiffness_n_per_m: 1e5,
            contact_damping_n_s_per_m: 50.0,
        };
        let mut e = Environment::new(p, 0.0);
        for _ in 0..400_000 {
            e.substep(-0.01, 0.0, 1000.0, 2.5e-5);
        }
        assert!((e.force_n - 9.90099).abs() < 1e-4, "{}", e.force_n);
        assert!((e.plate_m - (-0.01 + 9.90099 / 1e5)).abs() < 1e-8);
    }

    #[test]
    fn contact_never_pulls() {
        let p = EnvParams::SpringPlate {
            plate_mass_kg: 1.0,
            plate_damping_n_s_per_m: 0.0,
            friction_n: 0.0,
            contact_stiffness_n_per_m: 1e4,
            contact_damping_n_s_per_m: 1e4,
        };
        let mut e = Environment::new(p, 0.0);
        // Tool slightly inside the plate but leaving fast: damping would pull; it must not.
        e.substep(-1e-4, 10.0, 1000.0, 1e-5);
        assert_eq!(e.force_n, 0.0);
    }
}
