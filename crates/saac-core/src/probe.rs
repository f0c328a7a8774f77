//! The touch-off, period by period: down the tool axis at the probe speed until the force
//! passes the threshold, a stop within the deceleration limit, then a back-off. The
//! contact point is where the force began, by a line through the force against the
//! measured height on the way in (the pad and the part give under the threshold's force:
//! the point at the threshold is that much inside the part). Pure and allocation-free.

/// A touch-off's settings (the profile's `[setup]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeSettings {
    pub speed_m_per_s: f64,
    pub accel_m_per_s2: f64,
    pub force_n: f64,
    pub range_m: f64,
    pub backoff_m: f64,
    pub period_s: f64,
}

/// Where a touch-off is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProbeState {
    /// Held still, measuring the free-space force it counts from.
    Zeroing,
    Descending,
    /// Past the threshold: braking.
    Stopping,
    BackingOff,
    /// Backed off from the contact.
    Done,
    /// The range ran out with no contact: stopped there.
    NoContact,
}

/// What a touch-off found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeResult {
    /// The surface's height (where the force began), along the axis.
    pub contact_x_m: f64,
    /// The height at which the force passed the threshold.
    pub threshold_x_m: f64,
    /// How far the tool went on past the threshold's height.
    pub overtravel_m: f64,
    /// The force's slope against depth on the way in (the part's and pad's stiffness).
    pub stiffness_n_per_m: f64,
}

/// A least-squares line of force against height, by its running sums.
#[derive(Debug, Clone, Copy, Default)]
struct Line {
    n: f64,
    sx: f64,
    sf: f64,
    sxx: f64,
    sxf: f64,
}

impl Line {
    fn add(&mut self, x: f64, f: f64) {
        self.n += 1.0;
        self.sx += x;
        self.sf += f;
        self.sxx += x * x;
        self.sxf += x * f;
    }

    /// (stiffness, the height where the line's force is zero), for a force that rises
    /// as the height falls.
    fn zero(&self) -> Option<(f64, f64)> {
        let d = self.n * self.sxx - self.sx * self.sx;
        if self.n < 3.0 || d.abs() < 1e-30 {
            return None;
        }
        let slope = (self.n * self.sxf - self.sx * self.sf) / d;
        let icept = (self.sf - slope * self.sx) / self.n;
        (slope < 0.0).then(|| (-slope, -icept / slope))
    }
}

/// Periods the free-space force is averaged over before the descent: a touch-off counts
/// from it, so that a payload or an offset the profile has wrong (its weight along the
/// normal at this orientation) does not move the contact.
pub const ZERO_PERIODS: u32 = 40;

/// The share of the threshold from which the way in is fitted (below it, friction and
/// the sensor's noise bend the line).
const FIT_FROM: f64 = 0.3;

pub struct Probe {
    s: ProbeSettings,
    state: ProbeState,
    start_x_m: f64,
    /// The command, and its speed (down is negative).
    x_c_m: f64,
    v_m_per_s: f64,
    line: Line,
    threshold_x_m: f64,
    deepest_x_m: f64,
    backoff_to_m: f64,
    result: Option<ProbeResult>,
    zero_sum_n: f64,
    zero_count: u32,
    zero_n: f64,
}

impl Probe {
    /// From the tool at rest at `x_m`.
    pub fn new(s: ProbeSettings, x_m: f64) -> Probe {
        Probe {
            s,
            state: ProbeState::Zeroing,
            start_x_m: x_m,
            x_c_m: x_m,
            v_m_per_s: 0.0,
            line: Line::default(),
            threshold_x_m: f64::NAN,
            deepest_x_m: x_m,
            backoff_to_m: f64::NAN,
            result: None,
            zero_sum_n: 0.0,
            zero_count: 0,
            zero_n: 0.0,
        }
    }

    pub fn state(&self) -> ProbeState {
        self.state
    }

    pub fn result(&self) -> Option<ProbeResult> {
        self.result
    }

    /// The command now (where the tool is sent).
    pub fn command_m(&self) -> f64 {
        self.x_c_m
    }

