//! The built-in simulated cell: servo, environment and force sensor, advanced one
//! control period per command. Deterministic for a given seed.

pub mod environment;
pub mod fault;
pub mod params;
pub mod rng;
pub mod schedule;
pub mod sensor;
pub mod servo;
pub mod surface;
mod tagged;

use crate::control::Feedback;
use environment::Environment;
use fault::FaultInjector;
use params::SimParams;
use rng::Rng;
use sensor::Sensor;
use servo::Servo;

#[derive(Debug, Clone)]
pub struct Simulator {
    params: SimParams,
    period_s: f64,
    t_s: f64,
    /// Periods advanced: the index of the period whose feedback is read next.
    n: u64,
    rng: Rng,
    servo: Servo,
    env: Environment,
    sensor: Sensor,
    faults: FaultInjector,
    /// The tool's lateral position over the part (the lateral axes follow exactly).
    lateral_m: [f64; 2],
}

impl Simulator {
    /// A cell at rest under the tool's start height, stepped every `period_s`.
    pub fn new(s: &SimParams, period_s: f64, start_x_m: f64) -> Self {
        let mut sim = Simulator {
            params: s.clone(),
            period_s,
            t_s: 0.0,
            n: 0,
            rng: Rng::new(s.seed),
            servo: Servo::new(s.servo, start_x_m),
            // The plate starts at rest under the tool's start position.
            env: Environment::new(s.environment, s.x_e_m + s.surface.height_m([0.0, 0.0])),
            sensor: Sensor::new(s.sensor, period_s),
            faults: FaultInjector::new(&s.fault, period_s),
            lateral_m: [0.0, 0.0],
        };
        // Settle the contact state at the start position without advancing time.
        let k = sim.k_at(0.0);
        sim.env.substep(sim.servo.x_m, 0.0, k, 0.0);
        sim
    }

    /// Simulated time.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The true contact force (what the sensor would read without bias or noise).
    pub fn true_force_n(&self) -> f64 {
        self.env.force_n
    }

    /// The true stiffness now, under the tool.
    pub fn k_e_n_per_m(&self) -> f64 {
        self.k_at(self.t_s)
    }

    fn k_at(&self, t_s: f64) -> f64 {
        self.params.stiffness.at(t_s) * self.params.surface.k_factor(self.lateral_m)
    }

    /// Move the tool over the part: the surface's height and stiffness under it change.
    pub fn set_lateral(&mut self, xy_m: [f64; 2]) {
        if xy_m.iter().all(|v| v.is_finite()) {
            self.lateral_m = xy_m;
            self.env
                .set_rest(self.params.x_e_m + self.params.surface.height_m(xy_m));
        }
    }

    pub fn lateral_m(&self) -> [f64; 2] {
        self.lateral_m
    }

    /// What the robot and the sensor report now.
    pub fn measure(&mut self) -> Feedback {
        Feedback {
            x_m: self.servo.x_m,
            f_n: self.sensor.read(self.env.force_n, &mut self.rng),
        }
    }

    /// What the backend reports: the true sensor path (`measure`) with the profile's
    /// injected faults applied; `None` is a dropout (no fresh sample). Once a period.
    pub fn report(&mut self) -> Option<Feedback> {
        // Measured even when a fault hides it, so the sensor filter and the noise stream
        // run on exactly as without the fault.
        let truth = self.measure();
        self.faults.apply(self.n, truth)
    }

    /// Apply the command for the coming period and advance to its end.
    pub fn advance(&mut self, x_c_m: f64) {
        self.servo.command(x_c_m);
        let n = self.params.substeps.max(1);
        let h = self.period_s / f64::from(n);
        for i in 0..n {
            let t = self.t_s + h * f64::from(i);
            self.servo.substep(h);
            let k = self.k_at(t);
            self.env.substep(self.servo.x_m, self.servo.v_m_per_s, k, h);
        }
        self.t_s += self.period_s;
        self.n += 1;
        // The force the sensor sees at the new instant (ideal spring: at the new position).
        let k = self.k_at(self.t_s);
        if matches!(self.params.environment, params::Environment::Ideal) {
            self.env.substep(self.servo.x_m, self.servo.v_m_per_s, k, 0.0);
        }
    }
}
