//! Motion along the strokes: each stroke starts and ends at rest, speeds up at the
//! acceleration limit to the feed and brakes so that it stops exactly at its end. A pause
//! brakes at the same limit and holds; a resume starts again from that point. Nothing
//! here allocates after `new`.

use super::path::Stroke;

#[derive(Debug, Clone)]
pub struct Motion {
    strokes: Vec<Stroke>,
    feed_m_per_s: f64,
    accel_m_per_s2: f64,
    repeat: u32,
    /// Current stroke, run through the path, distance along the stroke, speed.
    idx: usize,
    round: u32,
    s_m: f64,
    v_m_per_s: f64,
    done_m: f64,
    /// A skip in progress: a straight transit from where the tool stopped.
    transit: Option<Stroke>,
    skip_to: Option<usize>,
    finished: bool,
}

/// Where the tool is, for the cycle record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    pub lateral_m: [f64; 2],
    /// Pass index counted over every run through the path (`None` between passes).
    pub pass: Option<usize>,
    pub done_m: f64,
    pub total_m: f64,
    pub finished: bool,
}

/// Time to cover `l_m` from rest to rest with speed `v` and acceleration `a`.
pub fn stroke_time_s(l_m: f64, v: f64, a: f64) -> f64 {
    if l_m >= v * v / a {
        l_m / v + v / a
    } else {
        2.0 * (l_m / a).sqrt()
    }
}

impl Motion {
    pub fn new(strokes: Vec<Stroke>, feed_m_per_s: f64, accel_m_per_s2: f64, repeat: u32) -> Self {
        Motion {
            strokes,
            feed_m_per_s,
            accel_m_per_s2,
            repeat: repeat.max(1),
            idx: 0,
            round: 0,
            s_m: 0.0,
            v_m_per_s: 0.0,
            done_m: 0.0,
            transit: None,
            skip_to: None,
            finished: false,
        }
    }

    fn passes_per_round(&self) -> usize {
        self.strokes
            .iter()
            .filter_map(|s| s.pass)
            .max()
            .map_or(0, |m| m + 1)
    }

    fn current(&self) -> Stroke {
        self.transit
            .unwrap_or(self.strokes[self.idx.min(self.strokes.len() - 1)])
    }

    pub fn total_m(&self) -> f64 {
        self.strokes.iter().map(Stroke::length_m).sum::<f64>() * f64::from(self.repeat)
    }

    pub fn progress(&self) -> Progress {
        let c = self.current();
        let pass = if self.transit.is_some() {
            None
        } else {
            c.pass.map(|p| p + self.round as usize * self.passes_per_round())
        };
        Progress {
            lateral_m: c.at(self.s_m),
            pass,
            done_m: self.done_m,
            total_m: self.total_m(),
            finished: self.finished,
        }
    }

    /// Time to finish at full feed from here (the current stroke counted from rest).
    pub fn time_left_s(&self) -> f64 {
        if self.finished {
            return 0.0;
        }
        let (v, a) = (self.feed_m_per_s, self.accel_m_per_s2);
        let here = stroke_time_s((self.current().length_m() - self.s_m).max(0.0), v, a);
        // In a transit the stroke it leads to is still all to do.
        let next = if self.transit.is_some() {
            self.idx
        } else {
            self.idx + 1
        };
        let time = |s: &Stroke| stroke_time_s(s.length_m(), v, a);
        let rest_of_round: f64 = self.strokes[next.min(self.strokes.len())..]
            .iter()
            .map(time)
            .sum();
        let round: f64 = self.strokes.iter().map(time).sum::<f64>() + time(&self.way_back());
        here + rest_of_round + round * f64::from(self.repeat.saturating_sub(1 + self.round))
    }

    /// From the path's end back to its start, between two runs through it.
    fn way_back(&self) -> Stroke {
        let (first, last) = (self.strokes.first(), self.strokes.last());
        Stroke {
            from_m: last.map_or([0.0; 2], |s| s.to_m),
            to_m: first.map_or([0.0; 2], |s| s.from_m),
            pass: None,
        }
    }

    pub fn is_at_rest(&self) -> bool {
        self.v_m_per_s == 0.0
    }

    /// Go to the next pass: brake, then a straight transit to its start.
    pub fn skip_pass(&mut self) {
        let next = (self.idx + 1..self.strokes.len()).find(|&i| self.strokes[i].pass.is_some());
        self.skip_to = Some(next.unwrap_or(self.strokes.len()));
    }

