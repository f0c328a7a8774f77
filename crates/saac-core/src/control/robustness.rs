//! The robustness window of the surface estimate (Liu & Li 2023, eq. 55): with an error
//! `Δx_e = x_e − x̂_e` in the estimated rest position, the laws reach contact and track
//! `f_d` while `−(k + k_p k_e) f_d / (k k_e) < Δx_e < k_p f_d / k`. Measured
//! (docs/robustness.md): it holds for frozen estimates, whose contact limit is its lower
//! bound; the adapting laws track far beyond it.

use super::params::Gains;
use crate::cycle::ControllerKind;

/// The bounds `(lower, upper)` of `Δx_e` in m, for admittance stiffness `k`, pre-gain
/// `k_p`, surface stiffness `k_e` and force target `f_d`. A bound the formula leaves
/// unlimited (k = 0, k_e = 0) is infinite.
pub fn window_m(k_n_per_m: f64, k_p: f64, k_e_n_per_m: f64, f_d_n: f64) -> (f64, f64) {
    let upper = if k_n_per_m > 0.0 {
        k_p * f_d_n / k_n_per_m
    } else {
        f64::INFINITY
    };
    let denom = k_n_per_m * k_e_n_per_m;
    let lower = if denom > 0.0 {
        -(k_n_per_m + k_p * k_e_n_per_m) * f_d_n / denom
    } else {
        f64::NEG_INFINITY
    };
    (lower, upper)
}

/// The window for the law in force, with `k̂_e` for the unknown `k_e`: SAAC uses its
/// `k_p`; AAC is SAAC with `k_p = 1, k_d = 0`; AC adapts nothing, so it has none.
pub fn window_for(law: ControllerKind, g: &Gains, k_hat_n_per_m: f64, f_d_n: f64) -> Option<(f64, f64)> {
    let k_p = match law {
        ControllerKind::Saac => g.k_p,
        ControllerKind::Aac => 1.0,
        ControllerKind::Ac => return None,
    };
    Some(window_m(g.k_n_per_m, k_p, k_hat_n_per_m, f_d_n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        // k = 1500, k_p = 5, k_e = 2000, f_d = 10:
        // lower = −(1500 + 10000)·10 / (1500·2000) = −0.038333…, upper = 50/1500 = 0.03333…
        let (lo, hi) = window_m(1500.0, 5.0, 2000.0, 10.0);
        assert!((lo + 115.0 / 3000.0).abs() < 1e-15, "{lo}");
        assert!((hi - 1.0 / 30.0).abs() < 1e-15, "{hi}");
        // A hard surface: the lower bound tends to −k_p f_d / k (eq. 57).
        let (lo, _) = window_m(1500.0, 5.0, 1e12, 10.0);
        assert!((lo + 50.0 / 1500.0).abs() < 1e-9);
        assert_eq!(
            window_m(0.0, 5.0, 2000.0, 10.0),
            (f64::NEG_INFINITY, f64::INFINITY)
        );
    }

    #[test]
    fn per_law() {
        let g = Gains::EXAMPLE;
        assert_eq!(window_for(ControllerKind::Ac, &g, 1000.0, 10.0), None);
        // AAC: k_p = 1: upper = 10/1000, lower = −(1000 + 1000)·10 / 1e6.
        assert_eq!(
            window_for(ControllerKind::Aac, &g, 1000.0, 10.0),
            Some((-0.02, 0.01))
        );
        assert_eq!(
            window_for(ControllerKind::Saac, &g, 1000.0, 10.0),
            Some((-0.04, 0.03))
        );
    }
}
