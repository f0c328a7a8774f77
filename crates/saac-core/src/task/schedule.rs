//! The force schedule: `f_d` at a time or distance, by steps or ramps between points.

use super::spec::{ForceSchedule, Shape};

impl ForceSchedule {
    /// `f_d` at `where_` (seconds or metres, as the schedule says); validated points.
    pub fn at(&self, where_: f64) -> f64 {
        let p = &self.points;
        let Some(first) = p.first() else { return 0.0 };
        if where_ <= first[0] {
            return first[1];
        }
        for w in p.windows(2) {
            let ([a, fa], [b, fb]) = (w[0], w[1]);
            if where_ < b {
                return match self.shape {
                    Shape::Step => fa,
                    Shape::Ramp => fa + (fb - fa) * (where_ - a) / (b - a),
                };
            }
        }
        p[p.len() - 1][1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::spec::Along;

    #[test]
    fn steps_and_ramps_by_hand() {
        let points = vec![[0.0, 10.0], [0.05, 10.0], [0.10, 20.0]];
        let ramp = ForceSchedule {
            along: Along::Distance,
            shape: Shape::Ramp,
            points: points.clone(),
        };
        assert_eq!(ramp.at(0.0), 10.0);
        assert_eq!(ramp.at(0.04), 10.0);
        assert!((ramp.at(0.075) - 15.0).abs() < 1e-12);
        assert_eq!(ramp.at(0.10), 20.0);
        assert_eq!(ramp.at(5.0), 20.0);
        let step = ForceSchedule {
            along: Along::Time,
            shape: Shape::Step,
            points,
        };
        assert_eq!(step.at(0.099), 10.0);
        assert_eq!(step.at(0.10), 20.0);
    }
}