    /// Advance one period; `go` false brakes to a stop and holds.
    pub fn step(&mut self, dt_s: f64, go: bool) -> Progress {
        if self.finished || self.strokes.is_empty() {
            self.finished = true;
            return self.progress();
        }
        let a = self.accel_m_per_s2;
        let braking = !go || self.skip_to.is_some() && self.transit.is_none();
        let remaining = (self.current().length_m() - self.s_m).max(0.0);
        // The speed from which the limit still stops the tool at the stroke's end.
        let v_stop = (2.0 * a * remaining).sqrt();
        let target = if braking {
            0.0
        } else {
            self.feed_m_per_s.min(v_stop)
        };
        let v = if target > self.v_m_per_s {
            (self.v_m_per_s + a * dt_s).min(target)
        } else {
            (self.v_m_per_s - a * dt_s).max(target).max(0.0)
        };
        let ds = 0.5 * (self.v_m_per_s + v) * dt_s;
        self.v_m_per_s = v;
        // Transits (a skip's, the way back between runs) are travel, not path done.
        let on_path = self.transit.is_none();
        if ds >= remaining || (v == 0.0 && remaining < 1e-9 && !braking) {
            // End of the stroke: land on it exactly, at rest.
            if on_path {
                self.done_m += remaining;
            }
            self.s_m = 0.0;
            self.v_m_per_s = 0.0;
            self.next_stroke();
        } else {
            self.s_m += ds;
            if on_path {
                self.done_m += ds;
            }
        }
        if braking && self.v_m_per_s == 0.0 {
            if let Some(to) = self.skip_to {
                self.start_transit(to);
            }
        }
        self.progress()
    }

    fn start_transit(&mut self, to: usize) {
        self.skip_to = None;
        if to >= self.strokes.len() {
            self.finished = true;
            return;
        }
        let here = self.current().at(self.s_m);
        // The path not done is skipped (and counts as done); the transit is travel.
        self.done_m += self.strokes[self.idx..to]
            .iter()
            .map(Stroke::length_m)
            .sum::<f64>()
            - self.s_m;
        self.idx = to;
        self.s_m = 0.0;
        self.transit = Some(Stroke {
            from_m: here,
            to_m: self.strokes[to].from_m,
            pass: None,
        });
    }

