//! Physical validation: a value of the right type can still be nonsense (`m ≤ 0`,
//! a limit box that excludes the start position, ...).

use super::error::Invalid;
use super::{Environment, Gains, Profile, Servo, StiffnessSchedule, MAX_DELAY_PERIODS};

type Check = Result<(), Invalid>;

fn finite(key: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Invalid::new(key, v, "must be a finite number"))
    }
}

fn positive(key: &str, v: f64) -> Check {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(key, v, "must be > 0"))
    }
}

fn non_negative(key: &str, v: f64) -> Check {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(key, v, "must be >= 0"))
    }
}

fn range(key: &str, r: [f64; 2]) -> Check {
    finite(key, r[0])?;
    finite(key, r[1])?;
    if r[0] < r[1] {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            format!("[{}, {}]", r[0], r[1]),
            "needs low < high",
        ))
    }
}

fn inside(key: &str, v: f64, r: [f64; 2], what: &str) -> Check {
    if v >= r[0] && v <= r[1] {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            format!("[{}, {}]", r[0], r[1]),
            format!("excludes {what} {v}"),
        ))
    }
}

/// Gains the law accepts, whether from a profile or from the operator.
pub fn check_gains(g: &Gains) -> Check {
    positive("control.gains.m_kg", g.m_kg)?;
    non_negative("control.gains.b_n_s_per_m", g.b_n_s_per_m)?;
    non_negative("control.gains.k_n_per_m", g.k_n_per_m)?;
    non_negative("control.gains.k_p", g.k_p)?;
    non_negative("control.gains.k_d_s", g.k_d_s)?;
    positive("control.gains.alpha", g.alpha)?;
    positive("control.gains.beta", g.beta)
}

impl Profile {
    pub fn validate(&self) -> Check {
        let name_ok = !self.name.is_empty()
            && self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !name_ok {
            return Err(Invalid::new(
                "name",
                format!("{:?}", self.name),
                "use letters, digits, '-' and '_' only",
            ));
        }
        let c = &self.control;
        positive("control.period_s", c.period_s)?;
        if c.period_s > 1.0 {
            return Err(Invalid::new("control.period_s", c.period_s, "must be <= 1 s"));
        }
        check_gains(&c.gains)?;
        range("control.k_hat_range_n_per_m", c.k_hat_range_n_per_m)?;
        positive("control.k_hat_range_n_per_m", c.k_hat_range_n_per_m[0])?;
        positive("control.k_hat0_n_per_m", c.k_hat0_n_per_m)?;
        inside(
            "control.k_hat_range_n_per_m",
            c.k_hat0_n_per_m,
            c.k_hat_range_n_per_m,
            "k_hat0_n_per_m",
        )?;
        range("control.x_hat_range_m", c.x_hat_range_m)?;
        finite("control.x_hat0_m", c.x_hat0_m)?;
        inside("control.x_hat_range_m", c.x_hat0_m, c.x_hat_range_m, "x_hat0_m")?;
        if let Some(x) = c.ac_x_d_m {
            finite("control.ac_x_d_m", x)?;
        }
        if let Some(hz) = c.de_f_cutoff_hz {
            positive("control.de_f_cutoff_hz", hz)?;
            let nyquist = 0.5 / c.period_s;
            if hz >= nyquist {
                return Err(Invalid::new(
                    "control.de_f_cutoff_hz",
                    hz,
                    format!("must be below the Nyquist rate {nyquist} Hz"),
                ));
            }
        }

        positive("set_point.f_d_n", self.set_point.f_d_n)?;
        if let Some(r) = self.set_point.f_d_rate_n_per_s {
            positive("set_point.f_d_rate_n_per_s", r)?;
        }

        finite("start.x_m", self.start.x_m)?;
        if let Some(s) = self.start.safe_x_m {
            finite("start.safe_x_m", s)?;
        }
        positive("start.retract_speed_m_per_s", self.start.retract_speed_m_per_s)?;

        let l = &self.limits;
        if let Some(b) = l.box_m {
            range("limits.box_m", b)?;
            inside("limits.box_m", self.start.x_m, b, "the start position start.x_m")?;
            inside("limits.box_m", self.safe_x_m(), b, "the safe height")?;
        }
        if let Some(v) = l.v_max_m_per_s {
            positive("limits.v_max_m_per_s", v)?;
        }
        if let Some(a) = l.a_max_m_per_s2 {
            positive("limits.a_max_m_per_s2", a)?;
        }
        if let Some(f) = l.force_max_n {
            positive("limits.force_max_n", f)?;
            if f <= self.set_point.f_d_n {
                return Err(Invalid::new(
                    "limits.force_max_n",
                    f,
                    format!("must exceed set_point.f_d_n = {}", self.set_point.f_d_n),
                ));
            }
        }
        if let Some(r) = l.sensor_range_n {
            positive("limits.sensor_range_n", r)?;
        }
        if let Some(r) = l.position_range_m {
            range("limits.position_range_m", r)?;
            inside(
                "limits.position_range_m",
                self.start.x_m,
                r,
                "the start position start.x_m",
            )?;
        }

        let p = &self.phase;
        positive("phase.contact_n", p.contact_n)?;
        non_negative("phase.release_n", p.release_n)?;
        if p.release_n > p.contact_n {
            return Err(Invalid::new(
                "phase.release_n",
                p.release_n,
                format!("must be <= phase.contact_n = {}", p.contact_n),
            ));
        }
        positive("phase.band_frac", p.band_frac)?;
        if p.band_frac >= 1.0 {
            return Err(Invalid::new("phase.band_frac", p.band_frac, "must be < 1"));
        }
        non_negative("phase.dwell_s", p.dwell_s)?;
        non_negative("phase.release_dwell_s", p.release_dwell_s)?;

        let m = &self.metrics;
        non_negative("metrics.window", m.window[0])?;
        range("metrics.window", m.window)?;
        positive("metrics.duration_s", m.duration_s)?;

        self.validate_sim()
    }

