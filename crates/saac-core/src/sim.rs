//! The built-in simulated cell: servo, environment and force sensor, advanced one
//! control period per command. Deterministic for a given seed.

pub mod contact;
pub mod environment;
pub mod fault;
pub mod params;
pub mod rng;
pub mod schedule;
pub mod sensor;
pub mod servo;
pub mod servoj;
pub mod surface;
mod tagged;

use crate::control::Feedback;
use contact::Contact;
use fault::FaultInjector;
use params::SimParams;
use rng::Rng;
use sensor::Sensor;
use servo::Servo;
use servoj::{ServoJ, ServoJParams};

#[derive(Debug, Clone)]
pub struct Simulator {
    params: SimParams,
    period_s: f64,
    t_s: f64,
    /// Periods advanced: the index of the period whose feedback is read next.
    n: u64,
    rng: Rng,
    servo: Servo,
    /// An ARCS profile's servoJoint law in front of the servo.
    servoj: Option<(ServoJ, ServoJParams)>,
    /// The part under the tool; the lateral axes follow the set-point exactly.
    contact: Contact,
    sensor: Sensor,
    faults: FaultInjector,
}

impl Simulator {
    /// A cell at rest under the tool's start height, stepped every `period_s`.
    pub fn new(s: &SimParams, period_s: f64, start_x_m: f64) -> Self {
        Simulator {
            params: s.clone(),
            period_s,
            t_s: 0.0,
            n: 0,
            rng: Rng::new(s.seed),
            servo: Servo::new(s.servo, start_x_m),
            servoj: s.servoj.map(|p| (ServoJ::at(start_x_m), p)),
            contact: Contact::new(s, start_x_m),
            sensor: Sensor::new(s.sensor, period_s),
            faults: FaultInjector::new(&s.fault, period_s),
        }
    }

    /// Simulated time.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The true contact force (what the sensor would read without bias or noise).
    pub fn true_force_n(&self) -> f64 {
        self.contact.force_n()
    }

    /// The true stiffness now, under the tool.
    pub fn k_e_n_per_m(&self) -> f64 {
        self.contact.k_at(self.t_s)
    }

    /// Move the tool over the part: the surface's height and stiffness under it change.
    pub fn set_lateral(&mut self, xy_m: [f64; 2]) {
        self.contact.set_lateral(xy_m);
    }

    pub fn lateral_m(&self) -> [f64; 2] {
        self.contact.lateral_m()
    }

    /// What the robot and the sensor report now.
    pub fn measure(&mut self) -> Feedback {
        Feedback {
            x_m: self.servo.x_m,
            f_n: self.sensor.read(self.contact.force_n(), &mut self.rng),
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
        let x_ref_m = match self.servoj.as_mut() {
            Some((s, p)) => s.step(x_c_m, p, self.period_s),
            None => x_c_m,
        };
        self.servo.command(x_ref_m);
        let n = self.params.substeps.max(1);
        let h = self.period_s / f64::from(n);
        for i in 0..n {
            let t = self.t_s + h * f64::from(i);
            self.servo.substep(h);
            self.contact.substep(self.servo.x_m, self.servo.v_m_per_s, t, h);
        }
        self.t_s += self.period_s;
        self.n += 1;
        // The force the sensor sees at the new instant (ideal spring: at the new position).
        self.contact
            .end_period(self.servo.x_m, self.servo.v_m_per_s, self.t_s);
    }
}
