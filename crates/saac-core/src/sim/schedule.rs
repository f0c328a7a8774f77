//! `k_e(t)`: constant, sinusoid or steps.

use super::params::StiffnessSchedule;

impl StiffnessSchedule {
    pub fn at(&self, t_s: f64) -> f64 {
        match self {
            StiffnessSchedule::Constant { k_n_per_m } => *k_n_per_m,
            StiffnessSchedule::Sinusoid {
                k0_n_per_m,
                amplitude_n_per_m,
                omega_rad_per_s,
            } => k0_n_per_m + amplitude_n_per_m * (omega_rad_per_s * t_s).sin(),
            StiffnessSchedule::Steps { k0_n_per_m, steps } => steps
                .iter()
                .take_while(|[t, _]| *t <= t_s)
                .last()
                .map_or(*k0_n_per_m, |[_, k]| *k),
        }
    }

    /// The stiffest the schedule gets (for the integrator's stability check).
    pub fn max_n_per_m(&self) -> f64 {
        match self {
            StiffnessSchedule::Constant { k_n_per_m } => *k_n_per_m,
            StiffnessSchedule::Sinusoid {
                k0_n_per_m,
                amplitude_n_per_m,
                ..
            } => k0_n_per_m + amplitude_n_per_m.abs(),
            StiffnessSchedule::Steps { k0_n_per_m, steps } => {
                steps.iter().map(|[_, k]| *k).fold(*k0_n_per_m, f64::max)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_by_hand() {
        let c = StiffnessSchedule::Constant { k_n_per_m: 1000.0 };
        assert_eq!(c.at(3.0), 1000.0);
        // S4: 1000 + 50 sin(π t / 4): at t = 2 s, sin(π/2) = 1.
        let s = StiffnessSchedule::Sinusoid {
            k0_n_per_m: 1000.0,
            amplitude_n_per_m: 50.0,
            omega_rad_per_s: std::f64::consts::PI / 4.0,
        };
        assert!((s.at(2.0) - 1050.0).abs() < 1e-9);
        assert!((s.at(6.0) - 950.0).abs() < 1e-9);
        assert_eq!(s.max_n_per_m(), 1050.0);
        let st = StiffnessSchedule::Steps {
            k0_n_per_m: 1000.0,
            steps: vec![[5.0, 2000.0], [10.0, 500.0]],
        };
        assert_eq!(st.at(4.999), 1000.0);
        assert_eq!(st.at(5.0), 2000.0);
        assert_eq!(st.at(12.0), 500.0);
        assert_eq!(st.max_n_per_m(), 2000.0);
    }
}
