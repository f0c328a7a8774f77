//! The part under the tool, along its normal: the surface's rest position (`x_e` plus the
//! surface's height under the tool), its stiffness (the schedule times the surface's
//! factor there) and the environment's dynamics. The 1-D simulator and the emulators' arm
//! (`arm::plant`, which finds the tool by the forward kinematics) press on the same one.

use super::environment::Environment;
use super::params::{Environment as EnvParams, SimParams, StiffnessSchedule};
use super::surface::Surface;

#[derive(Debug, Clone)]
pub struct Contact {
    x_e_m: f64,
    surface: Surface,
    stiffness: StiffnessSchedule,
    ideal: bool,
    env: Environment,
    /// The tool's lateral position over the part.
    lateral_m: [f64; 2],
}

impl Contact {
    /// The part at rest under a tool at `x0_m` over lateral (0, 0), at time 0.
    pub fn new(s: &SimParams, x0_m: f64) -> Contact {
        let mut c = Contact {
            x_e_m: s.x_e_m,
            surface: s.surface,
            stiffness: s.stiffness.clone(),
            ideal: matches!(s.environment, EnvParams::Ideal),
            // The plate starts at rest under the tool's start position.
            env: Environment::new(s.environment, s.x_e_m + s.surface.height_m([0.0, 0.0])),
            lateral_m: [0.0, 0.0],
        };
        // Settle the contact state at the start position without advancing time.
        let k = c.k_at(0.0);
        c.env.substep(x0_m, 0.0, k, 0.0);
        c
    }

    /// The stiffness under the tool at time `t_s`.
    pub fn k_at(&self, t_s: f64) -> f64 {
        self.stiffness.at(t_s) * self.surface.k_factor(self.lateral_m)
    }

    /// The tool is over `xy_m` now: the surface's height and stiffness under it change.
    pub fn set_lateral(&mut self, xy_m: [f64; 2]) {
        if xy_m.iter().all(|v| v.is_finite()) {
            self.lateral_m = xy_m;
            self.env.set_rest(self.x_e_m + self.surface.height_m(xy_m));
        }
    }

    pub fn lateral_m(&self) -> [f64; 2] {
        self.lateral_m
    }

    /// One sub-step `h_s` at time `t_s` with the tool at `x_m` moving at `v_m_per_s`.
    pub fn substep(&mut self, x_m: f64, v_m_per_s: f64, t_s: f64, h_s: f64) {
        let k = self.k_at(t_s);
        self.env.substep(x_m, v_m_per_s, k, h_s);
    }

    /// The period ended at `t_s` with the tool at `x_m`: an ideal spring's force is the
    /// one at the new position (a plate's is its last sub-step's).
    pub fn end_period(&mut self, x_m: f64, v_m_per_s: f64, t_s: f64) {
        if self.ideal {
            self.substep(x_m, v_m_per_s, t_s, 0.0);
        }
    }

    /// The contact force now (what a perfect sensor would read).
    pub fn force_n(&self) -> f64 {
        self.env.force_n
    }
}
