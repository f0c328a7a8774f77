//! A path's geometry as straight strokes. A raster's lines are its passes; the short
//! step-overs between them are strokes too (the tool stays in contact), but not passes.

/// The path's shape, as the `[path]` table gives it (see `spec::Path::geometry`).
#[derive(Debug, Clone, PartialEq)]
pub enum PathKind {
    /// Back-and-forth lines over a rectangle, `pitch_m` apart, along x first.
    Raster {
        origin_m: [f64; 2],
        size_m: [f64; 2],
        pitch_m: f64,
    },
    /// One straight stroke.
    Line { from_m: [f64; 2], to_m: [f64; 2] },
    /// Strokes through the points in order.
    Waypoints { points_m: Vec<[f64; 2]> },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    pub from_m: [f64; 2],
    pub to_m: [f64; 2],
    /// Index of the pass it belongs to, `None` for a step-over.
    pub pass: Option<usize>,
}

impl Stroke {
    pub fn length_m(&self) -> f64 {
        (self.to_m[0] - self.from_m[0]).hypot(self.to_m[1] - self.from_m[1])
    }

    /// The point at distance `s_m` from its start (clamped to the stroke).
    pub fn at(&self, s_m: f64) -> [f64; 2] {
        let l = self.length_m();
        let u = if l > 0.0 { (s_m / l).clamp(0.0, 1.0) } else { 0.0 };
        [
            self.from_m[0] + u * (self.to_m[0] - self.from_m[0]),
            self.from_m[1] + u * (self.to_m[1] - self.from_m[1]),
        ]
    }
}

/// The strokes of one run through the path.
pub fn strokes(kind: &PathKind) -> Vec<Stroke> {
    match kind {
        PathKind::Raster {
            origin_m,
            size_m,
            pitch_m,
        } => {
            // Lines at y = y0, y0 + pitch, …, and one at the far edge if the pitch does not
            // land on it, so the whole rectangle is covered.
            let [x0, y0] = *origin_m;
            let [w, h] = *size_m;
            let mut ys: Vec<f64> = (0..)
                .map(|i| y0 + i as f64 * pitch_m)
                .take_while(|y| *y <= y0 + h + 1e-9)
                .collect();
            if ys.last().is_some_and(|y| y0 + h - y > 1e-9) {
                ys.push(y0 + h);
            }
            let mut out = Vec::new();
            for (i, y) in ys.iter().enumerate() {
                let (a, b) = if i % 2 == 0 { (x0, x0 + w) } else { (x0 + w, x0) };
                if i > 0 {
                    out.push(Stroke {
                        from_m: [a, ys[i - 1]],
                        to_m: [a, *y],
                        pass: None,
                    });
                }
                out.push(Stroke {
                    from_m: [a, *y],
                    to_m: [b, *y],
                    pass: Some(i),
                });
            }
            out
        }
        PathKind::Line { from_m, to_m } => vec![Stroke {
            from_m: *from_m,
            to_m: *to_m,
            pass: Some(0),
        }],
        PathKind::Waypoints { points_m } => points_m
            .windows(2)
            .enumerate()
            .map(|(i, w)| Stroke {
                from_m: w[0],
                to_m: w[1],
                pass: Some(i),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raster_by_hand() {
        // 0.10 × 0.025 m at pitch 0.01: lines at y = 0, 0.01, 0.02 and the edge 0.025.
        let s = strokes(&PathKind::Raster {
            origin_m: [0.0, 0.0],
            size_m: [0.10, 0.025],
            pitch_m: 0.01,
        });
        let passes: Vec<_> = s.iter().filter(|k| k.pass.is_some()).collect();
        assert_eq!(passes.len(), 4);
        assert_eq!(s.len(), 7, "4 lines and 3 step-overs");
        assert_eq!((s[0].from_m, s[0].to_m), ([0.0, 0.0], [0.10, 0.0]));
        assert_eq!(
            (s[1].from_m, s[1].to_m, s[1].pass),
            ([0.10, 0.0], [0.10, 0.01], None)
        );
        assert_eq!((s[2].from_m, s[2].to_m), ([0.10, 0.01], [0.0, 0.01]));
        // The fourth line runs back: from (0.10, 0.025) to (0, 0.025).
        assert!((s[6].to_m[1] - 0.025).abs() < 1e-12 && s[6].to_m[0] == 0.0 && s[6].from_m[0] == 0.10);
        let total: f64 = s.iter().map(Stroke::length_m).sum();
        // 4 × 0.10 of lines + 0.025 of step-overs.
        assert!((total - 0.425).abs() < 1e-12);
        // Every stroke starts where the one before ended: the tool never jumps.
        for w in s.windows(2) {
            assert_eq!(w[0].to_m, w[1].from_m);
        }
    }

    #[test]
    fn line_and_waypoints() {
        let l = strokes(&PathKind::Line {
            from_m: [0.0, 0.0],
            to_m: [0.03, 0.04],
        });
        assert_eq!(l.len(), 1);
        assert!((l[0].length_m() - 0.05).abs() < 1e-15);
        assert_eq!(l[0].at(0.025), [0.015, 0.02]);
        assert_eq!(l[0].at(1.0), [0.03, 0.04]);
        let w = strokes(&PathKind::Waypoints {
            points_m: vec![[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]],
        });
        assert_eq!(w.len(), 2);
        assert_eq!(w[1].pass, Some(1));
    }
}
