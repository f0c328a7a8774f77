//! The checks that profiles and task files share: a bad value is one `Invalid` (its key,
//! its value as the file would spell it, why), names follow one rule, and a TOML error
//! points at its line. A leaf: what is checked is up to `profile` and `task`.

mod num;
mod toml_text;

pub use num::{pair, Num};
pub use toml_text::{line_of, one_line};

/// A validation failure before the file name is known.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    pub key: String,
    pub value: String,
    pub reason: String,
}

impl Invalid {
    pub fn new(key: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Invalid {
            key: key.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

pub type Check = Result<(), Invalid>;

/// A profile's or a task's `name`: it names log files, so letters, digits, '-' and '_'.
pub fn name(name: &str) -> Check {
    let ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(Invalid::new(
            "name",
            format!("{name:?}"),
            "use letters, digits, '-' and '_' only",
        ))
    }
}

pub fn finite(key: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Invalid::new(key, Num(v), "must be a finite number"))
    }
}

/// Finite, then > 0: two reasons, so the message says which rule failed.
pub fn positive(key: &str, v: f64) -> Check {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(key, Num(v), "must be > 0"))
    }
}

/// Finite and > 0 in one reason (the task files' wording).
pub fn positive_finite(key: &str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(key, Num(v), "must be a finite number > 0"))
    }
}

pub fn non_negative(key: &str, v: f64) -> Check {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(key, Num(v), "must be >= 0"))
    }
}

/// Both numbers of a pair (a point, a range) finite.
pub fn finite_pair(key: &str, p: [f64; 2]) -> Check {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Invalid::new(key, pair(p), "must be finite numbers"))
    }
}

/// `[low, high]` with low < high.
pub fn range(key: &str, r: [f64; 2]) -> Check {
    finite_pair(key, r)?;
    if r[0] < r[1] {
        Ok(())
    } else {
        Err(Invalid::new(key, pair(r), "needs low < high"))
    }
}

/// `r` must contain the value of `what_key`.
pub fn inside(key: &str, r: [f64; 2], what_key: &str, v: f64) -> Check {
    if v >= r[0] && v <= r[1] {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            pair(r),
            format!("excludes {what_key} = {}", Num(v)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_name_rule() {
        assert!(name("paper-s1_b").is_ok());
        for bad in ["", "a b", "é", "x/y"] {
            let e = name(bad).expect_err(bad);
            assert_eq!((e.key.as_str(), e.value), ("name", format!("{bad:?}")));
        }
    }

    #[test]
    fn the_two_wordings_of_positive() {
        assert_eq!(
            positive("k", f64::NAN).map_err(|e| e.reason),
            Err("must be a finite number".into())
        );
        assert_eq!(
            positive("k", 0.0).map_err(|e| e.reason),
            Err("must be > 0".into())
        );
        assert_eq!(
            positive_finite("k", f64::NAN).map_err(|e| e.reason),
            Err("must be a finite number > 0".into())
        );
        assert!(positive_finite("k", 1e-9).is_ok());
    }
}