    pub fn is_over(&self) -> bool {
        matches!(self.state, ProbeState::Done | ProbeState::NoContact) && self.v_m_per_s == 0.0
    }

    /// Stop where it is, within the deceleration limit (the operator's Space, a fault).
    pub fn stop(&mut self) {
        if matches!(
            self.state,
            ProbeState::Zeroing | ProbeState::Descending | ProbeState::BackingOff
        ) {
            self.state = ProbeState::NoContact;
        }
    }

    /// One period: the measured height and force (pressing positive) in, the command out.
    pub fn step(&mut self, x_m: f64, f_n: f64) -> f64 {
        if x_m.is_finite() {
            self.deepest_x_m = self.deepest_x_m.min(x_m);
        }
        match self.state {
            ProbeState::Zeroing => self.zero(f_n),
            ProbeState::Descending => self.descend(x_m, f_n - self.zero_n),
            ProbeState::Stopping => {
                if self.brake() {
                    self.finish_stop();
                }
            }
            ProbeState::BackingOff => {
                let left = self.backoff_to_m - self.x_c_m;
                self.toward(left, 1.0);
                if (self.backoff_to_m - self.x_c_m).abs() < 1e-12 && self.v_m_per_s == 0.0 {
                    self.state = ProbeState::Done;
                }
            }
            ProbeState::NoContact => {
                self.brake();
            }
            ProbeState::Done => {}
        }
        self.x_c_m
    }

    /// Free-space periods: their mean force is the zero; then down.
    fn zero(&mut self, f_n: f64) {
        if f_n.is_finite() {
            self.zero_sum_n += f_n;
            self.zero_count += 1;
        }
        if self.zero_count >= ZERO_PERIODS {
            self.zero_n = self.zero_sum_n / f64::from(self.zero_count);
            self.state = ProbeState::Descending;
        }
    }

    fn descend(&mut self, x_m: f64, f_n: f64) {
        if x_m.is_finite() && f_n.is_finite() && f_n >= FIT_FROM * self.s.force_n {
            self.line.add(x_m, f_n);
        }
        if f_n.is_finite() && f_n >= self.s.force_n {
            self.threshold_x_m = x_m;
            self.state = ProbeState::Stopping;
            if self.brake() {
                self.finish_stop();
            }
            return;
        }
        let end_m = self.start_x_m - self.s.range_m;
        self.toward(end_m - self.x_c_m, -1.0);
        if self.x_c_m <= end_m + 1e-12 {
            self.state = ProbeState::NoContact;
        }
    }

    /// Brake at the deceleration limit; true once at rest.
    fn brake(&mut self) -> bool {
        let dv = self.s.accel_m_per_s2 * self.s.period_s;
        self.v_m_per_s = if self.v_m_per_s.abs() <= dv {
            0.0
        } else {
            self.v_m_per_s - dv * self.v_m_per_s.signum()
        };
        self.x_c_m += self.v_m_per_s * self.s.period_s;
        self.v_m_per_s == 0.0
    }

    /// At rest past the contact: the result, then the back-off.
    fn finish_stop(&mut self) {
        let (k, x0) = self.line.zero().unwrap_or((f64::NAN, self.threshold_x_m));
        self.result = Some(ProbeResult {
            contact_x_m: x0,
            threshold_x_m: self.threshold_x_m,
            overtravel_m: (self.threshold_x_m - self.deepest_x_m).max(0.0),
            stiffness_n_per_m: k,
        });
        self.backoff_to_m = x0.max(self.x_c_m) + self.s.backoff_m;
        self.state = ProbeState::BackingOff;
    }