    fn validate_sim(&self) -> Check {
        let s = &self.sim;
        finite("sim.x_e_m", s.x_e_m)?;
        match &s.stiffness {
            StiffnessSchedule::Constant { k_n_per_m } => positive("sim.stiffness.k_n_per_m", *k_n_per_m)?,
            StiffnessSchedule::Sinusoid {
                k0_n_per_m,
                amplitude_n_per_m,
                omega_rad_per_s,
            } => {
                positive("sim.stiffness.k0_n_per_m", *k0_n_per_m)?;
                finite("sim.stiffness.amplitude_n_per_m", *amplitude_n_per_m)?;
                finite("sim.stiffness.omega_rad_per_s", *omega_rad_per_s)?;
                if amplitude_n_per_m.abs() >= *k0_n_per_m {
                    return Err(Invalid::new(
                        "sim.stiffness.amplitude_n_per_m",
                        amplitude_n_per_m,
                        "must be smaller than k0_n_per_m, or the spring goes non-positive",
                    ));
                }
            }
            StiffnessSchedule::Steps { k0_n_per_m, steps } => {
                positive("sim.stiffness.k0_n_per_m", *k0_n_per_m)?;
                let mut last_t = f64::NEG_INFINITY;
                for (i, [t, k]) in steps.iter().copied().enumerate() {
                    let key = format!("sim.stiffness.steps[{i}]");
                    non_negative(&key, t)?;
                    positive(&key, k)?;
                    if t <= last_t {
                        return Err(Invalid::new(key, t, "step times must increase"));
                    }
                    last_t = t;
                }
            }
        }
        if let Environment::SpringPlate {
            plate_mass_kg,
            plate_damping_n_s_per_m,
            friction_n,
            contact_stiffness_n_per_m,
            contact_damping_n_s_per_m,
        } = s.environment
        {
            positive("sim.environment.plate_mass_kg", plate_mass_kg)?;
            non_negative("sim.environment.plate_damping_n_s_per_m", plate_damping_n_s_per_m)?;
            non_negative("sim.environment.friction_n", friction_n)?;
            positive(
                "sim.environment.contact_stiffness_n_per_m",
                contact_stiffness_n_per_m,
            )?;
            non_negative(
                "sim.environment.contact_damping_n_s_per_m",
                contact_damping_n_s_per_m,
            )?;
            // Explicit integration of the stiff contact needs ω·h well below 1.
            let omega = ((contact_stiffness_n_per_m + s.stiffness.max_n_per_m()) / plate_mass_kg).sqrt();
            let wh = omega * self.control.period_s / f64::from(s.substeps.max(1));
            if wh > 0.3 {
                return Err(Invalid::new(
                    "sim.substeps",
                    s.substeps,
                    format!("too few for this plate: ω·h = {wh:.2} > 0.3; raise it or soften the contact"),
                ));
            }
        }
        if !(1..=1000).contains(&s.substeps) {
            return Err(Invalid::new("sim.substeps", s.substeps, "must be 1 to 1000"));
        }
        let delay = match s.servo {
            Servo::Ideal { delay_periods } => delay_periods,
            Servo::SecondOrder {
                bandwidth_hz,
                damping_ratio,
                delay_periods,
            } => {
                positive("sim.servo.bandwidth_hz", bandwidth_hz)?;
                positive("sim.servo.damping_ratio", damping_ratio)?;
                let wh = 2.0 * std::f64::consts::PI * bandwidth_hz * self.control.period_s
                    / f64::from(s.substeps.max(1));
                if wh > 0.3 {
                    return Err(Invalid::new(
                        "sim.servo.bandwidth_hz",
                        bandwidth_hz,
                        format!("too fast for sim.substeps = {}: ω·h = {wh:.2} > 0.3", s.substeps),
                    ));
                }
                delay_periods
            }
        };
        if delay > MAX_DELAY_PERIODS {
            return Err(Invalid::new(
                "sim.servo.delay_periods",
                delay,
                format!("must be <= {MAX_DELAY_PERIODS}"),
            ));
        }
        finite("sim.sensor.bias_n", s.sensor.bias_n)?;
        non_negative("sim.sensor.noise_n", s.sensor.noise_n)?;
        if let Some(hz) = s.sensor.cutoff_hz {
            positive("sim.sensor.cutoff_hz", hz)?;
        }
        Ok(())
    }
}
