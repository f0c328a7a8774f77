//! The paper's figures to set ours beside: Liu & Li 2023, Table I (simulation, S1–S4) and
//! Table II (the experiment on the AUBO-i5), as the design note transcribes them. `None`
//! where the paper gives no number (S3 says only "both faster than S1").

use crate::cycle::ControllerKind;

/// What the paper reports for one case and controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperFigures {
    pub contact_s: Option<f64>,
    /// Settling into ±5 % of f_d, measured from contact.
    pub settle_s: Option<f64>,
    /// The steady force error's amplitude, N.
    pub steady_error_n: Option<f64>,
    /// Mean square force error over the case's window, N².
    pub mse_n2: Option<f64>,
}

const NONE: PaperFigures = PaperFigures {
    contact_s: None,
    settle_s: None,
    steady_error_n: None,
    mse_n2: None,
};

const fn times(contact_s: f64, settle_s: f64) -> PaperFigures {
    PaperFigures {
        contact_s: Some(contact_s),
        settle_s: Some(settle_s),
        steady_error_n: None,
        mse_n2: None,
    }
}

/// The paper's figures for `case` (`s1` … `s4`, `experiment`), or all `None`.
pub fn figures(case: &str, controller: ControllerKind) -> PaperFigures {
    use ControllerKind::{Aac, Saac};
    match (case, controller) {
        ("s1", Saac) => times(0.3, 2.2),
        ("s1", Aac) => times(0.9, 3.3),
        // "Contact as S1".
        ("s2", Saac) => times(0.3, 1.7),
        ("s2", Aac) => times(0.9, 2.6),
        ("s4", Saac) => PaperFigures {
            steady_error_n: Some(0.2),
            mse_n2: Some(0.0174),
            ..NONE
        },
        ("s4", Aac) => PaperFigures {
            steady_error_n: Some(0.5),
            mse_n2: Some(0.0721),
            ..NONE
        },
        ("experiment", Saac) => PaperFigures {
            steady_error_n: Some(0.05),
            mse_n2: Some(7.38e-4),
            ..times(0.5, 0.9)
        },
        ("experiment", Aac) => PaperFigures {
            steady_error_n: Some(0.3),
            mse_n2: Some(5.4e-3),
            ..times(1.3, 1.8)
        },
        _ => NONE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_the_design_notes() {
        assert_eq!(figures("s1", ControllerKind::Aac).settle_s, Some(3.3));
        assert_eq!(figures("s4", ControllerKind::Saac).mse_n2, Some(0.0174));
        assert_eq!(figures("experiment", ControllerKind::Aac).contact_s, Some(1.3));
        assert_eq!(figures("s3", ControllerKind::Saac), NONE);
        assert_eq!(figures("s1", ControllerKind::Ac), NONE);
    }
}
