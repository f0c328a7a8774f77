//! Values in messages as the file spells them.

/// A number as a profile would spell it: `nan`, `inf`, `1e6`, `0.005`.
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v.is_nan() {
            f.write_str("nan")
        } else if v.is_infinite() {
            f.write_str(if v > 0.0 { "inf" } else { "-inf" })
        } else if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// `[a, b]`, each as `Num`.
pub fn pair(r: [f64; 2]) -> String {
    format!("[{}, {}]", Num(r[0]), Num(r[1]))
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn numbers_print_as_a_profile_spells_them() {
        let cases = [
            (0.0, "0"),
            (0.005, "0.005"),
            (-0.25, "-0.25"),
            (1500.0, "1500"),
            (1e6, "1e6"),
            (-1e-4, "-1e-4"),
            (f64::NAN, "nan"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (v, s) in cases {
            assert_eq!(Num(v).to_string(), s);
        }
    }
}
