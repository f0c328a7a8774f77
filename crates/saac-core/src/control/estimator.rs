//! Online estimate of the environment's stiffness and rest position (eqs. 9, 17, 18),
//! one explicit Euler step per period, clamped to the profile's ranges.

use super::params::Gains;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimator {
    pub k_hat_n_per_m: f64,
    pub x_hat_m: f64,
    pub k_range: [f64; 2],
    pub x_range: [f64; 2],
}

/// What one update did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update {
    /// Prediction error `ε = k̂_e (x̂_e − x) − f_e`, before the update.
    pub eps_n: f64,
    /// Predicted force `f̂_e = k̂_e (x̂_e − x)`, before the update.
    pub f_hat_n: f64,
    /// A clamp acted.
    pub clamped: bool,
}

impl Estimator {
    pub fn new(k_hat_n_per_m: f64, x_hat_m: f64, k_range: [f64; 2], x_range: [f64; 2]) -> Self {
        Estimator {
            k_hat_n_per_m,
            x_hat_m,
            k_range,
            x_range,
        }
    }

    /// Predicted force at position `x_m`.
    pub fn predict(&self, x_m: f64) -> f64 {
        self.k_hat_n_per_m * (self.x_hat_m - x_m)
    }

    /// One Euler step of eqs. (17)–(18) with measured `x_m`, `f_e_n`.
    pub fn update(&mut self, x_m: f64, f_e_n: f64, g: &Gains, period_s: f64) -> Update {
        let f_hat_n = self.predict(x_m);
        let eps_n = f_hat_n - f_e_n;
        let dk = g.alpha * x_m * eps_n;
        let dx = -g.beta * (eps_n / self.k_hat_n_per_m) * ((g.alpha / g.beta) * x_m * self.x_hat_m + 1.0);
        let k_new = self.k_hat_n_per_m + period_s * dk;
        let x_new = self.x_hat_m + period_s * dx;
        self.k_hat_n_per_m = k_new.clamp(self.k_range[0], self.k_range[1]);
        self.x_hat_m = x_new.clamp(self.x_range[0], self.x_range[1]);
        // NaN never passes a clamp unnoticed: it is counted as clamped and replaced.
        let clamped = self.k_hat_n_per_m != k_new || self.x_hat_m != x_new;
        if !self.k_hat_n_per_m.is_finite() {
            self.k_hat_n_per_m = self.k_range[0];
        }
        if !self.x_hat_m.is_finite() {
            self.x_hat_m = self.x_range[0];
        }
        Update {
            eps_n,
            f_hat_n,
            clamped,
        }
    }

    /// The reference that gives `f_d` on the estimated environment, eq. (19).
    pub fn reference(&self, f_d_n: f64) -> f64 {
        self.x_hat_m - f_d_n / self.k_hat_n_per_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> Gains {
        Gains::EXAMPLE
    }

    #[test]
    fn first_update_of_the_paper_case_by_hand() {
        // k̂ = 1500, x̂ = −0.25, tool at x = −0.255 in free space (f = 0).
        // ε = 1500·(−0.25 + 0.255) = 7.5
        // dk̂ = 1·(−0.255)·7.5 = −1.9125           → k̂ = 1500 − 0.005·1.9125 = 1499.9904375
        // dx̂ = −(7.5/1500)·((−0.255)(−0.25) + 1) = −0.005·1.06375 = −0.00531875
        //                                          → x̂ = −0.25 − 0.005·0.00531875 = −0.25002659375
        let mut est = Estimator::new(1500.0, -0.25, [1.0, 1e6], [-1.0, 1.0]);
        let u = est.update(-0.255, 0.0, &gains(), 0.005);
        assert!((u.eps_n - 7.5).abs() < 1e-12);
        assert!((u.f_hat_n - 7.5).abs() < 1e-12);
        assert!(!u.clamped);
        assert!((est.k_hat_n_per_m - 1_499.990_437_5).abs() < 1e-9);
        assert!((est.x_hat_m - (-0.250_026_593_75)).abs() < 1e-14);
        // eq. (19) with f_d = 10.
        assert!((est.reference(10.0) - (est.x_hat_m - 10.0 / est.k_hat_n_per_m)).abs() < 1e-15);
    }

    #[test]
    fn no_change_when_the_prediction_is_exact() {
        let mut est = Estimator::new(1000.0, -0.27, [1.0, 1e6], [-1.0, 1.0]);
        let u = est.update(-0.28, 10.0, &gains(), 0.005);
        assert!(u.eps_n.abs() < 1e-12);
        assert!((est.k_hat_n_per_m - 1000.0).abs() < 1e-9);
        assert!((est.x_hat_m + 0.27).abs() < 1e-15);
    }

    #[test]
    fn clamps_and_reports_it() {
        let mut est = Estimator::new(10.0, 0.0, [5.0, 20.0], [-0.01, 0.01]);
        // A huge positive error drives k̂ down past its floor.
        let u = est.update(-1.0, -1e6, &gains(), 0.005);
        assert!(u.clamped);
        assert!(est.k_hat_n_per_m >= 5.0 && est.k_hat_n_per_m <= 20.0);
        assert!(est.x_hat_m >= -0.01 && est.x_hat_m <= 0.01);
    }

    #[test]
    fn nan_input_is_clamped_not_propagated() {
        let mut est = Estimator::new(10.0, 0.0, [5.0, 20.0], [-0.01, 0.01]);
        let u = est.update(f64::NAN, 0.0, &gains(), 0.005);
        assert!(u.clamped);
        assert!(est.k_hat_n_per_m.is_finite() && est.x_hat_m.is_finite());
    }
}
