//! The two forms: the gain editor and the f_d entry. Each checks a value the way the
//! core will, so that a bad value is refused here with a message and the old one stays.

use crate::engine::command::Gain;
use crate::profile::{check_gains, Gains};

/// Longest text a field takes: enough for any f64 a person types.
const MAX_CHARS: usize = 24;

/// A number being typed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Field {
    pub text: String,
    /// Why the last submit was refused.
    pub error: Option<String>,
}

impl Field {
    /// Characters of a decimal number only; anything else is ignored.
    pub fn input(&mut self, c: char) {
        if (c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')) && self.text.len() < MAX_CHARS {
            self.text.push(c);
            self.error = None;
        }
    }

    pub fn backspace(&mut self) {
        self.text.pop();
        self.error = None;
    }

    /// The typed number, finite.
    fn number(&self) -> Result<f64, String> {
        let t = self.text.trim();
        if t.is_empty() {
            return Err("type a value first".into());
        }
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(format!("{t}: not a finite number")),
            Err(_) => Err(format!("{t}: not a number")),
        }
    }
}

/// A force target the core accepts: finite, > 0 and below the force limit.
pub fn check_force(f_n: f64, force_max_n: Option<f64>) -> Result<f64, String> {
    if !(f_n.is_finite() && f_n > 0.0) {
        return Err(format!("f_d = {f_n}: must be a finite force > 0 N"));
    }
    if let Some(max) = force_max_n {
        if f_n >= max {
            return Err(format!("f_d = {f_n}: must be below the force limit {max} N"));
        }
    }
    Ok(f_n)
}

/// The f_d entry.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ForceEntry {
    pub field: Field,
}

impl ForceEntry {
    /// The checked force, or the reason it is refused (kept in the field too).
    pub fn submit(&mut self, force_max_n: Option<f64>) -> Option<f64> {
        match self.field.number().and_then(|v| check_force(v, force_max_n)) {
            Ok(v) => Some(v),
            Err(e) => {
                self.field.error = Some(e);
                None
            }
        }
    }
}

/// The gain editor: one row per live-tunable gain.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GainForm {
    pub selected: usize,
    pub field: Field,
    /// The last gain sent, for the form's note.
    pub sent: Option<(Gain, f64)>,
}

impl GainForm {
    pub fn gain(&self) -> Gain {
        Gain::ALL[self.selected.min(Gain::ALL.len() - 1)].0
    }

    pub fn up(&mut self) {
        self.selected = (self.selected + Gain::ALL.len() - 1) % Gain::ALL.len();
        self.field = Field::default();
    }

    pub fn down(&mut self) {
        self.selected = (self.selected + 1) % Gain::ALL.len();
        self.field = Field::default();
    }

    /// The gain and value to send if the whole set with it passes `check_gains`.
    pub fn submit(&mut self, current: &Gains) -> Option<(Gain, f64)> {
        let g = self.gain();
        let checked = self.field.number().and_then(|v| {
            check_gains(&g.set(*current, v))
                .map(|()| v)
                .map_err(|inv| format!("{} = {}: {}", inv.key, inv.value, inv.reason))
        });
        match checked {
            Ok(v) => {
                self.field = Field::default();
                self.sent = Some((g, v));
                Some((g, v))
            }
            Err(e) => {
                self.field.error = Some(e);
                None
            }
        }
    }
}

/// A gain's value in a gain set.
pub fn gain_value(g: Gain, s: &Gains) -> f64 {
    match g {
        Gain::M => s.m_kg,
        Gain::B => s.b_n_s_per_m,
        Gain::K => s.k_n_per_m,
        Gain::Kp => s.k_p,
        Gain::Kd => s.k_d_s,
        Gain::Alpha => s.alpha,
        Gain::Beta => s.beta,
    }
}

/// Unit of each gain, for the form.
pub fn gain_unit(g: Gain) -> &'static str {
    match g {
        Gain::M => "kg",
        Gain::B => "N·s/m",
        Gain::K => "N/m",
        Gain::Kp => "",
        Gain::Kd => "s",
        Gain::Alpha | Gain::Beta => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAINS: Gains = Gains {
        m_kg: 5.0,
        b_n_s_per_m: 600.0,
        k_n_per_m: 1500.0,
        k_p: 5.0,
        k_d_s: 0.2,
        alpha: 1.0,
        beta: 1.0,
    };

    fn typed(s: &str) -> Field {
        let mut f = Field::default();
        s.chars().for_each(|c| f.input(c));
        f
    }

    #[test]
    fn a_field_takes_only_number_characters() {
        assert_eq!(typed("1a2.5x").text, "12.5");
        let mut f = typed("12");
        f.backspace();
        assert_eq!(f.text, "1");
    }

    #[test]
    fn force_entry_refuses_what_the_core_refuses() {
        for (text, ok) in [
            ("12.5", Some(12.5)),
            ("0", None),
            ("-3", None),
            ("40", None),
            ("", None),
        ] {
            let mut e = ForceEntry { field: typed(text) };
            assert_eq!(e.submit(Some(40.0)), ok, "{text}");
            assert_eq!(e.field.error.is_some(), ok.is_none(), "{text}");
        }
        // No force limit: any positive force.
        let mut e = ForceEntry { field: typed("1e3") };
        assert_eq!(e.submit(None), Some(1000.0));
        // 1e999 overflows to inf.
        let mut e = ForceEntry {
            field: typed("1e999"),
        };
        assert_eq!(e.submit(None), None);
    }

    #[test]
    fn gain_form_refuses_a_bad_gain_and_keeps_the_text() {
        let mut form = GainForm::default();
        // Row 0 is m: m = 0 is refused (the admittance divides by m).
        assert_eq!(form.gain(), Gain::M);
        form.field = typed("0");
        assert_eq!(form.submit(&GAINS), None);
        let err = form.field.error.clone().unwrap();
        assert!(err.contains("control.gains.m_kg"), "{err}");
        assert_eq!(form.field.text, "0");
        // k_p = 4 is fine.
        form.down();
        form.down();
        form.down();
        assert_eq!(form.gain(), Gain::Kp);
        form.field = typed("4");
        assert_eq!(form.submit(&GAINS), Some((Gain::Kp, 4.0)));
        assert!(form.field.text.is_empty());
        // Wraps round both ways.
        form.up();
        form.up();
        form.up();
        form.up();
        assert_eq!(form.gain(), Gain::Beta);
    }
}
