//! Typed views of the results the client uses: six floats (joint positions, a wrench), an
//! integer (a version, a return code), a list of names.

use serde_json::Value;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected {expected}, got {got}")]
pub struct TypeError {
    pub expected: &'static str,
    /// A short description of what came (its JSON kind, or the wrong length).
    pub got: String,
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// An array of exactly six numbers.
pub fn f64_6(v: &Value) -> Result<[f64; 6], TypeError> {
    const WANT: &str = "an array of 6 numbers";
    let a = v.as_array().ok_or_else(|| TypeError {
        expected: WANT,
        got: kind(v).into(),
    })?;
    if a.len() != 6 {
        return Err(TypeError {
            expected: WANT,
            got: format!("{} elements", a.len()),
        });
    }
    let mut out = [0.0; 6];
    for (o, x) in out.iter_mut().zip(a) {
        *o = x.as_f64().ok_or_else(|| TypeError {
            expected: WANT,
            got: format!("an element that is {}", kind(x)),
        })?;
    }
    Ok(out)
}

/// An integer (a float with a fraction is not one).
pub fn integer(v: &Value) -> Result<i64, TypeError> {
    v.as_i64().ok_or_else(|| TypeError {
        expected: "an integer",
        got: kind(v).into(),
    })
}

/// An array of strings.
pub fn string_array(v: &Value) -> Result<Vec<String>, TypeError> {
    const WANT: &str = "an array of strings";
    let a = v.as_array().ok_or_else(|| TypeError {
        expected: WANT,
        got: kind(v).into(),
    })?;
    a.iter()
        .map(|x| {
            x.as_str().map(str::to_owned).ok_or_else(|| TypeError {
                expected: WANT,
                got: format!("an element that is {}", kind(x)),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn six_numbers_decode_and_anything_else_is_refused() {
        assert_eq!(
            f64_6(&json!([0, 1.5, -2, 3e-3, 4, 5])),
            Ok([0.0, 1.5, -2.0, 0.003, 4.0, 5.0])
        );
        assert_eq!(f64_6(&json!([1, 2, 3])).unwrap_err().got, "3 elements");
        assert_eq!(
            f64_6(&json!([1, 2, 3, 4, 5, null])).unwrap_err().got,
            "an element that is null"
        );
        assert_eq!(f64_6(&json!(0)).unwrap_err().got, "a number");
    }

    #[test]
    fn integers_and_name_lists_decode() {
        assert_eq!(integer(&json!(24)), Ok(24));
        assert_eq!(integer(&json!(-13)), Ok(-13));
        assert!(integer(&json!(2.5)).is_err());
        assert!(integer(&json!("24")).is_err());
        assert_eq!(string_array(&json!(["rob1"])), Ok(vec!["rob1".to_owned()]));
        assert_eq!(string_array(&json!([])), Ok(vec![]));
        assert!(string_array(&json!(["rob1", 2])).is_err());
    }
}
