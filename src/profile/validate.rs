//! Physical validation: a value of the right type can still be nonsense (`m ≤ 0`,
//! a limit box that excludes the start position, ...).

use super::{
    Environment, Gains, Profile, Servo, SimFaultKind, StiffnessSchedule, MAX_DELAY_PERIODS, MAX_SIM_FAULTS,
};
use crate::validate::{
    self, finite, inside, non_negative, pair, positive, positive_finite, range, Check, Invalid, Num,
};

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
        validate::name(&self.name)?;
        self.validate_control()?;
        self.validate_estimates()?;
        let safe_key = self.validate_set_point_and_start()?;
        self.validate_limits(safe_key)?;
        self.validate_phase()?;
        self.validate_metrics()?;
        self.validate_safety()?;
        self.validate_sim()?;
        self.validate_cell()?;
        self.validate_can()
    }

    /// The period, the gains, the tracking schedule and the real-time priority.
    fn validate_control(&self) -> Check {
        let c = &self.control;
        positive("control.period_s", c.period_s)?;
        if c.period_s > 1.0 {
            return Err(Invalid::new(
                "control.period_s",
                Num(c.period_s),
                "must be <= 1 s",
            ));
        }
        check_gains(&c.gains)?;
        if let Some(t) = &c.tracking {
            for (key, v) in [
                ("control.tracking.k_p", t.k_p),
                ("control.tracking.k_d_s", t.k_d_s),
                ("control.tracking.b_n_s_per_m", t.b_n_s_per_m),
            ] {
                if let Some(v) = v {
                    non_negative(key, v)?;
                }
            }
            non_negative("control.tracking.dwell_s", t.dwell_s)?;
            non_negative("control.tracking.ramp_s", t.ramp_s)?;
        }
        if let Some(prio) = self.realtime.fifo_priority {
            // What SCHED_FIFO accepts on Linux (sched_get_priority_min/max).
            if !(1..=99).contains(&prio) {
                return Err(Invalid::new("realtime.fifo_priority", prio, "must be 1 to 99"));
            }
        }
        Ok(())
    }

    /// The estimator's start and clamps, AC's reference and the ė_f filter.
    fn validate_estimates(&self) -> Check {
        let c = &self.control;
        range("control.k_hat_range_n_per_m", c.k_hat_range_n_per_m)?;
        if c.k_hat_range_n_per_m[0] <= 0.0 {
            return Err(Invalid::new(
                "control.k_hat_range_n_per_m",
                pair(c.k_hat_range_n_per_m),
                "the lower end must be > 0: x_d = x̂_e - f_d / k̂_e divides by k̂_e",
            ));
        }
        positive("control.k_hat0_n_per_m", c.k_hat0_n_per_m)?;
        inside(
            "control.k_hat_range_n_per_m",
            c.k_hat_range_n_per_m,
            "control.k_hat0_n_per_m",
            c.k_hat0_n_per_m,
        )?;
        range("control.x_hat_range_m", c.x_hat_range_m)?;
        finite("control.x_hat0_m", c.x_hat0_m)?;
        inside(
            "control.x_hat_range_m",
            c.x_hat_range_m,
            "control.x_hat0_m",
            c.x_hat0_m,
        )?;
        if let Some(x) = c.ac_x_d_m {
            finite("control.ac_x_d_m", x)?;
        }
        if let Some(hz) = c.de_f_cutoff_hz {
            positive("control.de_f_cutoff_hz", hz)?;
            let nyquist = 0.5 / c.period_s;
            if hz >= nyquist {
                return Err(Invalid::new(
                    "control.de_f_cutoff_hz",
                    Num(hz),
                    format!(
                        "must be below the Nyquist rate 1/(2 control.period_s) = {} Hz",
                        Num(nyquist)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The set-point and the start; returns the key that sets the retract height, for
    /// the limits' messages.
    fn validate_set_point_and_start(&self) -> Result<&'static str, Invalid> {
        positive("set_point.f_d_n", self.set_point.f_d_n)?;
        if let Some(r) = self.set_point.f_d_rate_n_per_s {
            positive("set_point.f_d_rate_n_per_s", r)?;
        }
        finite("start.x_m", self.start.x_m)?;
        if let Some(s) = self.start.safe_x_m {
            finite("start.safe_x_m", s)?;
        }
        positive("start.retract_speed_m_per_s", self.start.retract_speed_m_per_s)?;
        Ok(if self.start.safe_x_m.is_some() {
            "start.safe_x_m"
        } else {
            "the safe height (start.x_m)"
        })
    }

    /// The phase detector's thresholds and dwells.
    fn validate_phase(&self) -> Check {
        let (p, f_d) = (&self.phase, self.set_point.f_d_n);
        positive("phase.contact_n", p.contact_n)?;
        if p.contact_n >= f_d {
            return Err(Invalid::new(
                "phase.contact_n",
                Num(p.contact_n),
                format!(
                    "must be below set_point.f_d_n = {}, or contact is never seen",
                    Num(f_d)
                ),
            ));
        }
        non_negative("phase.release_n", p.release_n)?;
        if p.release_n > p.contact_n {
            return Err(Invalid::new(
                "phase.release_n",
                Num(p.release_n),
                format!("must be <= phase.contact_n = {}", Num(p.contact_n)),
            ));
        }
        positive("phase.band_frac", p.band_frac)?;
        if p.band_frac >= 1.0 {
            return Err(Invalid::new("phase.band_frac", Num(p.band_frac), "must be < 1"));
        }
        non_negative("phase.dwell_s", p.dwell_s)?;
        non_negative("phase.release_dwell_s", p.release_dwell_s)
    }

    /// The metrics' window inside the run's length.
    fn validate_metrics(&self) -> Check {
        let m = &self.metrics;
        range("metrics.window", m.window)?;
        if m.window[0] < 0.0 {
            return Err(Invalid::new(
                "metrics.window",
                pair(m.window),
                "must start at t >= 0",
            ));
        }
        positive("metrics.duration_s", m.duration_s)?;
        if m.window[1] > m.duration_s {
            return Err(Invalid::new(
                "metrics.window",
                pair(m.window),
                format!("ends after metrics.duration_s = {}", Num(m.duration_s)),
            ));
        }
        Ok(())
    }

    /// The thresholds of the engine's safe reactions.
    fn validate_safety(&self) -> Check {
        let sf = &self.safety;
        if sf.stale_periods == 0 {
            return Err(Invalid::new("safety.stale_periods", 0, "must be >= 1"));
        }
        non_negative("safety.bad_data_hold_s", sf.bad_data_hold_s)?;
        if sf.limit_hits_to_hold == 0 {
            return Err(Invalid::new("safety.limit_hits_to_hold", 0, "must be >= 1"));
        }
        if !(1..=64).contains(&sf.missed_deadline_burst) {
            return Err(Invalid::new(
                "safety.missed_deadline_burst",
                sf.missed_deadline_burst,
                "must be 1 to 64 (misses within the last 64 periods)",
            ));
        }
        Ok(())
    }

    fn validate_limits(&self, safe_key: &str) -> Check {
        let l = &self.limits;
        let f_d = self.set_point.f_d_n;
        if let Some(b) = l.box_m {
            range("limits.box_m", b)?;
            inside("limits.box_m", b, "start.x_m", self.start.x_m)?;
            inside("limits.box_m", b, safe_key, self.safe_x_m())?;
        }
        if let Some(v) = l.v_max_m_per_s {
            positive("limits.v_max_m_per_s", v)?;
        }
        if let Some(a) = l.a_max_m_per_s2 {
            positive("limits.a_max_m_per_s2", a)?;
        }
        if let Some(f) = l.force_max_n {
            positive("limits.force_max_n", f)?;
            if f <= f_d {
                return Err(Invalid::new(
                    "limits.force_max_n",
                    Num(f),
                    format!("must exceed set_point.f_d_n = {}", Num(f_d)),
                ));
            }
        }
        if let Some(r) = l.sensor_range_n {
            positive("limits.sensor_range_n", r)?;
            // A reading past the range is bad feedback (hold), so a force limit beyond it
            // could never trip and retract.
            let (what, below) = match l.force_max_n {
                Some(f) => ("limits.force_max_n", f),
                None => ("set_point.f_d_n", f_d),
            };
            if r <= below {
                return Err(Invalid::new(
                    "limits.sensor_range_n",
                    Num(r),
                    format!("must exceed {what} = {}", Num(below)),
                ));
            }
        }
        if let Some(r) = l.position_range_m {
            range("limits.position_range_m", r)?;
            inside("limits.position_range_m", r, "start.x_m", self.start.x_m)?;
            inside("limits.position_range_m", r, safe_key, self.safe_x_m())?;
        }
        Ok(())
    }

    fn validate_sim(&self) -> Check {
        let s = &self.sim;
        s.surface
            .check()
            .map_err(|(key, v, why)| Invalid::new(key, v, why))?;
        finite("sim.x_e_m", s.x_e_m)?;
        self.validate_stiffness()?;
        // Before the plate and servo checks, which divide by it.
        if !(1..=1000).contains(&s.substeps) {
            return Err(Invalid::new("sim.substeps", s.substeps, "must be 1 to 1000"));
        }
        let h_s = self.control.period_s / f64::from(s.substeps);
        self.validate_plate(h_s)?;
        self.validate_servo(h_s)?;
        finite("sim.sensor.bias_n", s.sensor.bias_n)?;
        non_negative("sim.sensor.noise_n", s.sensor.noise_n)?;
        if let Some(hz) = s.sensor.cutoff_hz {
            positive("sim.sensor.cutoff_hz", hz)?;
        }
        // Written out with a profile (and so read back from a log's copy).
        if let Some(j) = s.servoj {
            positive_finite("sim.servoj.lookahead_s", j.lookahead_s)?;
            positive_finite("sim.servoj.gain", j.gain)?;
        }
        self.validate_faults()
    }

    /// `[sim.stiffness]`: k_e stays > 0 and its steps go forward in time.
    fn validate_stiffness(&self) -> Check {
        let s = &self.sim;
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
                        Num(*amplitude_n_per_m),
                        format!(
                            "must be smaller than sim.stiffness.k0_n_per_m = {}, or k_e reaches 0",
                            Num(*k0_n_per_m)
                        ),
                    ));
                }
            }
            StiffnessSchedule::Steps { k0_n_per_m, steps } => {
                positive("sim.stiffness.k0_n_per_m", *k0_n_per_m)?;
                let mut last_t = f64::NEG_INFINITY;
                for (i, step) in steps.iter().copied().enumerate() {
                    let key = format!("sim.stiffness.steps[{i}]");
                    let [t, k] = step;
                    if !(t.is_finite() && t >= 0.0 && k.is_finite() && k > 0.0) {
                        return Err(Invalid::new(key, pair(step), "needs [time >= 0 s, k > 0 N/m]"));
                    }
                    if t <= last_t {
                        return Err(Invalid::new(
                            key,
                            pair(step),
                            format!(
                                "step times must increase: the step before is at {} s",
                                Num(last_t)
                            ),
                        ));
                    }
                    last_t = t;
                }
            }
        }
        Ok(())
    }

    /// A spring plate integrates stably at the sub-step `h_s`.
    fn validate_plate(&self, h_s: f64) -> Check {
        let s = &self.sim;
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
            // Explicit integration of the stiff contact needs ω·h well below 1, and the
            // damping c·h/m below 2 (with margin).
            let omega = ((contact_stiffness_n_per_m + s.stiffness.max_n_per_m()) / plate_mass_kg).sqrt();
            let wh = omega * h_s;
            if wh > 0.3 {
                return Err(Invalid::new(
                    "sim.substeps",
                    s.substeps,
                    format!("too few for this plate: ω·h = {wh:.2} > 0.3; raise it or soften the contact"),
                ));
            }
            let ch = (plate_damping_n_s_per_m + contact_damping_n_s_per_m) * h_s / plate_mass_kg;
            if ch > 1.0 {
                return Err(Invalid::new(
                    "sim.substeps",
                    s.substeps,
                    format!("too few for this plate's damping: c·h/m = {ch:.2} > 1; raise it or lower the damping"),
                ));
            }
        }
        Ok(())
    }

    /// The servo integrates stably at the sub-step `h_s`, and its delay fits the buffer.
    fn validate_servo(&self, h_s: f64) -> Check {
        let s = &self.sim;
        let delay = match s.servo {
            Servo::Ideal { delay_periods } => delay_periods,
            Servo::SecondOrder {
                bandwidth_hz,
                damping_ratio,
                delay_periods,
            } => {
                positive("sim.servo.bandwidth_hz", bandwidth_hz)?;
                positive("sim.servo.damping_ratio", damping_ratio)?;
                let wh = 2.0 * std::f64::consts::PI * bandwidth_hz * h_s;
                if wh > 0.3 {
                    return Err(Invalid::new(
                        "sim.servo.bandwidth_hz",
                        Num(bandwidth_hz),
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
        Ok(())
    }

    /// `[[sim.fault]]`: times in control time, and a `value` exactly where the kind uses one
    /// (a value on a kind that ignores it is more likely a mistake than a wish).
    fn validate_faults(&self) -> Check {
        let faults = &self.sim.fault;
        if faults.len() > MAX_SIM_FAULTS {
            return Err(Invalid::new(
                "sim.fault",
                format!("{} entries", faults.len()),
                format!("at most {MAX_SIM_FAULTS}: the injector is fixed-size"),
            ));
        }
        let period_s = self.control.period_s;
        for (i, f) in faults.iter().enumerate() {
            let key = |name: &str| format!("sim.fault[{i}].{name}");
            non_negative(&key("at"), f.at)?;
            positive(&key("duration"), f.duration)?;
            // Shorter than a period, a fault could fall between two periods and never act.
            if f.duration < period_s * (1.0 - 1e-6) {
                return Err(Invalid::new(
                    key("duration"),
                    Num(f.duration),
                    format!(
                        "must be at least one control period (control.period_s = {} s)",
                        Num(period_s)
                    ),
                ));
            }
            let kind = f.kind.name();
            match (f.kind, f.value) {
                (SimFaultKind::Spike, Some(v)) => finite(&key("value"), v)?,
                (SimFaultKind::Delay, Some(v)) => {
                    let whole = v.is_finite() && v.fract() == 0.0;
                    if !(whole && v >= 1.0 && v <= f64::from(MAX_DELAY_PERIODS)) {
                        return Err(Invalid::new(
                            key("value"),
                            Num(v),
                            format!("must be a whole number of periods, 1 to {MAX_DELAY_PERIODS}"),
                        ));
                    }
                }
                (SimFaultKind::Spike | SimFaultKind::Delay, None) => {
                    let what = if f.kind == SimFaultKind::Spike {
                        "the force added, N".to_string()
                    } else {
                        format!("the delay, whole periods 1 to {MAX_DELAY_PERIODS}")
                    };
                    return Err(Invalid::new(
                        key("value"),
                        "(missing)",
                        format!("kind \"{kind}\" needs it: {what}"),
                    ));
                }
                (_, Some(v)) => {
                    return Err(Invalid::new(
                        key("value"),
                        Num(v),
                        format!("kind \"{kind}\" takes no value: remove it"),
                    ));
                }
                (_, None) => {}
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod gains_tests {
    use super::*;
    use crate::control::params::gains_ok;

    #[test]
    fn the_allocation_free_check_agrees_with_the_detailed_one() {
        let ok = Gains::EXAMPLE;
        let bad_values = [0.0, -1.0, f64::NAN, f64::INFINITY, -0.0, 1e-300];
        for i in 0..7 {
            for v in bad_values {
                let mut g = ok;
                let slot = [
                    &mut g.m_kg,
                    &mut g.b_n_s_per_m,
                    &mut g.k_n_per_m,
                    &mut g.k_p,
                    &mut g.k_d_s,
                    &mut g.alpha,
                    &mut g.beta,
                ];
                *slot.into_iter().nth(i).unwrap() = v;
                assert_eq!(gains_ok(&g).is_ok(), check_gains(&g).is_ok(), "gain {i} = {v}");
            }
        }
        assert!(gains_ok(&ok).is_ok());
    }
}
