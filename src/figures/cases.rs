//! The paper's simulation cases and its experiment, as shipped profiles, and what each
//! figure shows of them.

/// One case: a shipped profile run with AAC and with SAAC.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// `s1` … `s4`, `experiment`: the figures' file names and the paper's table key.
    pub key: &'static str,
    /// In `profiles/`.
    pub profile: &'static str,
    pub title: &'static str,
    /// The force figure's time span, s: the approach and the settling, as in the paper.
    pub force_span_s: (f64, f64),
}

pub const CASES: [Case; 5] = [
    Case {
        key: "s1",
        profile: "paper-s1.toml",
        title: "S1: f_d = 10 N, k_e = 1000 N/m",
        force_span_s: (0.0, 6.0),
    },
    Case {
        key: "s2",
        profile: "paper-s2.toml",
        title: "S2: f_d = 10 N, k_e = 2000 N/m",
        force_span_s: (0.0, 6.0),
    },
    Case {
        key: "s3",
        profile: "paper-s3.toml",
        title: "S3: f_d = 20 N, k_e = 1000 N/m",
        force_span_s: (0.0, 6.0),
    },
    Case {
        key: "s4",
        profile: "paper-s4.toml",
        title: "S4: f_d = 20 N, k_e = 1000 + 50 sin(π t / 4) N/m",
        force_span_s: (0.0, 20.0),
    },
    Case {
        key: "experiment",
        profile: "paper-experiment.toml",
        title: "Experiment: the spring plate, f_d = 10 N, 0.05 N sensor noise",
        force_span_s: (0.0, 10.0),
    },
];

/// The S4 error figure's span: the paper's steady-state window.
pub const S4_ERROR_SPAN_S: (f64, f64) = (10.0, 20.0);
