//! Reading a profile: TOML syntax, then types with the path of the offending key,
//! then physical validation.

use std::path::{Path, PathBuf};

use super::error::{line_of, ProfileError};
use super::Profile;

/// Read, parse and validate a profile file.
pub fn load(path: &Path) -> Result<(Profile, String), ProfileError> {
    let text = std::fs::read_to_string(path).map_err(|source| ProfileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let profile = parse(&text, path)?;
    Ok((profile, text))
}

/// Parse and validate profile text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<Profile, ProfileError> {
    let path: PathBuf = path.to_path_buf();
    // Syntax first, so that a broken file is reported as such and not as a type error.
    if let Err(e) = text.parse::<toml::Table>() {
        return Err(ProfileError::Syntax {
            line: e.span().map(|s| line_of(text, s.start)).unwrap_or(1),
            message: one_line(e.message()),
            path,
        });
    }
    let de = toml::Deserializer::parse(text).map_err(|e| ProfileError::Syntax {
        line: e.span().map(|s| line_of(text, s.start)).unwrap_or(1),
        message: one_line(e.message()),
        path: path.clone(),
    })?;
    let profile: Profile = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        ProfileError::Field {
            line: inner.span().map(|s| line_of(text, s.start)),
            key: if key == "." { "(top level)".into() } else { key },
            message: one_line(inner.message()),
            path: path.clone(),
        }
    })?;
    profile.validate().map_err(|inv| inv.in_file(path))?;
    Ok(profile)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
