//! The segments of a report as a text table, one row each, times from the run's start
//! and figures from the segment's own start.

use crate::metrics::segments::{Cause, Segment};

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
}

/// What started the segment, in a few words.
pub fn cause_text(c: Cause) -> String {
    match c {
        Cause::Start => "start".into(),
        Cause::Switch(k) => format!("switch {k}"),
        Cause::SetPoint(f) => format!("f_d {f} N"),
    }
}

pub fn table(segments: &[Segment]) -> String {
    let mut s = format!(
        "{:>3}  {:<12} {:<5} {:>9} {:>9} {:>9} {:>9} {:>11}  {:<17} {:>10} {:>10}\n",
        "seg",
        "cause",
        "ctrl",
        "from s",
        "to s",
        "contact s",
        "settle s",
        "overshoot N",
        "steady window s",
        "MSE N²",
        "max|e_f| N"
    );
    for (i, g) in segments.iter().enumerate() {
        let steady = match g.steady_s {
            _ if g.on_path => "the path".to_string(),
            Some([a, b]) => format!("{a:.3}–{b:.3}"),
            None => "never settled".to_string(),
        };
        s.push_str(&format!(
            "{:>3}  {:<12} {:<5} {:>9.3} {:>9.3} {:>9} {:>9} {:>11.4}  {:<17} {:>10} {:>10}\n",
            i + 1,
            cause_text(g.cause),
            g.controller.name(),
            g.t0_s,
            g.t1_s,
            opt(g.t_contact_s, 3),
            opt(g.t_settle_s, 3),
            g.overshoot_n,
            steady,
            g.mse_n2.map_or_else(|| "-".to_string(), |x| format!("{x:.3e}")),
            opt(g.max_abs_error_n, 4),
        ));
    }
    if segments.is_empty() {
        s.push_str("  (none: the force loop never ran)\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::ControllerKind;

    #[test]
    fn one_row_a_segment() {
        let g = Segment {
            cause: Cause::SetPoint(11.0),
            controller: ControllerKind::Aac,
            start: 0,
            end: 10,
            t0_s: 2.5,
            t1_s: 7.0,
            t_contact_s: Some(0.0),
            t_settle_s: Some(0.4),
            overshoot_n: 0.25,
            steady_s: Some([4.95, 7.0]),
            on_path: false,
            mse_n2: Some(0.0025),
            max_abs_error_n: Some(0.125),
        };
        let t = table(&[g]);
        let row = t.lines().nth(1).unwrap();
        assert!(row.contains("f_d 11 N"), "{t}");
        assert!(
            row.contains("4.950–7.000") && row.contains("2.500e-3") && row.contains("0.1250"),
            "{t}"
        );
        assert!(table(&[]).contains("never ran"));
    }
}