    /// A trapezoidal step toward `left_m` away in direction `dir`, at the probe speed,
    /// braking in time to stop at the end.
    fn toward(&mut self, left_m: f64, dir: f64) {
        let (a, t) = (self.s.accel_m_per_s2, self.s.period_s);
        let dist = left_m * dir;
        if dist <= 0.0 {
            self.v_m_per_s = 0.0;
            return;
        }
        let v = self.v_m_per_s * dir;
        // The speed from which braking stops within what is left.
        let v_stop = (2.0 * a * dist).sqrt();
        let v_next = (v + a * t).min(self.s.speed_m_per_s).min(v_stop);
        let step = (v_next * t).min(dist);
        self.v_m_per_s = if step >= dist { 0.0 } else { v_next * dir };
        self.x_c_m += step * dir;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> ProbeSettings {
        ProbeSettings {
            speed_m_per_s: 0.002,
            accel_m_per_s2: 0.05,
            force_n: 3.0,
            range_m: 0.03,
            backoff_m: 0.005,
            period_s: 0.005,
        }
    }

    /// A tool that follows its command exactly, on a spring surface at `x_s` of
    /// stiffness `k`.
    fn run(x_s: f64, k: f64) -> (Probe, f64, Vec<f64>) {
        let mut p = Probe::new(settings(), 0.0);
        let mut x = 0.0;
        let mut xs = vec![];
        for _ in 0..40_000 {
            let f = (k * (x_s - x)).max(0.0);
            x = p.step(x, f);
            xs.push(x);
            if p.is_over() {
                break;
            }
        }
        (p, x, xs)
    }

    #[test]
    fn a_spring_surface_is_found_where_its_force_begins() {
        // At 2000 N/m, 3 N is 1.5 mm deep; the line puts the surface back at -10 mm.
        let (p, x, xs) = run(-0.010, 2000.0);
        let r = p.result().unwrap();
        assert_eq!(p.state(), ProbeState::Done);
        assert!((r.contact_x_m + 0.010).abs() < 1e-9, "{}", r.contact_x_m);
        assert!((r.stiffness_n_per_m - 2000.0).abs() < 1e-6);
        // The threshold's height within a step of -11.5 mm; past it by the braking
        // distance, v²/2a = 0.04 mm (by hand), and a step at most.
        let step = 0.002 * 0.005;
        assert!((r.threshold_x_m + 0.0115).abs() <= step + 1e-12);
        assert!(r.overtravel_m <= 0.04e-3 + step + 1e-12, "{}", r.overtravel_m);
        // Backed off 5 mm above the surface.
        assert!((x - (-0.005)).abs() < 1e-12, "{x}");
        // Never faster than the probe speed.
        for w in xs.windows(2) {
            assert!((w[1] - w[0]).abs() <= step + 1e-15);
        }
    }

    #[test]
    fn a_free_space_offset_does_not_move_the_contact() {
        // The tool's weight misjudged by 2.9 N along the axis: counted from its zero,
        // the surface is where it is.
        let mut p = Probe::new(settings(), 0.0);
        let mut x: f64 = 0.0;
        for _ in 0..40_000 {
            let f = (2000.0f64 * (-0.010 - x)).max(0.0) - 2.9;
            x = p.step(x, f);
            if p.is_over() {
                break;
            }
        }
        let r = p.result().unwrap();
        assert!((r.contact_x_m + 0.010).abs() < 1e-9, "{}", r.contact_x_m);
    }

    #[test]
    fn no_contact_within_the_range_stops_at_its_end() {
        let (p, x, _) = run(-0.050, 2000.0);
        assert_eq!(p.state(), ProbeState::NoContact);
        assert!(p.result().is_none());
        assert!((x + 0.030).abs() < 1e-9, "{x}");
    }

    #[test]
    fn a_stop_brakes_within_the_limit_and_ends_the_probe() {
        let mut p = Probe::new(settings(), 0.0);
        for _ in 0..400 {
            p.step(p.command_m(), 0.0);
        }
        let before = p.command_m();
        p.stop();
        let mut n = 0;
        while !p.is_over() && n < 1000 {
            p.step(p.command_m(), 0.0);
            n += 1;
        }
        // From 2 mm/s at 0.05 m/s²: 0.04 mm, 8 periods (by hand).
        assert!(
            (before - p.command_m()) <= 0.04e-3 + 1e-9,
            "{}",
            before - p.command_m()
        );
        assert!(n <= 9, "{n}");
        assert_eq!(p.state(), ProbeState::NoContact);
    }
}