    fn next_stroke(&mut self) {
        if self.transit.take().is_some() {
            return;
        }
        self.idx += 1;
        if self.idx >= self.strokes.len() {
            if self.round + 1 >= self.repeat {
                self.finished = true;
                self.idx = self.strokes.len() - 1;
                self.s_m = self.strokes[self.idx].length_m();
                return;
            }
            self.round += 1;
            self.idx = 0;
            // The next run starts where the path does, which may be far from its end:
            // travel there at the feed rather than jump.
            let back = self.way_back();
            if back.length_m() > 1e-12 {
                self.transit = Some(back);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::path::strokes;
    use crate::task::path::PathKind;

    const T: f64 = 0.005;

    fn line(l: f64) -> Vec<Stroke> {
        strokes(&PathKind::Line {
            from_m: [0.0, 0.0],
            to_m: [l, 0.0],
        })
    }

    fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    #[test]
    fn a_stroke_takes_the_trapezoid_time_and_ends_exactly() {
        // 0.1 m at 0.02 m/s with 0.1 m/s²: 0.1/0.02 + 0.02/0.1 = 5.2 s.
        assert!((stroke_time_s(0.1, 0.02, 0.1) - 5.2).abs() < 1e-12);
        // Too short to reach the feed: 2 √(l/a) = 2 √(0.001/0.1) = 0.2 s.
        assert!((stroke_time_s(0.001, 0.02, 0.1) - 0.2).abs() < 1e-12);
        let mut m = Motion::new(line(0.1), 0.02, 0.1, 1);
        assert!((m.time_left_s() - 5.2).abs() < 1e-12);
        let mut n = 0;
        let mut last = [0.0, 0.0];
        while !m.step(T, true).finished {
            let p = m.progress().lateral_m;
            assert!(
                dist(p, last) <= 0.02 * T + 1e-12,
                "faster than the feed at period {n}"
            );
            last = p;
            n += 1;
            assert!(n < 2000);
        }
        assert_eq!(m.progress().lateral_m, [0.1, 0.0]);
        assert!((m.progress().done_m - 0.1).abs() < 1e-12);
        // Within a few periods of the 5.2 s the trapezoid takes.
        assert!((n as f64 * T - 5.2).abs() < 0.05, "{} s", n as f64 * T);
    }

    #[test]
    fn pause_and_resume_are_continuous_and_resume_where_it_stopped() {
        let mut m = Motion::new(line(0.1), 0.02, 0.1, 1);
        let mut prev = m.progress().lateral_m;
        let mut v_prev = 0.0;
        for k in 0..1200 {
            let go = !(300..600).contains(&k);
            let p = m.step(T, go).lateral_m;
            let v = dist(p, prev) / T;
            // No jump: position moves at most feed·T and speed changes at most a·T (+ rounding).
            assert!(v <= 0.02 + 1e-9, "period {k}: {v} m/s");
            assert!((v - v_prev).abs() <= 0.1 * T + 1e-9, "period {k}: speed step");
            if (310..600).contains(&k) {
                // Braking from 0.02 m/s at 0.1 m/s² takes 0.2 s = 40 periods, then it holds.
                if k >= 345 {
                    assert_eq!(p, prev, "period {k}: held");
                }
            }
            prev = p;
            v_prev = v;
        }
    }

    #[test]
    fn a_raster_repeats_and_counts_its_passes() {
        let s = strokes(&PathKind::Raster {
            origin_m: [0.0, 0.0],
            size_m: [0.02, 0.01],
            pitch_m: 0.01,
        });
        let mut m = Motion::new(s, 0.02, 0.5, 2);
        assert!((m.total_m() - 2.0 * 0.05).abs() < 1e-12);
        // Two runs of 2 lines of 20 mm and a 10 mm step-over, and the 10 mm way back
        // between them, each stroke from rest to rest.
        let t = |l| stroke_time_s(l, 0.02, 0.5);
        let expect_s = 2.0 * (2.0 * t(0.02) + t(0.01)) + t(0.01);
        assert!((m.time_left_s() - expect_s).abs() < 1e-12, "{}", m.time_left_s());
        let mut passes = vec![];
        let (mut jumps, mut went_back, mut prev) = (vec![], false, m.progress().lateral_m);
        for k in 0..10_000 {
            let p = m.step(T, true);
            if dist(p.lateral_m, prev) > 0.02 * T + 1e-12 {
                jumps.push(k);
            }
            went_back |= p.pass.is_none() && p.lateral_m[0] == 0.0 && p.lateral_m[1] < 0.009;
            prev = p.lateral_m;

            if let Some(i) = p.pass {
                if passes.last() != Some(&i) {
                    passes.push(i);
                }
            }
            if p.finished {
                break;
            }
        }
        assert_eq!(passes, vec![0, 1, 2, 3]);
        // Between the runs it travels back from (0, 0.01) to (0, 0) instead of jumping.
        assert!(jumps.is_empty(), "jumps at periods {jumps:?}");
        assert!(went_back, "never travelled back to the start");
        assert!(m.progress().finished);
        assert!((m.progress().done_m - 0.1).abs() < 1e-9);
        assert_eq!(m.time_left_s(), 0.0);
    }

    #[test]
    fn skipping_a_pass_brakes_then_travels_to_the_next_one() {
        let s = strokes(&PathKind::Raster {
            origin_m: [0.0, 0.0],
            size_m: [0.1, 0.01],
            pitch_m: 0.01,
        });
        let mut m = Motion::new(s, 0.02, 0.1, 1);
        for _ in 0..200 {
            m.step(T, true);
        }
        m.skip_pass();
        let mut prev = m.progress().lateral_m;
        let mut reached = false;
        for k in 0..3000 {
            let p = m.step(T, true);
            assert!(dist(p.lateral_m, prev) <= 0.02 * T + 1e-9, "period {k}: jump");
            prev = p.lateral_m;
            if p.pass == Some(1) {
                reached = true;
                break;
            }
        }
        assert!(reached, "never reached the next pass");
        // The second pass starts at the far end of the first line: (0.1, 0.01).
        assert!(dist(prev, [0.1, 0.01]) < 0.02 * T + 1e-9, "{prev:?}");
    }
}
