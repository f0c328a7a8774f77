//! The admittance model `m ë + b ė + k e = u` (eqs. 3 and 20), one semi-implicit
//! Euler step per period: `ë`, then `ė`, then `e` (design note, section 3.4).

use super::params::Gains;

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Admittance {
    /// `e = x_d − x_c`.
    pub e_m: f64,
    pub de_m_per_s: f64,
}

impl Admittance {
    /// Advance by one period `t_s` under input force `u_n`; returns `ë`.
    pub fn step(&mut self, u_n: f64, g: &Gains, period_s: f64) -> f64 {
        let dde = (u_n - g.b_n_s_per_m * self.de_m_per_s - g.k_n_per_m * self.e_m) / g.m_kg;
        self.de_m_per_s += period_s * dde;
        self.e_m += period_s * self.de_m_per_s;
        dde
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> Gains {
        Gains::EXAMPLE
    }

    #[test]
    fn one_step_by_hand() {
        // From rest, u = 10 N: ë = 10/5 = 2, ė = 0.005·2 = 0.01, e = 0.005·0.01 = 5e-5.
        let mut a = Admittance::default();
        let dde = a.step(10.0, &gains(), 0.005);
        assert_eq!(dde, 2.0);
        assert!((a.de_m_per_s - 0.01).abs() < 1e-15);
        assert!((a.e_m - 5e-5).abs() < 1e-18);
        // Second step: ë = (10 − 600·0.01 − 1000·5e-5)/5 = (10 − 6 − 0.05)/5 = 0.79.
        let dde = a.step(10.0, &gains(), 0.005);
        assert!((dde - 0.79).abs() < 1e-12);
        assert!((a.de_m_per_s - (0.01 + 0.005 * 0.79)).abs() < 1e-15);
    }

    #[test]
    fn settles_at_u_over_k() {
        let mut a = Admittance::default();
        for _ in 0..20_000 {
            a.step(10.0, &gains(), 0.005);
        }
        assert!((a.e_m - 0.01).abs() < 1e-9, "e = {}", a.e_m);
    }
}
