//! Profile errors: each prints as one line naming the file, the key and the bad value.

use std::path::PathBuf;

/// The I/O reason is in the message, not also a `source()`: a chain printed with `{:#}`
/// would repeat it.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    #[error("{path}: cannot read: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },
    #[error("{path}:{line}: syntax error: {message}")]
    Syntax {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// Unknown key, missing key or wrong type; `value` is the offending source text.
    #[error(
        "{path}{}: {key}{}: {message}",
        line.map(|l| format!(":{l}")).unwrap_or_default(),
        value.as_ref().map(|v| format!(" = {v}")).unwrap_or_default()
    )]
    Field {
        path: PathBuf,
        line: Option<usize>,
        key: String,
        value: Option<String>,
        message: String,
    },
    /// A value of the right type that makes no physical sense.
    #[error("{path}: {key} = {value}: {reason}")]
    Invalid {
        path: PathBuf,
        key: String,
        value: String,
        reason: String,
    },
}

impl ProfileError {
    /// The exit status the CLI uses for a bad profile.
    pub const EXIT_STATUS: i32 = 2;
}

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

    pub fn in_file(self, path: PathBuf) -> ProfileError {
        ProfileError::Invalid {
            path,
            key: self.key,
            value: self.value,
            reason: self.reason,
        }
    }
}

/// 1-based line of a byte offset.
pub fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}
