//! The phases a run went through in a window, as background spans.

use super::chart::Shade;
use super::style;
use crate::cycle::Cycle;

/// Spans of equal phase over `cycles` (in time order), shifted by `-offset_s`: each from
/// its first period to the next span's first (the last to the last period).
pub fn phases(cycles: &[Cycle], offset_s: f64) -> Vec<Shade> {
    let mut out: Vec<Shade> = Vec::new();
    let mut start: Option<&Cycle> = None;
    for c in cycles {
        match start {
            Some(s) if s.phase == c.phase => {}
            Some(s) => {
                out.push(span(s, c.t_s, offset_s));
                start = Some(c);
            }
            None => start = Some(c),
        }
    }
    if let (Some(s), Some(last)) = (start, cycles.last()) {
        out.push(span(s, last.t_s, offset_s));
    }
    out
}

fn span(first: &Cycle, end_s: f64, offset_s: f64) -> Shade {
    Shade {
        x0: first.t_s - offset_s,
        x1: end_s - offset_s,
        label: first.phase.name().to_string(),
        colour: style::phase(first.phase),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Phase;

    #[test]
    fn spans_follow_the_phase() {
        let ph = [
            Phase::Free,
            Phase::Free,
            Phase::Contact,
            Phase::Tracking,
            Phase::Tracking,
        ];
        let cycles: Vec<Cycle> = ph
            .iter()
            .enumerate()
            .map(|(n, &phase)| Cycle {
                n: n as u64,
                t_s: n as f64,
                phase,
                ..Cycle::default()
            })
            .collect();
        let s = phases(&cycles, 1.0);
        let got: Vec<(f64, f64, &str)> = s.iter().map(|s| (s.x0, s.x1, s.label.as_str())).collect();
        assert_eq!(
            got,
            vec![(-1.0, 1.0, "free"), (1.0, 2.0, "contact"), (2.0, 3.0, "tracking")]
        );
        assert!(phases(&[], 0.0).is_empty());
    }
}
