//! The markdown table of `saac figures`: each case's figures from this code, with the
//! paper's beside them in parentheses.

use std::fmt::Write;

use super::cases::Case;
use super::paper;
use super::simulate::SimRun;
use crate::plot::chart::Figure;

/// `0.375 (0.3)`, `0.375 (—)`, `— (0.3)`.
fn pair(ours: Option<f64>, paper: Option<f64>, digits: usize) -> String {
    let f = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"));
    format!("{} ({})", f(ours), f(paper))
}

/// Scientific, for mean squares that span six decades.
fn pair_sci(ours: Option<f64>, paper: Option<f64>) -> String {
    let f = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:.2e}"));
    format!("{} ({})", f(ours), f(paper))
}

/// The table for `runs`: each case's runs, in the order of `cases`.
pub fn markdown(cases: &[Case], runs: &[Vec<SimRun>]) -> String {
    let mut s = String::new();
    s.push_str(
        "| case | controller | contact, s | settled, s from contact | settled, s from the start | max \\|e_f\\| in the window, N | MSE in the window, N² | window, s |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for (case, runs) in cases.iter().zip(runs) {
        for r in runs {
            let m = &r.metrics;
            let p = paper::figures(case.key, r.controller);
            // Writing to a String cannot fail.
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {}–{} |",
                case.key,
                r.controller.to_string().to_uppercase(),
                pair(m.t_contact_s, p.contact_s, 3),
                pair(m.t_settle_s, p.settle_s, 2),
                pair(m.t_settle_from_start_s, p.settle_s, 2),
                pair(m.max_abs_error_n, p.steady_error_n, 3),
                pair_sci(m.mse_n2, p.mse_n2),
                m.window_s[0],
                m.window_s[1],
            );
        }
    }
    s
}

/// What a figure shows that its axes do not say.
fn caption(file: &str) -> Option<&'static str> {
    Some(match file {
        f if f.ends_with("-estimates.svg") => {
            "With Table I's α = β = 1, k̂_e hardly leaves k̂_e(0) = 1500 N/m: its update (eq. 17) is \
             α·x·ε, with x ≈ −0.27 m and ε a fraction of a newton for well under a second. x̂_e takes up \
             the difference and settles a few millimetres past x_e, where k̂_e (x̂_e − x) = f_e: the force \
             prediction converges, the pair (k̂_e, x̂_e) need not, as the paper allows."
        }
        "s4-error.svg" => {
            "SAAC's error band lies inside AAC's: the stiffness's 50 N/m swing at π/4 rad/s reaches the force \
             through the admittance, and the pre-PD term halves what is left."
        }
        f if f.ends_with("-force.svg") => {
            "The vertical lines are where each run settled: from then on the force stays within the grey band."
        }
        _ => return None,
    })
}

/// The whole page: how it was made, the table, then each figure.
pub fn page(cases: &[Case], runs: &[Vec<SimRun>], figures: &[(String, Figure)]) -> String {
    let mut s = String::from(
        "# The paper's figures, regenerated\n\n\
         Written by `saac figures --out docs/figures` from the shipped profiles (`profiles/paper-*.toml`) \
         and this code's simulator; `tests/it/figures.rs` checks that the command reproduces these files.\n\n\
         Each cell gives this code's figure, then the paper's in parentheses (Liu & Li 2023, Table I for \
         S1–S4, Table II for the experiment on the AUBO-i5; — where the paper gives none). Contact: from \
         the start to the first contact. Settling: until the force stays within ±5 % of f_d, counted from contact \
         (as the paper says it counts) and from the start; the paper's one number is set beside both. \
         The paper's \"steady error\" is set beside the largest |e_f| in the window. The experiment row is \
         this code's simulated spring plate with the paper's experiment gains and SAAC as shipped, not the \
         paper's arm.\n\n",
    );
    s.push_str(&markdown(cases, runs));
    s.push('\n');
    for (file, fig) in figures {
        let _ = writeln!(s, "## {}\n\n![{}]({file})\n", fig.title, fig.title);
        if let Some(c) = caption(file) {
            let _ = writeln!(s, "{c}\n");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_gives_ours_then_the_papers() {
        assert_eq!(pair(Some(0.375), Some(0.3), 3), "0.375 (0.300)");
        assert_eq!(pair(None, Some(0.3), 2), "— (0.30)");
        assert_eq!(pair(Some(1.5), None, 2), "1.50 (—)");
        assert_eq!(pair_sci(Some(0.013551), Some(0.0174)), "1.36e-2 (1.74e-2)");
    }
}
